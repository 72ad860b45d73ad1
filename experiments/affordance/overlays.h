// Pictures like the paper's Fig. 5: a frame with the predicted contact heatmap blended over
// it, the labelled contact (green ring), the heatmap's arg-max (red cross) and the readout's K
// peaks (yellow rings, sized by strength), and the sub-goal
// displacement (labelled and predicted) as text. Frames are re-rendered from the cache's
// recordings (gameplay) or read from its demos files (task replicas).
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learners/affordance/feature_cache.h"
#include "learners/affordance/heads.h"

namespace g2p::affordance {

// Writes up to `count` PNGs of rows (evenly spread) into dir; returns their paths.
nlohmann::json WriteOverlays(const AffordanceHeads& heads, const CachedSet& data, const std::vector<int64_t>& rows,
                             const std::string& cache_dir, const std::string& dir, const std::string& prefix, int count,
                             int peaks);

}  // namespace g2p::affordance
