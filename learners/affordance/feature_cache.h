// The feature cache `g2p.features/1`: frozen-backbone features of labelled frames and their
// training targets, in shards, so pre-training reads features instead of rendering and running
// the backbone again. A directory:
//   index.json              schema, backbone, channels, grid, storage (f32|f16), the settings
//                           that made it, and the shards finished so far
//   features_<k>.npy        [n, C, 16, 16] float32 or float16 (NumPy, C order)
//   targets_<k>.npy         [n, 16] float32: u, v ∈ [0,1], contact_valid, δ (9), subgoal_valid,
//                           episode, frame, variant (domain-randomisation draw; 0 = none)
// Shards are written atomically and listed in the index only once complete, so an interrupted
// build resumes from the last finished shard. Features computed elsewhere (DINOv2 in Python,
// say) drop in as shards with an index.
#pragma once

#include <string>
#include <vector>

#include "core/io/safetensors.h"
#include "core/tensor/tensor.h"
#include "learners/affordance/feature_rows.h"

namespace g2p::affordance {

inline constexpr const char* kFeaturesSchema = "g2p.features/1";
inline constexpr int64_t kTargetColumns = 16;
enum TargetColumn : int64_t {
  kU = 0,
  kV = 1,
  kContactValid = 2,
  kSubgoal = 3,
  kSubgoalValid = 12,
  kEpisode = 13,
  kFrame = 14,
  kVariant = 15
};

struct CacheIndex {
  std::string backbone;
  int64_t channels = 0, grid = 16;
  StorageType storage = StorageType::kF32;
  std::string settings;               // what made it (JSON text); a resume must match it
  std::vector<std::string> episodes;  // episode id → name (a recording or a demo)
  bool complete = false;              // set when the build finished; a partial cache is not loaded
  struct Shard {
    std::string features, targets;
    int64_t rows = 0;
    std::string key;  // what the shard holds (recording × variant [× chunk]), for resuming
  };
  std::vector<Shard> shards;
};

CacheIndex ReadCacheIndex(const std::string& dir);  // throws if missing or malformed
bool CacheExists(const std::string& dir);
void WriteCacheIndex(const std::string& dir, const CacheIndex& index);  // atomic
// Appends one shard (files first, then the index).
void AppendShard(const std::string& dir, CacheIndex& index, const std::string& key, const Tensor& features,
                 const Tensor& targets);

struct CachedSet {
  FeatureRows features;  // [N, C, 16, 16], read from the shards on demand
  Tensor targets;        // [N, 16], in memory (64 bytes a row)
  std::vector<std::string> episodes;
};
// Refuses an incomplete cache, shards that disagree with the index and non-finite rows; the
// features are read once (checked and hashed), then on demand.
CachedSet LoadCache(const std::string& dir);

// A NaN feature or target trains the heads into NaNs or, at inference, reads out as a flat
// heatmap: refused, naming the file and the row (rows of t are the file's from first_row on).
void RequireFinite(const Tensor& t, const std::string& path, int64_t first_row = 0);
// The first row (of t's leading axis) holding a NaN or an infinity, or −1 when every value is finite.
int64_t FirstNonFiniteRow(const Tensor& t);

// What a cache was built from: "gameplay" (labels of play) or "demos" (task replicas).
std::string CacheKind(const std::string& dir);

// Episode-level split: an episode is held out for validation when a hash of its name falls in
// the lowest `fraction` (deterministic, independent of order and count).
bool IsValidationEpisode(const std::string& name, double fraction);

}  // namespace g2p::affordance
