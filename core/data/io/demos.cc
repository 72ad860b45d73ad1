// Robomimic/LIBERO-layout demonstrations: validation, atomic writing, reading.
#include "core/data/io/demos.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/data/io/demos_layout.h"
#include "core/data/io/hdf5_util.h"
#include "core/io/atomic_file.h"
#include "core/util/check.h"

namespace g2p {
namespace {

[[noreturn]] void Bad(const std::string& where, const std::string& what) {
  G2P_FAIL(where, ": ", what);
}

void ExpectCount(const std::string& where, const std::string& name, size_t got, int64_t rows, int64_t cols) {
  if (got != static_cast<size_t>(rows * cols))
    Bad(where + "/" + name, Str("holds ", got, " values, expected (", rows, ",", cols, ") = ", rows * cols));
}

void ExpectFinite(const std::string& where, const std::string& name, const std::vector<double>& v, int64_t cols) {
  for (size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i])) Bad(where + "/" + name, Str("non-finite value at step ", i / cols));
}

void ValidateCentroids(const Demo& d, const std::string& where) {
  if (d.centroid_objects == 0 && d.object_centroids.empty()) return;
  const std::string name = "affordance/object_centroids";
  if (d.centroid_objects <= 0)
    Bad(where + "/" + name, Str("holds ", d.object_centroids.size(), " values for no object"));
  ExpectCount(where, name, d.object_centroids.size(), d.steps, 3 * d.centroid_objects);
  for (size_t i = 0; i < d.object_centroids.size(); i += 3) {
    const float u = d.object_centroids[i], v = d.object_centroids[i + 1], n = d.object_centroids[i + 2];
    const bool ok = std::isfinite(u) && std::isfinite(v) && std::isfinite(n) && n >= 0 &&
                    (n == 0 ? u == 0 && v == 0 : u >= 0 && u <= 1 && v >= 0 && v <= 1);
    if (!ok)
      Bad(where + "/" + name,
          Str("step ", i / 3 / d.centroid_objects, " object ", i / 3 % d.centroid_objects, " is (", u, ", ", v, ", ", n,
              "), expected u, v in [0, 1] and a pixel count >= 0 (u = v = 0 when it is 0)"));
  }
}

std::string DemoPath(size_t i) {
  return "/data/demo_" + std::to_string(i);
}

template <typename T>
std::vector<T> ReadRows(const h5::Location& loc, const std::string& path, int64_t rows, int64_t cols,
                        const std::string& spec) {
  Shape dims;
  std::vector<T> v = h5::Read<T>(loc, path, &dims);
  const bool matrix = dims.size() == 2 && dims[0] == rows && (cols < 0 || dims[1] == cols);
  const bool vector = cols == 1 && dims.size() == 1 && dims[0] == rows;
  if (!matrix && !vector) Bad(loc.file + ": " + path, "has shape " + ToString(dims) + ", expected " + spec);
  return v;
}

void WriteGrasps(const h5::Location& loc, const std::string& base, const Demo& d) {
  const int64_t g = static_cast<int64_t>(d.grasps.size());
  std::vector<uint32_t> frame;
  std::vector<double> contact, pose;
  std::vector<float> uv;
  std::vector<uint8_t> valid;
  for (const DemoGrasp& x : d.grasps) {
    frame.push_back(x.frame);
    contact.insert(contact.end(), x.contact.begin(), x.contact.end());
    uv.insert(uv.end(), x.uv.begin(), x.uv.end());
    valid.push_back(x.valid);
    pose.insert(pose.end(), x.object_pose.begin(), x.object_pose.end());
  }
  h5::Write(loc, base + "/frame", {g}, frame.data());
  h5::Write(loc, base + "/contact", {g, 3}, contact.data());
  h5::Write(loc, base + "/uv", {g, 2}, uv.data());
  h5::Write(loc, base + "/valid", {g}, valid.data());
  h5::Write(loc, base + "/object_pose", {g, 7}, pose.data());
  h5::WriteAttribute(loc, base, "camera", std::string("agentview"));  // the obs stream, whichever camera it is
  h5::WriteAttribute(loc, base, "sensor", d.camera);
  if (d.centroid_objects > 0)
    h5::Write(loc, base + "/object_centroids", {d.steps, d.centroid_objects, 3}, d.object_centroids.data());
}

