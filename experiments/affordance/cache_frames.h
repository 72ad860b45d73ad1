// The frames behind a feature cache's rows, found through the sources its index names: gameplay
// frames rendered again from their recordings (the hands as the cache's plain frames had them),
// task-replica frames read from its demos files. The overlays draw on them; the
// nearest-object-centroid baseline reads the objects' mask centroids of the same frames.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/data/io/demos.h"
#include "core/data/io/recording.h"
#include "learners/affordance/evaluate.h"
#include "learners/affordance/feature_cache.h"

namespace g2p::kitchen {
class Replay;
}

namespace g2p::affordance {

class CacheFrames {
 public:
  explicit CacheFrames(const std::string& cache_dir);  // reads the index's settings
  ~CacheFrames();
  bool gameplay() const { return gameplay_; }
  // The frame of `episode` (a recording, or "<demos file>/demo_<i>") as 128×128 RGB.
  std::vector<uint8_t> Rgb(const std::string& episode, int64_t frame);
  // Objects × 3 as Demo::object_centroids (u, v ∈ [0, 1], pixels) at that frame; empty when the
  // demos were recorded without them.
  std::vector<float> ObjectCentroids(const std::string& episode, int64_t frame);

 private:
  const kitchen::Replay& ReplayOf(const std::string& episode);  // a recording read once, kept
  const Demo& DemoOf(const std::string& episode, bool images);
  std::string dir_;
  nlohmann::json settings_;
  bool gameplay_ = false, plain_hands_ = true;
  int size_ = 128;  // gameplay frames' side
  std::map<std::string, Recording> recordings_;
  std::map<std::string, std::unique_ptr<kitchen::Replay>> replays_;
  std::map<std::string, DemosFile> demos_, demos_with_images_;  // images only when a frame is drawn
};

// The nearest-object-centroid baseline's distance (evaluate.h) of each of `rows` (indices into
// set's targets) in cells of the 64 grid; −1 for rows without a contact or without centroids.
// Gameplay rows render their frame's mask once per (episode, frame): DR variants share it (DR
// changes colours and light, not geometry).
std::vector<double> NearestObjectDistances(CacheFrames& frames, const CachedSet& set, const std::vector<int64_t>& rows);

// The heads' scores of `rows` of the cache at cache_dir (ScoreRows), each with its nearest-object-
// centroid distance (NearestObjectDistances) when the cache's sources are there to give it; when
// they are missing or changed, `object_unavailable` says why (the reader's message naming the
// source) and the scores go without the baseline. The one scoring of `g2p affordance eval` and the
// prior stage.
struct CacheScores {
  std::vector<RowScore> rows;
  std::string object_unavailable;  // "" when every row has its distance
};
CacheScores ScoreCacheRows(const AffordanceHeads& heads, const std::string& cache_dir, const CachedSet& set,
                           const std::vector<int64_t>& rows, int k = kReadoutPeaks);

}  // namespace g2p::affordance
