// Area resampling of an RGB image to square float planes, the first step of every backbone
// that reads a fixed input size (the embedded one, the learned CNN).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

namespace g2p {

// rgb: height × width × 3 bytes, row-major → three size × size planes in [0, 1]; each output
// pixel is the mean of the input pixels it covers (at least one).
std::array<std::vector<float>, 3> ResamplePlanes(const uint8_t* rgb, int width, int height, int size);

}  // namespace g2p