std::vector<DemoGrasp> ReadGrasps(const h5::Location& loc, const std::string& base, int64_t steps) {
  Shape dims;
  const auto frame = h5::Read<uint32_t>(loc, base + "/frame", &dims);
  const int64_t g = dims.empty() ? 0 : dims[0];
  const auto contact = ReadRows<double>(loc, base + "/contact", g, 3, "(G,3)");
  const auto uv = ReadRows<float>(loc, base + "/uv", g, 2, "(G,2)");
  const auto valid = ReadRows<uint8_t>(loc, base + "/valid", g, 1, "(G)");
  const auto pose = ReadRows<double>(loc, base + "/object_pose", g, 7, "(G,7)");
  std::vector<DemoGrasp> out(g);
  for (int64_t i = 0; i < g; ++i) {
    if (frame[i] >= static_cast<uint64_t>(steps))
      Bad(loc.file + ": " + base + "/frame", Str("grasp ", i, " at step ", frame[i], " of a ", steps, "-step demo"));
    out[i].frame = frame[i];
    std::copy_n(&contact[3 * i], 3, out[i].contact.begin());
    std::copy_n(&uv[2 * i], 2, out[i].uv.begin());
    out[i].valid = valid[i];
    std::copy_n(&pose[7 * i], 7, out[i].object_pose.begin());
  }
  return out;
}

}  // namespace

void ValidateDemo(const Demo& d, const std::string& where) {
  const int64_t t = d.steps;
  if (t <= 0) Bad(where, "has no steps");
  ExpectCount(where, "actions", d.actions.size(), t, kActionDim);
  ExpectCount(where, "rewards", d.rewards.size(), t, 1);
  ExpectCount(where, "dones", d.dones.size(), t, 1);
  ExpectCount(where, "states", d.states.size(), t, d.state_dim);
  ExpectCount(where, "obs/ee_pos", d.ee_pos.size(), t, 3);
  ExpectCount(where, "obs/ee_ori", d.ee_ori.size(), t, 3);
  ExpectCount(where, "obs/gripper_states", d.gripper_states.size(), t, 2);
  ExpectCount(where, "obs/joint_states", d.joint_states.size(), t, d.joints);
  if (d.image_size > 0) {
    ExpectCount(where, "obs/agentview_rgb", d.agentview_rgb.size(), t, d.image_size * d.image_size * 3);
    ExpectCount(where, "obs/eye_in_hand_rgb", d.eye_in_hand_rgb.size(), t, d.image_size * d.image_size * 3);
  }
  ExpectFinite(where, "actions", d.actions, kActionDim);
  for (size_t i = 0; i < d.actions.size(); ++i)
    if (std::abs(d.actions[i]) > 1.0 + 1e-9)
      Bad(where + "/actions", Str("step ", i / kActionDim, " dimension ", i % kActionDim, " is ", d.actions[i],
                                  ", expected a value in [-1, 1]"));
  ExpectFinite(where, "rewards", d.rewards, 1);
  ExpectFinite(where, "states", d.states, d.state_dim);
  ExpectFinite(where, "obs/ee_pos", d.ee_pos, 3);
  ExpectFinite(where, "obs/ee_ori", d.ee_ori, 3);
  ExpectFinite(where, "obs/gripper_states", d.gripper_states, 2);
  ExpectFinite(where, "obs/joint_states", d.joint_states, d.joints);
  for (size_t i = 0; i < d.dones.size(); ++i)
    if (d.dones[i] != 0 && d.dones[i] != 1)
      Bad(where + "/dones", Str("step ", i, " is ", d.dones[i], ", expected 0 or 1"));
  for (size_t i = 0; i < d.grasps.size(); ++i) {
    const DemoGrasp& g = d.grasps[i];
    if (g.frame >= static_cast<uint64_t>(t)) Bad(where + "/affordance/frame", Str("grasp at step ", g.frame));
    if (g.valid > 1) Bad(where + "/affordance/valid", Str("grasp ", i, " is ", int(g.valid), ", expected 0 or 1"));
    const bool finite =
        std::all_of(g.contact.begin(), g.contact.end(), [](double v) { return std::isfinite(v); }) &&
        std::all_of(g.object_pose.begin(), g.object_pose.end(), [](double v) { return std::isfinite(v); }) &&
        std::isfinite(g.uv[0]) && std::isfinite(g.uv[1]);
    if (!finite) Bad(where + "/affordance", Str("grasp ", i, " holds a non-finite contact, uv or object_pose"));
  }
  ValidateCentroids(d, where);
}

