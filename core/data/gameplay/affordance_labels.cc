// Eq. 1 contact labels, Eq. 2 sub-goals, and the labels file.
#include "core/data/gameplay/affordance_labels.h"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "core/data/gameplay/label_quality.h"
#include "core/data/gameplay/palm_refinement.h"
#include "core/data/io/hdf5_util.h"
#include "core/io/atomic_file.h"
#include "core/util/check.h"

namespace g2p {
namespace {

std::array<double, 7> PalmPose(const HandStream& h, int64_t t) {
  const float* p = &h.joints[t * kHandJoints * 7];
  return {p[0], p[1], p[2], p[3], p[4], p[5], p[6]};
}

Eigen::Matrix3d Rotation(const std::array<double, 7>& pose) {
  return Eigen::Quaterniond(pose[3], pose[4], pose[5], pose[6]).normalized().toRotationMatrix();
}

// π(K, T_wc · p): pixels and the camera-frame depth.
Eigen::Vector3d Project(const Recording& r, int64_t t, const Eigen::Vector3d& p) {
  Eigen::Matrix4d T;
  for (int i = 0; i < 16; ++i) T(i / 4, i % 4) = r.T_wc[t * 16 + i];
  const Eigen::Vector3d c = T.topLeftCorner<3, 3>() * p + T.topRightCorner<3, 1>();
  return {r.K[0] * c.x() / c.z() + r.K[2], r.K[4] * c.y() / c.z() + r.K[5], c.z()};
}

bool InImage(const Recording& r, const Eigen::Vector3d& uvz) {
  return uvz.z() > 0 && uvz.x() >= 0 && uvz.x() < r.width && uvz.y() >= 0 && uvz.y() < r.height;
}

int32_t GameObject(const Recording& r, int hand, uint32_t t_c) {
  int32_t best = -1;
  int64_t gap = 16;  // within half a second of the kinematic contact
  for (const GraspEvent& e : r.events)
    if (e.kind == 0 && e.hand == hand && std::abs(static_cast<int64_t>(e.frame) - t_c) < gap) {
      gap = std::abs(static_cast<int64_t>(e.frame) - t_c);
      best = e.object;
    }
  return best;
}

}  // namespace

std::array<float, 9> Subgoal(const std::array<double, 7>& c, const std::array<double, 7>& k) {
  const Eigen::Matrix3d Rc = Rotation(c), Rk = Rotation(k);
  const Eigen::Vector3d d = Rc.transpose() * (Eigen::Vector3d(k[0], k[1], k[2]) - Eigen::Vector3d(c[0], c[1], c[2]));
  const Eigen::Matrix3d rel = Rc.transpose() * Rk;
  return {float(d.x()),     float(d.y()),     float(d.z()),     float(rel(0, 0)), float(rel(1, 0)),
          float(rel(2, 0)), float(rel(0, 1)), float(rel(1, 1)), float(rel(2, 1))};  // ρ: columns 1 and 2, stacked
}

void AppendLabels(const Recording& r, uint32_t rec, const std::vector<GraspInterval>& intervals, Labels& labels,
                  bool refine) {
  const std::array<HandTemplate, 2> templates = {BuildHandTemplate(r.left), BuildHandTemplate(r.right)};
  if (labels.image_width == 0) {
    labels.image_width = r.width;
    labels.image_height = r.height;
  }
  G2P_CHECK(labels.image_width == r.width && labels.image_height == r.height,
            "recordings of one labels file share a camera size", r.width, r.height, labels.image_width,
            labels.image_height);
  const int64_t lookback = static_cast<int64_t>(std::lround(labels.H_r_s * r.fps));
  for (const GraspInterval& g : intervals) {
    const HandStream& h = r.hand(g.hand);
    GraspLabel gl;
    gl.recording = rec;
    gl.hand = static_cast<uint8_t>(g.hand);
    gl.t_c = g.t_c;
    gl.t_r = g.t_r;
    gl.t_r_kp = g.t_r_kp;
    gl.object = GameObject(r, g.hand, g.t_c);
    gl.palm_c = refine ? RefinePalm(h, g.t_c, templates[g.hand]) : PalmPose(h, g.t_c);
    gl.palm_kp = refine ? RefinePalm(h, g.t_r_kp, templates[g.hand]) : PalmPose(h, g.t_r_kp);
    gl.subgoal = Subgoal(gl.palm_c, gl.palm_kp);
    const uint32_t index = static_cast<uint32_t>(labels.grasps.size());
    labels.grasps.push_back(gl);
    const Eigen::Vector3d anchor(gl.palm_c[0], gl.palm_c[1], gl.palm_c[2]);  // p_{t_c}
    for (int64_t t = std::max<int64_t>(0, g.t_c - lookback); t <= g.t_r; ++t) {
      const bool after = t > g.t_c;
      if (after && !h.tracked[t]) {  // the current palm is unknown: a masked frame, not a guess
        labels.frames.push_back({rec, static_cast<uint32_t>(t), index, 0, 0, 0});
        continue;
      }
      const std::array<double, 7> now = PalmPose(h, t);
      const Eigen::Vector3d uvz = Project(r, t, after ? Eigen::Vector3d(now[0], now[1], now[2]) : anchor);
      const bool valid = InImage(r, uvz);
      labels.frames.push_back({rec, static_cast<uint32_t>(t), index, valid ? float(uvz.x()) : 0.0f,
                               valid ? float(uvz.y()) : 0.0f, static_cast<uint8_t>(valid)});
    }
  }
}

namespace {

void WriteSources(const h5::Location& loc, const Labels& l) {
  if (l.sources.empty()) return;
  G2P_CHECK(l.sources.size() == l.recordings.size(), "one identity per recording");
  std::vector<std::string> content;
  std::vector<int64_t> frames, seed;
  for (const RecordingIdentity& s : l.sources) {
    content.push_back(s.content);
    frames.push_back(s.frames);
    seed.push_back(s.seed);
  }
  const int64_t n = static_cast<int64_t>(l.sources.size());
  h5::WriteStrings(loc, "/recordings_content", content);
  h5::Write(loc, "/recordings_frames", {n}, frames.data());
  h5::Write(loc, "/recordings_seed", {n}, seed.data());
}

// The three identity datasets come together (or not at all, in files written before them), one
// row per recording.
std::vector<RecordingIdentity> ReadSources(const h5::Location& loc, const std::string& path, size_t recordings) {
  const bool any = h5::Exists(loc, "/recordings_content") || h5::Exists(loc, "/recordings_frames") ||
                   h5::Exists(loc, "/recordings_seed");
  if (!any) return {};
  const int64_t R = static_cast<int64_t>(recordings);
  const auto content = h5::ReadStrings(loc, "/recordings_content");
  if (content.size() != recordings)
    G2P_FAIL(path, ": /recordings_content: holds ", content.size(), " rows, expected one per recording (", R, ")");
  for (const char* ds : {"/recordings_frames", "/recordings_seed"})
    if (h5::Dims(loc, ds) != Shape{R})
      G2P_FAIL(path, ": ", ds, ": has shape ", ToString(h5::Dims(loc, ds)), ", expected ", ToString(Shape{R}));
  const auto frames = h5::Read<int64_t>(loc, "/recordings_frames");
  const auto seed = h5::Read<int64_t>(loc, "/recordings_seed");
  std::vector<RecordingIdentity> out;
  for (size_t i = 0; i < recordings; ++i) {
    if (frames[i] <= 0) G2P_FAIL(path, ": /recordings_frames: row ", i, " is ", frames[i], ", expected > 0");
    out.push_back({content[i], frames[i], seed[i]});
  }
  return out;
}

// A frame index beyond its recording's length (known only when the file records the lengths).
void CheckFrame(const std::string& path, const char* ds, size_t row, uint32_t rec, int64_t frame,
                const std::vector<RecordingIdentity>& sources) {
  if (sources.empty() || frame < sources[rec].frames) return;
  G2P_FAIL(path, ": ", ds, ": row ", row, " is frame ", frame, " of recording ", rec, ", which has ",
           sources[rec].frames, " frames");
}

// A NaN label would train the heads into NaNs (or, clamped, into a wrong target) silently.
template <typename T, size_t N>
void CheckFinite(const std::string& path, const char* ds, size_t row, const std::array<T, N>& v) {
  for (size_t k = 0; k < N; ++k)
    if (!std::isfinite(v[k])) G2P_FAIL(path, ": ", ds, ": row ", row, " holds ", v[k], " (expected finite values)");
}

}  // namespace

void WriteLabels(const std::string& path, const Labels& l) {
  WriteAtomically(path, [&](const std::string& tmp) {
    h5::Handle file = h5::CreateFile(tmp);
    const h5::Location loc{file.get(), path};
    h5::WriteAttribute(loc, "/", "schema", std::string(kLabelsSchema));
    h5::WriteAttribute(loc, "/", "H_r_s", l.H_r_s);
    h5::WriteAttribute(loc, "/", "heatmap", static_cast<int64_t>(l.heatmap));
    h5::WriteAttribute(loc, "/", "image_width", l.image_width);
    h5::WriteAttribute(loc, "/", "image_height", l.image_height);
    h5::WriteStrings(loc, "/recordings", l.recordings);
    WriteSources(loc, l);
    const int64_t g = static_cast<int64_t>(l.grasps.size()), f = static_cast<int64_t>(l.frames.size());
    std::vector<uint32_t> rec, tc, tr, tkp;
    std::vector<uint8_t> hand;
    std::vector<int32_t> object;
    std::vector<double> palm_c, palm_kp;
    std::vector<float> subgoal;
    for (const GraspLabel& x : l.grasps) {
      rec.push_back(x.recording);
      hand.push_back(x.hand);
      tc.push_back(x.t_c);
      tr.push_back(x.t_r);
      tkp.push_back(x.t_r_kp);
      object.push_back(x.object);
      palm_c.insert(palm_c.end(), x.palm_c.begin(), x.palm_c.end());
      palm_kp.insert(palm_kp.end(), x.palm_kp.begin(), x.palm_kp.end());
      subgoal.insert(subgoal.end(), x.subgoal.begin(), x.subgoal.end());
    }
    h5::Write(loc, "/grasps/recording", {g}, rec.data());
    h5::Write(loc, "/grasps/hand", {g}, hand.data());
    h5::Write(loc, "/grasps/t_c", {g}, tc.data());
    h5::Write(loc, "/grasps/t_r", {g}, tr.data());
    h5::Write(loc, "/grasps/t_r_kp", {g}, tkp.data());
    h5::Write(loc, "/grasps/object", {g}, object.data());
    h5::Write(loc, "/grasps/palm_c", {g, 7}, palm_c.data());
    h5::Write(loc, "/grasps/palm_kp", {g, 7}, palm_kp.data());
    h5::Write(loc, "/grasps/subgoal", {g, 9}, subgoal.data());
    std::vector<uint32_t> frec, frame, fgrasp;
    std::vector<float> uv;
    std::vector<uint8_t> valid;
    for (const FrameLabel& x : l.frames) {
      frec.push_back(x.recording);
      frame.push_back(x.frame);
      fgrasp.push_back(x.grasp);
      uv.push_back(x.u);
      uv.push_back(x.v);
      valid.push_back(x.valid);
    }
    h5::Write(loc, "/frames/recording", {f}, frec.data());
    h5::Write(loc, "/frames/frame", {f}, frame.data());
    h5::Write(loc, "/frames/grasp", {f}, fgrasp.data());
    h5::Write(loc, "/frames/uv", {f, 2}, uv.data());
    h5::Write(loc, "/frames/valid", {f}, valid.data());
  });
}

namespace {

// A size attribute of the root: a whole number in [1, most] (the contacts are divided by it).
int64_t PositiveSize(const h5::Location& loc, const std::string& path, const char* name, int64_t most) {
  const double v = h5::ReadNumberAttribute(loc, "/", name);
  if (!(v >= 1 && v <= static_cast<double>(most)) || v != std::floor(v))
    G2P_FAIL(path, ": / (attr ", name, "): ", v, ", expected a whole number of pixels in [1, ", most, "]");
  return static_cast<int64_t>(v);
}

}  // namespace

Labels ReadLabels(const std::string& path) {
  h5::Handle file = h5::OpenFile(path);
  const h5::Location loc{file.get(), path};
  const std::string schema = h5::HasAttribute(loc, "/", "schema") ? h5::ReadStringAttribute(loc, "/", "schema") : "";
  if (schema != kLabelsSchema) G2P_FAIL(path, ": / (attr schema): '", schema, "', expected '", kLabelsSchema, "'");
  Labels l;
  l.H_r_s = h5::ReadNumberAttribute(loc, "/", "H_r_s");
  if (!std::isfinite(l.H_r_s) || l.H_r_s < 0)
    G2P_FAIL(path, ": / (attr H_r_s): ", l.H_r_s, ", expected a finite lookback of seconds ≥ 0");
  l.heatmap = static_cast<int>(PositiveSize(loc, path, "heatmap", 1 << 16));
  l.image_width = PositiveSize(loc, path, "image_width", 1 << 20);
  l.image_height = PositiveSize(loc, path, "image_height", 1 << 20);
  l.recordings = h5::ReadStrings(loc, "/recordings");
  l.sources = ReadSources(loc, path, l.recordings.size());
  Shape dims;
  const auto rec = h5::Read<uint32_t>(loc, "/grasps/recording", &dims);
  const size_t g = rec.size();
  auto need = [&](const std::string& ds, const Shape& want) {
    if (h5::Dims(loc, ds) != want)
      G2P_FAIL(path, ": ", ds, ": has shape ", ToString(h5::Dims(loc, ds)), ", expected ", ToString(want));
  };
  const int64_t G = static_cast<int64_t>(g);
  for (const char* ds : {"/grasps/hand", "/grasps/t_c", "/grasps/t_r", "/grasps/t_r_kp", "/grasps/object"})
    need(ds, {G});
  need("/grasps/palm_c", {G, 7});
  need("/grasps/palm_kp", {G, 7});
  need("/grasps/subgoal", {G, 9});
  const auto hand = h5::Read<uint8_t>(loc, "/grasps/hand");
  const auto tc = h5::Read<uint32_t>(loc, "/grasps/t_c"), tr = h5::Read<uint32_t>(loc, "/grasps/t_r"),
             tkp = h5::Read<uint32_t>(loc, "/grasps/t_r_kp");
  const auto object = h5::Read<int32_t>(loc, "/grasps/object");
  const auto pc = h5::Read<double>(loc, "/grasps/palm_c"), pk = h5::Read<double>(loc, "/grasps/palm_kp");
  const auto sg = h5::Read<float>(loc, "/grasps/subgoal");
  for (size_t i = 0; i < g; ++i) {
    GraspLabel x;
    x.recording = rec[i];
    x.hand = hand[i];
    x.t_c = tc[i];
    x.t_r = tr[i];
    x.t_r_kp = tkp[i];
    x.object = object[i];
    std::copy_n(&pc[7 * i], 7, x.palm_c.begin());
    std::copy_n(&pk[7 * i], 7, x.palm_kp.begin());
    std::copy_n(&sg[9 * i], 9, x.subgoal.begin());
    if (x.recording >= l.recordings.size())
      G2P_FAIL(path, ": /grasps/recording: row ", i, " names recording ", x.recording, " of ", l.recordings.size());
    if (x.hand > 1) G2P_FAIL(path, ": /grasps/hand: row ", i, " is ", int(x.hand), ", expected 0 (left) or 1 (right)");
    if (x.object < -1) G2P_FAIL(path, ": /grasps/object: row ", i, " is ", x.object, ", expected −1 (unknown) or ≥ 0");
    CheckFinite(path, "/grasps/palm_c", i, x.palm_c);
    CheckFinite(path, "/grasps/palm_kp", i, x.palm_kp);
    CheckFinite(path, "/grasps/subgoal", i, x.subgoal);
    CheckFrame(path, "/grasps/t_c", i, x.recording, x.t_c, l.sources);
    CheckFrame(path, "/grasps/t_r", i, x.recording, x.t_r, l.sources);
    CheckFrame(path, "/grasps/t_r_kp", i, x.recording, x.t_r_kp, l.sources);
    l.grasps.push_back(x);
  }
  const auto frec = h5::Read<uint32_t>(loc, "/frames/recording");
  const int64_t F = static_cast<int64_t>(frec.size());
  for (const char* ds : {"/frames/frame", "/frames/grasp", "/frames/valid"}) need(ds, {F});
  need("/frames/uv", {F, 2});
  const auto frame = h5::Read<uint32_t>(loc, "/frames/frame"), fg = h5::Read<uint32_t>(loc, "/frames/grasp");
  const auto uv = h5::Read<float>(loc, "/frames/uv");
  const auto valid = h5::Read<uint8_t>(loc, "/frames/valid");
  for (int64_t i = 0; i < F; ++i) {
    if (fg[i] >= g) G2P_FAIL(path, ": /frames/grasp: row ", i, " names grasp ", fg[i], " of ", g);
    if (valid[i] > 1) G2P_FAIL(path, ": /frames/valid: row ", i, " is ", int(valid[i]), ", expected 0 or 1");
    if (frec[i] >= l.recordings.size())
      G2P_FAIL(path, ": /frames/recording: row ", i, " names recording ", frec[i], " of ", l.recordings.size());
    CheckFrame(path, "/frames/frame", static_cast<size_t>(i), frec[i], frame[i], l.sources);
    if (valid[i])
      CheckFinite(path, "/frames/uv", static_cast<size_t>(i), std::array<float, 2>{uv[2 * i], uv[2 * i + 1]});
    l.frames.push_back({frec[i], frame[i], fg[i], uv[2 * i], uv[2 * i + 1], valid[i]});
  }
  return l;
}

ContactScores ScoreContacts(const Recording& r, uint32_t rec, const Labels& labels, double grid_px) {
  ContactScores s;
  const double scale = static_cast<double>(labels.heatmap) / r.width;
  for (const FrameLabel& f : labels.frames) {
    if (f.recording != rec || !f.valid) continue;
    const GraspLabel& g = labels.grasps[f.grasp];
    if (f.frame > g.t_c) continue;  // lookback labels only
    // The true contact this grasp is, by temporal IoU ≥ 0.5 on the same hand.
    const TrueContact* truth = nullptr;
    double best = 0.5;
    for (const TrueContact& t : r.true_contacts) {
      if (t.hand != g.hand) continue;
      const double iou = TemporalIoU(g.t_c, g.t_r, t.t_contact, t.t_release);
      if (iou >= best) {
        best = iou;
        truth = &t;
      }
    }
    if (!truth) continue;
    const double* p = &r.hand(g.hand).true_palm[truth->t_contact * 7];
    const Eigen::Vector3d uvz = Project(r, f.frame, Eigen::Vector3d(p[0], p[1], p[2]));
    if (uvz.z() <= 0) continue;
    ++s.labels;
    s.hits += std::hypot(uvz.x() - f.u, uvz.y() - f.v) * scale <= grid_px;
  }
  return s;
}

void MergeLabels(Labels&& part, Labels& into) {
  if (into.image_width == 0) into.image_width = part.image_width, into.image_height = part.image_height;
  G2P_CHECK(into.image_width == part.image_width && into.image_height == part.image_height,
            "recordings of one labels file share a camera size", part.image_width, part.image_height, into.image_width,
            into.image_height);
  const uint32_t offset = static_cast<uint32_t>(into.grasps.size());
  into.grasps.insert(into.grasps.end(), part.grasps.begin(), part.grasps.end());
  into.frames.reserve(into.frames.size() + part.frames.size());
  for (FrameLabel f : part.frames) {
    f.grasp += offset;
    into.frames.push_back(f);
  }
}

SubgoalErrors ScoreSubgoals(const Recording& r, uint32_t rec, const Labels& labels) {
  SubgoalErrors e;
  // Relative motion (position in the contact frame, rotation) between two poses.
  auto relative = [](const std::array<double, 7>& c, const std::array<double, 7>& k) {
    const Eigen::Matrix3d Rc = Rotation(c);
    return std::make_pair(
        Eigen::Vector3d(Rc.transpose() * (Eigen::Vector3d(k[0], k[1], k[2]) - Eigen::Vector3d(c[0], c[1], c[2]))),
        Eigen::Matrix3d(Rc.transpose() * Rotation(k)));
  };
  auto geodesic = [](const Eigen::Matrix3d& a, const Eigen::Matrix3d& b) {
    return std::acos(std::clamp(((a * b.transpose()).trace() - 1.0) / 2.0, -1.0, 1.0));
  };
  for (const GraspLabel& g : labels.grasps) {
    if (g.recording != rec) continue;
    const HandStream& h = r.hand(g.hand);
    if (h.true_palm.empty()) return e;
    std::array<double, 7> tc{}, tk{};
    std::copy_n(&h.true_palm[g.t_c * 7], 7, tc.begin());
    std::copy_n(&h.true_palm[g.t_r_kp * 7], 7, tk.begin());
    const auto truth = relative(tc, tk), est = relative(g.palm_c, g.palm_kp),
               raw = relative(PalmPose(h, g.t_c), PalmPose(h, g.t_r_kp));
    e.position += (est.first - truth.first).norm();
    e.rotation += geodesic(est.second, truth.second);
    e.raw_position += (raw.first - truth.first).norm();
    e.raw_rotation += geodesic(raw.second, truth.second);
    ++e.grasps;
  }
  if (e.grasps) {
    e.position /= e.grasps;
    e.rotation /= e.grasps;
    e.raw_position /= e.grasps;
    e.raw_rotation /= e.grasps;
  }
  return e;
}

}  // namespace g2p
