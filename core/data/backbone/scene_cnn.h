// The learned backbone: a compact ResNet-like CNN, 128×128 RGB → [C, 16, 16], trained by
// `g2p backbone train` on randomised renders of the asset library (learners/backbone/) and then
// frozen. The weights file describes itself: its metadata holds the architecture (widths,
// blocks), so `learned:FILE` needs nothing else. `learned` alone is the network the project
// ships (core/data/backbone/weights/, with the command that made it in its README).
//
//   stem    conv3×3/2 3→w0, GroupNorm, ReLU        64×64
//   down1   conv3×3/2 w0→w1, GroupNorm, ReLU       32×32
//   down2   conv3×3/2 w1→w2, GroupNorm, ReLU       16×16
//   blocks  `blocks` × residual (conv3×3, GN, ReLU, conv3×3, GN, +x, ReLU) at w2
// The features are the last block's output: C = w2.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/data/backbone/backbone.h"
#include "core/nn/layers.h"
#include "core/util/config.h"

namespace g2p {

struct SceneCnnConfig {
  std::vector<int64_t> widths = {16, 32, 64};  // of the stem and the two down-sampling stages
  int64_t blocks = 1;                          // residual blocks at 16×16
  void Register(ConfigSchema& s);
  void Validate() const;  // throws naming the key
};

class SceneCnn final : public Module {
 public:
  SceneCnn(const SceneCnnConfig& config, Rng& rng);
  // images [N, 3, 128, 128] in [0, 1] → features [N, C, 16, 16].
  Var operator()(const Var& images) const;
  int64_t channels() const { return config_.widths.back(); }
  const SceneCnnConfig& config() const { return config_; }

 private:
  struct Stage final : Module {  // conv, GroupNorm, ReLU
    Stage(int64_t in, int64_t out, int stride, Rng& rng);
    Var operator()(const Var& x, bool relu = true) const;
    nn::Conv2d conv;
    nn::GroupNorm norm;
  };
  struct Block final : Module {
    Block(int64_t width, Rng& rng);
    Var operator()(const Var& x) const;
    Stage a, b;
  };
  SceneCnnConfig config_;
  Stage stem_, down1_, down2_;
  std::vector<std::unique_ptr<Block>> blocks_;
};

inline constexpr int kSceneCnnInput = 128;
inline constexpr const char* kSceneCnnLearner = "backbone";

// `learned` (empty path: the shipped weights) or `learned:FILE`.
std::unique_ptr<Backbone> MakeLearnedBackbone(const std::string& path);
std::string ShippedBackboneWeights();  // the path `learned` alone loads

}  // namespace g2p
