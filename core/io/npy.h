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

}  // namespace g2p
