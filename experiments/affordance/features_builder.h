// Building feature caches (learners/affordance/feature_cache.h):
//  - from gameplay labels: re-render the labelled frames of each recording at 128×128 (hands as
//    the game draws them), optionally domain-randomised, run the backbone, store features and
//    the Eq. 1 / Eq. 2 targets; one shard per recording and variant, resumable;
//  - from robot demos: the stored policy-camera frames before each grasp, with the demo's
//    contact ground truth (target-domain evaluation; no sub-goal truth).
#pragma once

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "core/data/backbone/backbone.h"
#include "core/io/safetensors.h"

namespace g2p::affordance {

inline constexpr int64_t kAutoFloat16Bytes = int64_t{2} << 30;

struct GameFeatureOptions {
  std::string labels, recordings_dir;  // recordings_dir: where the labels' recordings are ("" = beside the labels)
  std::string out;
  int variants = 0;  // domain-randomised copies per frame, besides the plain one
  int stride = 2;    // every stride-th labelled frame
  uint64_t seed = 0;
  // Unset: float16 when the cache would exceed kAutoFloat16Bytes as float32 (hours of play: half
  // the disk and page cache, features rounded to 11 bits; compute stays float32), float32 below
  // it, so small caches keep their bits. A resumed cache keeps the storage it has.
  std::optional<StorageType> storage;
  int64_t auto_f16_bytes = kAutoFloat16Bytes;  // the unset storage's threshold
  // The embodiment gap: game frames show human hands, robot frames a gripper. `plain_hands =
  // false` renders the plain frames without the hands (to measure how much the heads rely on
  // them); `dr_hide_hands` hides them in that fraction of the domain-randomised variants (an
  // augmentation beyond the paper). Recorded in the cache's identity when not the defaults.
  bool plain_hands = true;
  double dr_hide_hands = 0;
};

// progress(done, total) after each shard. Returns the number of samples in the cache.
int64_t BuildGameFeatures(const Backbone& backbone, const GameFeatureOptions& o,
                          const std::function<void(int, int)>& progress = {});

struct DemoFeatureOptions {
  std::vector<std::string> demos;
  std::string out;
  int lookback_steps = 30;  // frames before each grasp (1.5 s at 20 Hz), as Eq. 1's H_r
  int stride = 3;
  StorageType storage = StorageType::kF32;
};
int64_t BuildDemoFeatures(const Backbone& backbone, const DemoFeatureOptions& o);

}  // namespace g2p::affordance
