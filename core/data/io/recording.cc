// g2p.recording/1: validation, HDF5 writing (atomic) and reading.
#include "core/data/io/recording.h"

#include <cmath>
#include <cstddef>
#include <cstring>

#include "core/data/io/hdf5_util.h"
#include "core/io/atomic_file.h"
#include "core/util/check.h"

namespace g2p {
namespace {

[[noreturn]] void Bad(const std::string& source, const std::string& dataset, const std::string& what) {
  G2P_FAIL(source, ": ", dataset, ": ", what);
}

void ExpectSize(const std::string& source, const std::string& dataset, size_t got, size_t want,
                const std::string& shape) {
  if (got != want) Bad(source, dataset, Str("holds ", got, " values, expected ", shape, " = ", want));
}

// Poses of 7 values (position, quaternion wxyz): finite with a unit quaternion.
bool GoodPose(const float* p) {
  double q = 0;
  for (int i = 0; i < 7; ++i)
    if (!std::isfinite(p[i])) return false;
  for (int i = 3; i < 7; ++i) q += static_cast<double>(p[i]) * p[i];
  return std::abs(std::sqrt(q) - 1.0) < 1e-3;
}

void ValidateHand(const Recording& r, const HandStream& h, const std::string& side, const std::string& source) {
  const size_t t = r.time.size();
  const std::string base = "/hands/" + side;
  ExpectSize(source, base + "/joints", h.joints.size(), t * kHandJoints * 7, "(T,26,7)");
  ExpectSize(source, base + "/tracked", h.tracked.size(), t, "(T)");
  for (size_t f = 0; f < t; ++f) {
    if (h.tracked[f] > 1)
      Bad(source, base + "/tracked", Str("frame ", f, " is ", int(h.tracked[f]), ", expected 0 or 1"));
    if (!h.tracked[f]) continue;  // dropouts may hold anything: they are masked downstream
    for (int j = 0; j < kHandJoints; ++j)
      if (!GoodPose(&h.joints[(f * kHandJoints + j) * 7]))
        Bad(source, base + "/joints",
            Str("joint ", j, " is not finite with a unit quaternion (first bad frame ", f, ")"));
  }
  if (!h.true_palm.empty()) {
    ExpectSize(source, "/truth" + base + "/palm", h.true_palm.size(), t * 7, "(T,7)");
    for (size_t i = 0; i < h.true_palm.size(); ++i)
      if (!std::isfinite(h.true_palm[i]))
        Bad(source, "/truth" + base + "/palm", Str("NaN (first bad frame ", i / 7, ")"));
  }
}

}  // namespace

void ValidateRecording(const Recording& r, const std::string& source) {
  const size_t t = r.time.size(), n = r.object_names.size();
  if (t == 0) Bad(source, "/time", "empty: a recording needs at least one frame");
  if (!(r.fps > 0)) Bad(source, "/ (attr fps)", Str("fps ", r.fps, ", expected > 0"));
  for (size_t f = 0; f < t; ++f) {
    if (!std::isfinite(r.time[f])) Bad(source, "/time", Str("not finite (first bad frame ", f, ")"));
    if (f > 0 && !(r.time[f] > r.time[f - 1])) Bad(source, "/time", Str("not increasing (first bad frame ", f, ")"));
  }
  for (double k : r.K)
    if (!std::isfinite(k)) Bad(source, "/camera/K", "not finite");
  if (r.width <= 0 || r.height <= 0)
    Bad(source, "/camera/K (attrs width, height)", Str(r.width, "×", r.height, ", expected > 0"));
  ExpectSize(source, "/camera/T_wc", r.T_wc.size(), t * 16, "(T,4,4)");
  for (size_t i = 0; i < r.T_wc.size(); ++i)
    if (!std::isfinite(r.T_wc[i])) Bad(source, "/camera/T_wc", Str("not finite (first bad frame ", i / 16, ")"));
  ValidateHand(r, r.left, "left", source);
  ValidateHand(r, r.right, "right", source);
  ExpectSize(source, "/objects/poses", r.object_poses.size(), t * n * 7, "(T,N,7)");
  for (size_t i = 0; i < t * n; ++i)
    if (!GoodPose(&r.object_poses[i * 7]))
      Bad(source, "/objects/poses",
          Str("object ", i % n, " is not finite with a unit quaternion (first bad frame ", i / n, ")"));
  ExpectSize(source, "/objects/fill", r.fill.size(), t * n, "(T,N)");
  for (size_t i = 0; i < r.fill.size(); ++i)
    if (!std::isnan(r.fill[i]) && !(r.fill[i] >= 0.0f && r.fill[i] <= 1.0f))
      Bad(source, "/objects/fill",
          Str("object ", i % n, " fill ", r.fill[i], " outside [0, 1] (first bad frame ", i / n, ")"));
  ExpectSize(source, "/objects/fill (attr capacity_ml)", r.capacity_ml.size(), n, "(N)");
  if (!r.object_scale.empty()) ExpectSize(source, "/objects/poses (attr scale)", r.object_scale.size(), n, "(N)");
  for (size_t i = 0; i < r.events.size(); ++i) {
    const GraspEvent& e = r.events[i];
    if (e.frame >= t || e.hand > 1 || e.kind > 1 || e.object < -1 || e.object >= static_cast<int32_t>(n) ||
        (i > 0 && e.frame < r.events[i - 1].frame))
      Bad(source, "/events",
          Str("row ", i, " (frame ", e.frame, ", hand ", int(e.hand), ", object ", e.object, ", kind ", int(e.kind),
              ") is out of range or out of frame order"));
  }
  ExpectSize(source, "/progress/subtask", r.subtask.size(), t, "(T)");
  for (size_t f = 0; f < r.subtask.size(); ++f)  // −1 before the first subtask
    if (r.subtask[f] < -1) Bad(source, "/progress/subtask", Str("frame ", f, " is ", r.subtask[f], ", expected ≥ −1"));
  for (size_t i = 0; i < r.done.size(); ++i)
    if (r.done[i].frame >= t || r.done[i].subtask < 0 || r.done[i].predicate > 2 || r.done[i].success > 1)
      Bad(source, "/progress/done",
          Str("row ", i, " (frame ", r.done[i].frame, ", predicate ", int(r.done[i].predicate), ") is out of range"));
  for (size_t i = 0; i < r.game.size(); ++i)
    if (r.game[i].frame >= t || r.game[i].kind > GameEvent::kFeedback ||
        (i > 0 && r.game[i].frame < r.game[i - 1].frame))
      Bad(source, "/game",
          Str("event ", i, " (frame ", r.game[i].frame, ", kind ", int(r.game[i].kind),
              ") is out of range or out of frame order"));
  // Label metrics project the true palm at each true contact: contacts without palms cannot be scored.
  if (!r.true_contacts.empty() && (r.left.true_palm.empty() || r.right.true_palm.empty()))
    Bad(source, "/truth/hands", "the true palms of both hands are missing, but /truth/contacts needs them");
  for (size_t i = 0; i < r.true_contacts.size(); ++i) {
    const TrueContact& c = r.true_contacts[i];
    if (c.hand > 1 || c.t_contact > c.t_release || c.t_release >= t || c.object < -1 ||
        c.object >= static_cast<int32_t>(n) || !std::isfinite(c.point[0]) || !std::isfinite(c.point[1]) ||
        !std::isfinite(c.point[2]))
      Bad(source, "/truth/contacts",
          Str("row ", i, " (hand ", int(c.hand), ", object ", c.object, " of ", n, ", frames ", c.t_contact, "–",
              c.t_release, " of ", t, ") is out of range or not finite"));
  }
}

namespace {

h5::Handle EventType() {
  return h5::CompoundType(sizeof(GraspEvent), {{"frame", offsetof(GraspEvent, frame), H5T_NATIVE_UINT32},
                                               {"hand", offsetof(GraspEvent, hand), H5T_NATIVE_UINT8},
                                               {"object", offsetof(GraspEvent, object), H5T_NATIVE_INT32},
                                               {"kind", offsetof(GraspEvent, kind), H5T_NATIVE_UINT8}});
}

h5::Handle DoneType() {
  return h5::CompoundType(sizeof(SubtaskDone), {{"subtask", offsetof(SubtaskDone, subtask), H5T_NATIVE_INT16},
                                                {"frame", offsetof(SubtaskDone, frame), H5T_NATIVE_UINT32},
                                                {"predicate", offsetof(SubtaskDone, predicate), H5T_NATIVE_UINT8},
                                                {"success", offsetof(SubtaskDone, success), H5T_NATIVE_UINT8}});
}

h5::Handle ContactType(const h5::Handle& point) {
  return h5::CompoundType(sizeof(TrueContact), {{"hand", offsetof(TrueContact, hand), H5T_NATIVE_UINT8},
                                                {"object", offsetof(TrueContact, object), H5T_NATIVE_INT32},
                                                {"t_contact", offsetof(TrueContact, t_contact), H5T_NATIVE_UINT32},
                                                {"t_release", offsetof(TrueContact, t_release), H5T_NATIVE_UINT32},
                                                {"point", offsetof(TrueContact, point), point.get()}});
}

template <typename Row>
std::vector<Row> ReadTable(const h5::Location& loc, const std::string& path, hid_t type) {
  size_t count = 0;
  const std::vector<char> buf = h5::ReadCompound(loc, path, type, sizeof(Row), &count);
  std::vector<Row> rows(count);
  if (count) std::memcpy(static_cast<void*>(rows.data()), buf.data(), count * sizeof(Row));
  return rows;
}

void WriteHand(const h5::Location& loc, const HandStream& h, const std::string& side, int64_t t) {
  h5::Write(loc, "/hands/" + side + "/joints", {t, kHandJoints, 7}, h.joints.data());
  h5::Write(loc, "/hands/" + side + "/tracked", {t}, h.tracked.data());
  if (!h.true_palm.empty()) h5::Write(loc, "/truth/hands/" + side + "/palm", {t, 7}, h.true_palm.data());
}

// Reads a dataset that must have exactly `want` dims; the message shows what it has.
template <typename T>
std::vector<T> ReadShaped(const h5::Location& loc, const std::string& path, const Shape& want,
                          const std::string& spec) {
  Shape dims;
  std::vector<T> v = h5::Read<T>(loc, path, &dims);
  if (dims != want) Bad(loc.file, path, "has shape " + ToString(dims) + ", expected " + spec);
  return v;
}

HandStream ReadHand(const h5::Location& loc, const std::string& side, int64_t t) {
  HandStream h;
  const std::string base = "/hands/" + side;
  h.joints = ReadShaped<float>(loc, base + "/joints", {t, kHandJoints, 7}, "(T,26,7)");
  h.tracked = ReadShaped<uint8_t>(loc, base + "/tracked", {t}, "(T)");
  if (h5::Exists(loc, "/truth" + base + "/palm"))
    h.true_palm = ReadShaped<double>(loc, "/truth" + base + "/palm", {t, 7}, "(T,7)");
  return h;
}

}  // namespace

void WriteRecording(const std::string& path, const Recording& r) {
  ValidateRecording(r, path);
  WriteAtomically(path, [&](const std::string& tmp) {
    h5::Handle file = h5::CreateFile(tmp);
    const h5::Location loc{file.get(), path};
    const int64_t t = r.frames(), n = r.objects();
    h5::WriteAttribute(loc, "/", "schema", std::string(kRecordingSchema));
    h5::WriteAttribute(loc, "/", "fps", r.fps);
    h5::WriteAttribute(loc, "/", "player", r.player);
    h5::WriteAttribute(loc, "/", "recipe", r.recipe);
    h5::WriteAttribute(loc, "/", "scene", r.scene);
    h5::WriteAttribute(loc, "/", "seed", r.seed);
    h5::WriteAttribute(loc, "/", "language", r.language);
    h5::Write(loc, "/time", {t}, r.time.data());
    h5::Write(loc, "/camera/K", {3, 3}, r.K.data());
    h5::WriteAttribute(loc, "/camera/K", "width", r.width);
    h5::WriteAttribute(loc, "/camera/K", "height", r.height);
    h5::Write(loc, "/camera/T_wc", {t, 4, 4}, r.T_wc.data());
    WriteHand(loc, r.left, "left", t);
    WriteHand(loc, r.right, "right", t);
    h5::WriteStrings(loc, "/objects/names", r.object_names);
    h5::Write(loc, "/objects/poses", {t, n, 7}, r.object_poses.data());
    h5::Write(loc, "/objects/fill", {t, n}, r.fill.data());
    h5::WriteAttribute(loc, "/objects/fill", "capacity_ml", r.capacity_ml);
    if (!r.object_scale.empty()) h5::WriteAttribute(loc, "/objects/poses", "scale", r.object_scale);
    h5::WriteCompound(loc, "/events", EventType().get(), r.events.size(), r.events.data());
    h5::Write(loc, "/progress/subtask", {t}, r.subtask.data());
    h5::WriteCompound(loc, "/progress/done", DoneType().get(), r.done.size(), r.done.data());
    if (!r.true_contacts.empty() || !r.left.true_palm.empty()) {
      const h5::Handle point = h5::ArrayType(H5T_NATIVE_DOUBLE, 3);
      h5::WriteCompound(loc, "/truth/contacts", ContactType(point).get(), r.true_contacts.size(),
                        r.true_contacts.data());
    }
    if (!r.game.empty()) {
      std::vector<uint32_t> frames;
      std::vector<uint8_t> kinds;
      std::vector<std::string> en, zh;
      for (const GameEvent& e : r.game) {
        frames.push_back(e.frame);
        kinds.push_back(e.kind);
        en.push_back(e.en);
        zh.push_back(e.zh);
      }
      const int64_t m = static_cast<int64_t>(r.game.size());
      h5::Write(loc, "/game/frame", {m}, frames.data());
      h5::Write(loc, "/game/kind", {m}, kinds.data());
      h5::WriteStrings(loc, "/game/en", en);
      h5::WriteStrings(loc, "/game/zh", zh);
    }
    if (H5Fflush(file.get(), H5F_SCOPE_GLOBAL) < 0) G2P_FAIL(path, ": flush failed (disk full?)");
  });
}

RecordingSummary ReadRecordingSummary(const std::string& path) {
  h5::Handle file = h5::OpenFile(path);
  const h5::Location loc{file.get(), path};
  if (!h5::HasAttribute(loc, "/", "schema") || h5::ReadStringAttribute(loc, "/", "schema") != kRecordingSchema)
    Bad(path, "/ (attr schema)", Str("missing or not '", kRecordingSchema, "': not a g2p recording"));
  const Shape time = h5::Dims(loc, "/time");
  if (time.size() != 1) Bad(path, "/time", "expected shape (T)");
  return {time[0], h5::ReadIntegerAttribute(loc, "/", "seed", h5::kLeastSeed, h5::kMostSeed)};
}

Recording ReadRecording(const std::string& path) {
  h5::Handle file = h5::OpenFile(path);
  const h5::Location loc{file.get(), path};
  if (!h5::HasAttribute(loc, "/", "schema")) Bad(path, "/ (attr schema)", "missing: not a g2p recording");
  const std::string schema = h5::ReadStringAttribute(loc, "/", "schema");
  if (schema != kRecordingSchema) Bad(path, "/ (attr schema)", "'" + schema + "', expected '" + kRecordingSchema + "'");
  Recording r;
  r.fps = h5::ReadNumberAttribute(loc, "/", "fps");
  r.player = h5::ReadStringAttribute(loc, "/", "player");
  r.recipe = h5::ReadStringAttribute(loc, "/", "recipe");
  r.scene = h5::ReadStringAttribute(loc, "/", "scene");
  r.seed = h5::ReadIntegerAttribute(loc, "/", "seed", h5::kLeastSeed, h5::kMostSeed);
  r.language = h5::ReadStringAttribute(loc, "/", "language");
  Shape tdims;
  r.time = h5::Read<double>(loc, "/time", &tdims);
  if (tdims.size() != 1) Bad(path, "/time", "has shape " + ToString(tdims) + ", expected (T)");
  const int64_t t = r.frames();
  const std::vector<double> k = ReadShaped<double>(loc, "/camera/K", {3, 3}, "(3,3)");
  std::copy(k.begin(), k.end(), r.K.begin());
  r.width = h5::ReadIntegerAttribute(loc, "/camera/K", "width", 1, 1 << 20);
  r.height = h5::ReadIntegerAttribute(loc, "/camera/K", "height", 1, 1 << 20);
  r.T_wc = ReadShaped<double>(loc, "/camera/T_wc", {t, 4, 4}, "(T,4,4)");
  r.left = ReadHand(loc, "left", t);
  r.right = ReadHand(loc, "right", t);
  r.object_names = h5::ReadStrings(loc, "/objects/names");
  const int64_t n = r.objects();
  r.object_poses = ReadShaped<float>(loc, "/objects/poses", {t, n, 7}, "(T,N,7)");
  r.fill = ReadShaped<float>(loc, "/objects/fill", {t, n}, "(T,N)");
  r.capacity_ml = h5::ReadFloatsAttribute(loc, "/objects/fill", "capacity_ml");
  if (h5::HasAttribute(loc, "/objects/poses", "scale"))
    r.object_scale = h5::ReadFloatsAttribute(loc, "/objects/poses", "scale");
  r.events = ReadTable<GraspEvent>(loc, "/events", EventType().get());
  r.subtask = ReadShaped<int16_t>(loc, "/progress/subtask", {t}, "(T)");
  r.done = ReadTable<SubtaskDone>(loc, "/progress/done", DoneType().get());
  if (h5::Exists(loc, "/truth/contacts")) {
    const h5::Handle point = h5::ArrayType(H5T_NATIVE_DOUBLE, 3);
    r.true_contacts = ReadTable<TrueContact>(loc, "/truth/contacts", ContactType(point).get());
  }
  if (h5::Exists(loc, "/game")) {  // optional, but whole: frame, kind, en and zh together
    const auto frames = h5::Read<uint32_t>(loc, "/game/frame");
    const auto kinds = h5::Read<uint8_t>(loc, "/game/kind");
    const auto en = h5::ReadStrings(loc, "/game/en"), zh = h5::ReadStrings(loc, "/game/zh");
    if (kinds.size() != frames.size() || en.size() != frames.size() || zh.size() != frames.size())
      Bad(path, "/game", "frame, kind, en and zh differ in length");
    for (size_t i = 0; i < frames.size(); ++i) r.game.push_back({frames[i], kinds[i], en[i], zh[i]});
  }
  ValidateRecording(r, path);
  return r;
}

}  // namespace g2p