namespace {

// One demo as the group data/demo_<i>; num_samples, written last, marks it complete.
void WriteDemo(const h5::Location& loc, size_t i, const Demo& d, const DemosOptions& options) {
  const std::string base = DemoPath(i);
  const int64_t t = d.steps;
  h5::Write(loc, base + "/actions", {t, kActionDim}, d.actions.data());
  h5::Write(loc, base + "/rewards", {t}, d.rewards.data());
  h5::Write(loc, base + "/dones", {t}, d.dones.data());
  h5::Write(loc, base + "/states", {t, d.state_dim}, d.states.data());
  if (d.image_size > 0) {
    const int64_t s = d.image_size;
    h5::Write(loc, base + "/obs/agentview_rgb", {t, s, s, 3}, d.agentview_rgb.data(), true);
    h5::Write(loc, base + "/obs/eye_in_hand_rgb", {t, s, s, 3}, d.eye_in_hand_rgb.data(), true);
  }
  h5::Write(loc, base + "/obs/ee_pos", {t, 3}, d.ee_pos.data());
  h5::Write(loc, base + "/obs/ee_ori", {t, 3}, d.ee_ori.data());
  h5::Write(loc, base + "/obs/gripper_states", {t, 2}, d.gripper_states.data());
  h5::Write(loc, base + "/obs/joint_states", {t, d.joints}, d.joint_states.data());
  demos_layout::WriteEeStates(loc, base, d);
  if (options.next_obs) demos_layout::WriteNextObs(loc, base, d);
  WriteGrasps(loc, base + "/affordance", d);
  h5::WriteAttribute(loc, base, "seed", d.seed);
  h5::WriteAttribute(loc, base, "num_samples", t);
}

void Flush(hid_t file, const std::string& path) {
  if (H5Fflush(file, H5F_SCOPE_GLOBAL) < 0) G2P_FAIL(path, ": flush failed (disk full?)");
}

// The partial file's bookkeeping (on /data): demos committed, attempts that made them, samples.
constexpr const char* kCommitted = "g2p.committed_demos";
constexpr const char* kAttempts = "g2p.attempts";
constexpr const char* kSamples = "g2p.samples";

// Demos appended after the last commit (a kill between Append and Commit) are not kept.
void DropUncommitted(const h5::Location& loc, int64_t committed) {
  for (size_t i = static_cast<size_t>(committed); h5::Exists(loc, DemoPath(i)); ++i) h5::Delete(loc, DemoPath(i));
}

}  // namespace

void WriteDemos(const std::string& path, const DemosFile& f, const DemosOptions& options) {
  for (size_t i = 0; i < f.demos.size(); ++i) ValidateDemo(f.demos[i], path + ": " + DemoPath(i));
  WriteAtomically(path, [&](const std::string& tmp) {
    h5::Handle file = h5::CreateFile(tmp);
    const h5::Location loc{file.get(), path};
    h5::CreateGroups(loc, "/data");
    int64_t total = 0;
    for (size_t i = 0; i < f.demos.size(); ++i) {
      WriteDemo(loc, i, f.demos[i], options);
      total += f.demos[i].steps;
    }
    h5::WriteAttribute(loc, "/data", "env_args", f.env_args);
    demos_layout::WriteFileMetadata(loc, f.env_args, static_cast<int64_t>(f.demos.size()), total, options);
    Flush(file.get(), path);
  });
}

DemosWriter::DemosWriter(std::string path, std::string env_args, DemosOptions options)
    : path_(std::move(path)),
      partial_(path_ + ".partial"),
      env_args_(std::move(env_args)),
      options_(options),
      file_(std::make_unique<h5::Handle>()) {
  if (std::filesystem::exists(partial_) && Resume()) return;
  *file_ = h5::CreateFile(partial_);
  const h5::Location loc{file_->get(), partial_};
  h5::CreateGroups(loc, "/data");
  h5::WriteAttribute(loc, "/data", "env_args", env_args_);
  Commit(0);
}

DemosWriter::~DemosWriter() = default;

