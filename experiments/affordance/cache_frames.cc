// Frames of a feature cache's rows.
#include "experiments/affordance/cache_frames.h"

#include <filesystem>

#include "core/util/check.h"
#include "learners/affordance/evaluate.h"
#include "learners/affordance/feature_cache.h"
#include "sim_bullet/kitchen/replay.h"
#include "sim_bullet/render/renderer.h"

namespace g2p::affordance {
namespace {

namespace fs = std::filesystem;

}  // namespace

CacheFrames::CacheFrames(const std::string& cache_dir)
    : dir_(cache_dir), settings_(nlohmann::json::parse(ReadCacheIndex(cache_dir).settings)) {
  gameplay_ = settings_.value("kind", "") == "gameplay";
  if (settings_.contains("identity")) {
    plain_hands_ = settings_["identity"].value("plain_hands", true);
    size_ = settings_["identity"].value("image", size_);  // the size the rows were rendered at
  }
}

CacheFrames::~CacheFrames() = default;

const kitchen::Replay& CacheFrames::ReplayOf(const std::string& episode) {
  const std::string path = (fs::path(settings_["sources"]["recordings_dir"].get<std::string>()) / episode).string();
  auto it = replays_.find(path);
  if (it == replays_.end()) {
    const Recording& r = recordings_.emplace(path, ReadRecording(path)).first->second;  // map nodes stay put
    it = replays_.emplace(path, std::make_unique<kitchen::Replay>(r)).first;
  }
  return *it->second;
}

const Demo& CacheFrames::DemoOf(const std::string& episode, bool images) {
  const auto slash = episode.rfind("/demo_");
  G2P_CHECK(slash != std::string::npos, dir_, ": episode '", episode, "' is not <demos file>/demo_<i>");
  const std::string file = episode.substr(0, slash);
  const size_t d = std::stoul(episode.substr(slash + 6));
  std::string path;
  for (const auto& p : settings_["sources"]["demos"])
    if (fs::path(p.get<std::string>()).filename() == file) path = p.get<std::string>();
  G2P_CHECK(!path.empty(), dir_, ": the cache's settings do not name demos file ", file);
  auto& files = images ? demos_with_images_ : demos_;
  auto it = files.find(path);
  if (it == files.end()) it = files.emplace(path, ReadDemos(path, images)).first;
  G2P_CHECK(d < it->second.demos.size(), path, ": has ", it->second.demos.size(), " demos, the cache ", dir_,
            " names demo_", d, " (rebuilt since the cache was made?)");
  return it->second.demos[d];
}

std::vector<uint8_t> CacheFrames::Rgb(const std::string& episode, int64_t frame) {
  if (gameplay_) {
    const kitchen::Replay& replay = ReplayOf(episode);
    render::Rasterizer raster;
    render::Frame f;
    raster.Render(replay.Scene(frame, plain_hands_), replay.Camera(frame, size_, size_), render::Lighting{}, f,
                  {0.6f, 0.7f, 0.8f});
    return f.rgb;
  }
  const Demo& demo = DemoOf(episode, true);
  const int64_t s = demo.image_size;
  return std::vector<uint8_t>(demo.agentview_rgb.begin() + frame * s * s * 3,
                              demo.agentview_rgb.begin() + (frame + 1) * s * s * 3);
}

std::vector<float> CacheFrames::ObjectCentroids(const std::string& episode, int64_t frame) {
  if (gameplay_) {
    const kitchen::Replay& replay = ReplayOf(episode);
    render::Rasterizer raster;
    render::Frame f;
    raster.Render(replay.Scene(frame, plain_hands_), replay.Camera(frame, size_, size_), render::Lighting{}, f);
    return render::MaskCentroids(f, replay.objects());  // the replay's objects are mask ids 0 … n − 1
  }
  const Demo& demo = DemoOf(episode, false);
  if (demo.centroid_objects == 0) return {};
  const int64_t per = 3 * demo.centroid_objects;
  G2P_CHECK(frame < demo.steps, dir_, ": row of ", episode, " at step ", frame, " beyond its ", demo.steps, " steps");
  return std::vector<float>(demo.object_centroids.begin() + frame * per,
                            demo.object_centroids.begin() + (frame + 1) * per);
}

std::vector<double> NearestObjectDistances(CacheFrames& frames, const CachedSet& set,
                                           const std::vector<int64_t>& rows) {
  std::vector<double> out(rows.size(), -1.0);
  std::map<std::pair<int64_t, int64_t>, std::vector<float>> seen;  // a frame's DR variants share its mask
  for (size_t i = 0; i < rows.size(); ++i) {
    const float* t = set.targets.data() + rows[i] * kTargetColumns;
    if (t[kContactValid] <= 0) continue;
    const std::pair<int64_t, int64_t> at{static_cast<int64_t>(t[kEpisode]), static_cast<int64_t>(t[kFrame])};
    auto it = seen.find(at);
    if (it == seen.end())
      it = seen.emplace(at, frames.ObjectCentroids(set.episodes.at(static_cast<size_t>(at.first)), at.second)).first;
    const std::vector<float>& centroids = it->second;
    if (!centroids.empty())
      out[i] = NearestCentroidDistance(centroids.data(), static_cast<int64_t>(centroids.size() / 3), t[kU], t[kV]);
  }
  return out;
}

CacheScores ScoreCacheRows(const AffordanceHeads& heads, const std::string& cache_dir, const CachedSet& set,
                           const std::vector<int64_t>& rows, int k) {
  CacheScores out{ScoreRows(heads, set.features, set.targets, rows, k), ""};
  try {  // the baseline needs the cache's sources (recordings, demos); the heads' scores do not
    CacheFrames frames(cache_dir);
    const std::vector<double> object = NearestObjectDistances(frames, set, rows);
    for (size_t i = 0; i < out.rows.size(); ++i) out.rows[i].object = object[i];
  } catch (const Error& e) {  // a missing or changed source, named by the reader
    out.object_unavailable = e.what();
  }
  return out;
}

}  // namespace g2p::affordance
