// NumPy .npy files (format version 1.0/2.0, C order, little-endian float32 '<f4' or float16
// '<f2'), the feature-cache format of docs/formats.md so features computed elsewhere drop in.
// Writing is atomic; reading refuses anything else with a message naming the file and what
// was expected (dtype, order, shape, size).
#pragma once

#include <string>

#include "core/io/safetensors.h"  // StorageType
#include "core/tensor/tensor.h"

namespace g2p {

void SaveNpy(const std::string& path, const Tensor& t, StorageType storage = StorageType::kF32);
Tensor LoadNpy(const std::string& path);  // float16 is widened to float32
Shape NpyShape(const std::string& path);  // reads the header only

// Where a float .npy file's data lies, checked as LoadNpy checks (dtype, C order, the file's size
// against the shape), without reading the data: for readers that fetch rows on demand.
struct NpyLayout {
  Shape shape;
  bool half = false;  // float16 ('<f2'), else float32
  size_t data_offset = 0;
};
NpyLayout ReadNpyLayout(const std::string& path);

}  // namespace g2p