// A killed run's partial file: kept when it holds demos of the same task and seed (env_args),
// the demos past its last commit dropped; one the kill left unreadable is started over.
bool DemosWriter::Resume() {
  std::string stored;
  try {
    *file_ = h5::OpenFileForUpdate(partial_);
    const h5::Location loc{file_->get(), partial_};
    stored = h5::ReadStringAttribute(loc, "/data", "env_args");
    if (stored == env_args_) {
      count_ = h5::ReadIntegerAttribute(loc, "/data", kCommitted, 0, h5::kMostCount);
      attempts_ = h5::ReadIntegerAttribute(loc, "/data", kAttempts, 0, h5::kMostCount);
      samples_ = h5::ReadIntegerAttribute(loc, "/data", kSamples, 0, h5::kMostCount);
      DropUncommitted(loc, count_);
    }
  } catch (const std::exception&) {
    *file_ = h5::Handle();
    std::filesystem::remove(partial_);
    count_ = attempts_ = samples_ = 0;
    return false;
  }
  if (stored != env_args_) {
    *file_ = h5::Handle();
    G2P_FAIL(partial_, ": a killed run's demos of another task or seed; remove it, or name another output");
  }
  return true;
}

void DemosWriter::Append(const Demo& d) {
  const size_t i = static_cast<size_t>(count_ + uncommitted_);
  ValidateDemo(d, path_ + ": " + DemoPath(i));
  WriteDemo(h5::Location{file_->get(), partial_}, i, d, options_);
  ++uncommitted_;
  pending_samples_ += d.steps;
}

void DemosWriter::Commit(int64_t attempts) {
  const h5::Location loc{file_->get(), partial_};
  count_ += uncommitted_;
  samples_ += pending_samples_;
  uncommitted_ = pending_samples_ = 0;
  attempts_ = attempts;
  h5::WriteAttribute(loc, "/data", kCommitted, count_);
  h5::WriteAttribute(loc, "/data", kAttempts, attempts_);
  h5::WriteAttribute(loc, "/data", kSamples, samples_);
  Flush(file_->get(), partial_);
}

int64_t DemosWriter::Finish() {
  const h5::Location loc{file_->get(), partial_};
  DropUncommitted(loc, count_);
  demos_layout::WriteFileMetadata(loc, env_args_, count_, samples_, options_);
  for (const char* a : {kCommitted, kAttempts, kSamples}) h5::DeleteAttribute(loc, "/data", a);
  Flush(file_->get(), partial_);
  *file_ = h5::Handle();
  SyncFile(partial_);
  std::error_code ec;
  std::filesystem::rename(partial_, path_, ec);
  if (ec) G2P_FAIL(path_, ": cannot move the finished file into place: ", ec.message());
  return samples_;
}

void DemosWriter::Abandon() {
  *file_ = h5::Handle();
  std::filesystem::remove(partial_);
}

