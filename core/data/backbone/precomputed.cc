// The npy backbone: precomputed features by row.
#include "core/data/backbone/backbone.h"
#include "core/io/npy.h"
#include "core/util/check.h"

namespace g2p {

PrecomputedBackbone::PrecomputedBackbone(const std::string& path) : path_(path), features_(LoadNpy(path)) {
  if (features_.dim() != 4 || features_.size(2) != kFeatureGrid || features_.size(3) != kFeatureGrid)
    G2P_FAIL(path, ": shape ", ToString(features_.shape()), ", expected (N, C, 16, 16)");
}

Tensor PrecomputedBackbone::Features(const uint8_t*, int, int) const {
  G2P_FAIL(path_, ": precomputed features are read by row, not computed from images");
}

const float* PrecomputedBackbone::Row(int64_t i) const {
  G2P_CHECK(i >= 0 && i < rows(), path_, i, rows());
  return features_.data() + i * (features_.numel() / features_.size(0));
}

}  // namespace g2p
