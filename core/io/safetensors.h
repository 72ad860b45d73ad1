// safetensors checkpoints: 8-byte little-endian header length, a JSON header
// {name: {dtype, shape, data_offsets}, "__metadata__": {...}}, then the raw buffers.
//
// Reading accepts F32, F16, BF16 and F64 (converted to float32); writing stores F32 or F16.
// Writes are atomic (a temporary file renamed over the target). A malformed file is refused
// with a message naming the file and, where one is at fault, the tensor.
#pragma once

#include <map>
#include <string>

#include "core/tensor/tensor.h"

namespace g2p {

class Module;

enum class StorageType { kF32, kF16 };

void SaveSafetensors(const std::string& path, const std::map<std::string, Tensor>& tensors,
                     StorageType storage = StorageType::kF32, const std::map<std::string, std::string>& metadata = {});

struct SafetensorsFile {
  std::map<std::string, Tensor> tensors;
  std::map<std::string, std::string> metadata;
};
SafetensorsFile LoadSafetensors(const std::string& path);

// A module's parameters by their PyTorch names.
void SaveModule(const Module& module, const std::string& path, StorageType storage = StorageType::kF32,
                const std::map<std::string, std::string>& metadata = {});
void LoadModule(Module& module, const std::string& path);

}  // namespace g2p