DemosFile ReadDemos(const std::string& path, bool images) {
  h5::Handle file = h5::OpenFile(path);
  const h5::Location loc{file.get(), path};
  if (!h5::Exists(loc, "/data")) Bad(path + ": /data", "missing: not a robomimic-layout demos file");
  DemosFile f;
  f.env_args = h5::HasAttribute(loc, "/data", "env_args") ? h5::ReadStringAttribute(loc, "/data", "env_args") : "{}";
  if (h5::HasAttribute(loc, "/data", "problem_info"))
    f.problem_info = h5::ReadStringAttribute(loc, "/data", "problem_info");
  if (h5::HasAttribute(loc, "/data", "g2p_format") &&
      h5::ReadStringAttribute(loc, "/data", "g2p_format") != kDemosFormat)
    Bad(path + ": /data", "attribute g2p_format is '" + h5::ReadStringAttribute(loc, "/data", "g2p_format") +
                              "', expected '" + kDemosFormat + "' (a newer g2p wrote it)");
  const std::string convention = demos_layout::ImageConventionOf(loc);
  if (convention != "opencv" && convention != "opengl")
    Bad(path + ": /data", "attribute macros_image_convention is '" + convention + "', expected opencv or opengl");
  int64_t total = 0;
  for (size_t i = 0; h5::Exists(loc, DemoPath(i)); ++i) {
    const std::string base = DemoPath(i);
    Demo d;
    Shape dims;
    d.actions = h5::Read<double>(loc, base + "/actions", &dims);
    if (dims.size() != 2 || dims[1] != kActionDim)
      Bad(path + ": " + base + "/actions", "has shape " + ToString(dims) + ", expected (T,7)");
    const int64_t t = d.steps = dims[0];
    if (!h5::HasAttribute(loc, base, "num_samples")) Bad(path + ": " + base, "attribute num_samples missing");
    if (h5::ReadIntegerAttribute(loc, base, "num_samples", 0, h5::kMostCount) != t)
      Bad(path + ": " + base, Str("num_samples disagrees with actions' ", t, " steps"));
    if (h5::HasAttribute(loc, base, "seed")) d.seed = h5::ReadIntegerAttribute(loc, base, "seed", h5::kLeastSeed, h5::kMostSeed);
    d.rewards = ReadRows<double>(loc, base + "/rewards", t, 1, "(T)");
    d.dones = ReadRows<int64_t>(loc, base + "/dones", t, 1, "(T)");
    d.states = ReadRows<double>(loc, base + "/states", t, -1, "(T,S)");
    d.state_dim = t > 0 ? static_cast<int64_t>(d.states.size()) / t : 0;
    d.ee_pos = ReadRows<double>(loc, base + "/obs/ee_pos", t, 3, "(T,3)");
    d.ee_ori = ReadRows<double>(loc, base + "/obs/ee_ori", t, 3, "(T,3)");
    d.gripper_states = ReadRows<double>(loc, base + "/obs/gripper_states", t, 2, "(T,2)");
    d.joint_states = ReadRows<double>(loc, base + "/obs/joint_states", t, -1, "(T,J)");
    d.joints = t > 0 ? static_cast<int64_t>(d.joint_states.size()) / t : 0;
    // The two cameras come together: one without the other would leave a policy half blind.
    if (h5::Exists(loc, base + "/obs/agentview_rgb") != h5::Exists(loc, base + "/obs/eye_in_hand_rgb"))
      Bad(path + ": " + base + "/obs", "holds one of agentview_rgb and eye_in_hand_rgb, expected both or neither");
    if (images && h5::Exists(loc, base + "/obs/agentview_rgb")) {
      d.agentview_rgb = h5::Read<uint8_t>(loc, base + "/obs/agentview_rgb", &dims);
      if (dims.size() != 4 || dims[0] != t || dims[1] != dims[2] || dims[3] != 3)
        Bad(path + ": " + base + "/obs/agentview_rgb", "has shape " + ToString(dims) + ", expected (T,H,H,3)");
      d.image_size = dims[1];
      d.eye_in_hand_rgb = h5::Read<uint8_t>(loc, base + "/obs/eye_in_hand_rgb", &dims);
      if (dims != Shape{t, d.image_size, d.image_size, 3})
        Bad(path + ": " + base + "/obs/eye_in_hand_rgb", "has shape " + ToString(dims) + ", expected as agentview_rgb");
    }
    if (h5::Exists(loc, base + "/affordance")) {
      d.grasps = ReadGrasps(loc, base + "/affordance", t);
      d.camera = h5::ReadStringAttribute(loc, base + "/affordance",
                                         h5::HasAttribute(loc, base + "/affordance", "sensor") ? "sensor" : "camera");
      if (h5::Exists(loc, base + "/affordance/object_centroids")) {
        d.object_centroids = h5::Read<float>(loc, base + "/affordance/object_centroids", &dims);
        if (dims.size() != 3 || dims[0] != t || dims[2] != 3)
          Bad(path + ": " + base + "/affordance/object_centroids",
              "has shape " + ToString(dims) + ", expected (T,M,3) with T = " + std::to_string(t));
        d.centroid_objects = dims[1];
      }
    }
    if (convention == "opengl" && d.image_size > 0) demos_layout::ToTopRowFirst(d);
    ValidateDemo(d, path + ": " + base);
    total += t;
    f.demos.push_back(std::move(d));
  }
  if (f.demos.empty()) Bad(path + ": /data", "holds no demo_0");
  if (h5::HasAttribute(loc, "/data", "total") &&
      h5::ReadIntegerAttribute(loc, "/data", "total", 0, h5::kMostCount) != total)
    Bad(path + ": /data", Str("attribute total disagrees with the demos' ", total, " samples"));
  return f;
}

}  // namespace g2p
