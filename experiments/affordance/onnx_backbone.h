// The `onnx` backbone: any ONNX image model through OpenCV's dnn module, e.g. DINOv2 ViT-S/14
// exported elsewhere (docs/affordance.md: 224×224 → 16×16×384 patch tokens). The input size, the
// normalisation and the output layout are configuration, not guesses:
//   input_size  the square side the image is resized to;
//   mean, std   per channel on 0–255 RGB: x = (pixel − mean) / std;
//   layout      "nchw": the output is [1, C, 16, 16];
//               "tokens": [1, T, C] patch tokens (T = 256, or 257 with a leading class token,
//               which is dropped), row-major over the 16×16 grid.
// Lives in experiments (it needs OpenCV); implements core's Backbone interface.
#pragma once

#include <array>
#include <memory>
#include <string>

#include "core/data/backbone/backbone.h"

namespace g2p::affordance {

struct OnnxBackboneConfig {
  std::string model;
  int input_size = 224;
  std::array<double, 3> mean = {123.675, 116.28, 103.53}, std = {58.395, 57.12, 57.375};  // ImageNet
  std::string layout = "tokens";
};

std::unique_ptr<Backbone> MakeOnnxBackbone(const OnnxBackboneConfig& c);

}  // namespace g2p::affordance
