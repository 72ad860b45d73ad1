// The learned backbone's network and its Backbone wrapper (scene_cnn.h).
#include "core/data/backbone/scene_cnn.h"

#include <algorithm>
#include <numeric>

#include "core/data/backbone/resample.h"
#include "core/io/safetensors.h"
#include "core/nn/checkpoint.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "core/util/hash.h"

#ifndef G2P_BACKBONE_WEIGHTS_DIR
#error "G2P_BACKBONE_WEIGHTS_DIR must name core/data/backbone/weights (core/CMakeLists.txt sets it)"
#endif

namespace g2p {
namespace {

// GroupNorm of 8 groups where the width allows it (as diffusion_policy's blocks), fewer otherwise.
int Groups(int64_t channels) {
  return static_cast<int>(std::gcd(channels, int64_t{8}));
}

Conv2dArgs Same3x3(int stride) {
  Conv2dArgs a;
  a.stride_h = a.stride_w = stride;
  a.pad_h = a.pad_w = 1;
  return a;
}

}  // namespace

void SceneCnnConfig::Register(ConfigSchema& s) {
  s.Add("widths", &widths, "channels of the stem and the two down-sampling stages (the last is C)");
  s.Add("blocks", &blocks, "residual blocks at 16×16");
}

void SceneCnnConfig::Validate() const {
  if (widths.size() != 3)
    G2P_FAIL("backbone widths: ", widths.size(), " values, expected 3 (stem, 32×32 stage, 16×16 stage)");
  for (int64_t w : widths)
    if (w <= 0 || w > 1024) G2P_FAIL("backbone widths: ", w, " is outside [1, 1024]");
  if (blocks < 0 || blocks > 16) G2P_FAIL("backbone blocks: ", blocks, " is outside [0, 16]");
}

SceneCnn::Stage::Stage(int64_t in, int64_t out, int stride, Rng& rng)
    : conv(in, out, 3, rng, Same3x3(stride), /*bias=*/false), norm(Groups(out), out) {
  RegisterModule("conv", &conv);
  RegisterModule("norm", &norm);
}

Var SceneCnn::Stage::operator()(const Var& x, bool relu) const {
  const Var y = norm(conv(x));
  return relu ? Relu(y) : y;
}

SceneCnn::Block::Block(int64_t width, Rng& rng) : a(width, width, 1, rng), b(width, width, 1, rng) {
  RegisterModule("a", &a);
  RegisterModule("b", &b);
}

Var SceneCnn::Block::operator()(const Var& x) const {
  return Relu(b(a(x), /*relu=*/false) + x);
}

SceneCnn::SceneCnn(const SceneCnnConfig& config, Rng& rng)
    : config_((config.Validate(), config)),
      stem_(3, config.widths[0], 2, rng),
      down1_(config.widths[0], config.widths[1], 2, rng),
      down2_(config.widths[1], config.widths[2], 2, rng) {
  RegisterModule("stem", &stem_);
  RegisterModule("down1", &down1_);
  RegisterModule("down2", &down2_);
  for (int64_t i = 0; i < config.blocks; ++i) {
    blocks_.push_back(std::make_unique<Block>(config.widths[2], rng));
    RegisterModule("blocks." + std::to_string(i), blocks_.back().get());
  }
}

Var SceneCnn::operator()(const Var& images) const {
  G2P_CHECK(images.shape().size() == 4 && images.shape()[1] == 3 && images.shape()[2] == kSceneCnnInput &&
                images.shape()[3] == kSceneCnnInput,
            images.shape());
  Var x = down2_(down1_(stem_(AddScalar(Scale(images, 4.0), -2.0))));  // (x − 0.5) / 0.25
  for (const auto& b : blocks_) x = (*b)(x);
  return x;
}

namespace {

class LearnedBackbone final : public Backbone {
 public:
  LearnedBackbone(const std::string& spec, const std::string& path) {
    const CheckpointInfo info = ReadCheckpointInfo(path);
    if (info.learner != kSceneCnnLearner)
      G2P_FAIL(path, ": not backbone weights (learner '", info.learner, "'; g2p backbone train writes them)");
    SceneCnnConfig config;
    ConfigSchema schema("backbone");
    config.Register(schema);
    schema.SetCanonical(info.config, path);
    Rng rng(0);
    net_ = std::make_unique<SceneCnn>(config, rng);
    net_->Train(false);
    LoadModule(*net_, path);
    name_ = spec + "#" + info.config_hash.substr(0, 12) + "." + std::to_string(info.step);
  }
  std::string name() const override { return name_; }
  int64_t channels() const override { return net_->channels(); }

  Tensor Features(const uint8_t* rgb, int width, int height) const override {
    const auto planes = ResamplePlanes(rgb, width, height, kSceneCnnInput);
    constexpr int64_t plane = kSceneCnnInput * kSceneCnnInput;
    Tensor x = Tensor::Empty({1, 3, kSceneCnnInput, kSceneCnnInput});
    for (int c = 0; c < 3; ++c) std::copy(planes[c].begin(), planes[c].end(), x.data() + c * plane);
    NoGradGuard no_grad;
    return (*net_)(Var(x)).value().Reshape({channels(), kFeatureGrid, kFeatureGrid});
  }

 private:
  std::unique_ptr<SceneCnn> net_;
  std::string name_;
};

}  // namespace

std::string ShippedBackboneWeights() {
  return std::string(G2P_BACKBONE_WEIGHTS_DIR) + "/scene_cnn.safetensors";
}

std::unique_ptr<Backbone> MakeLearnedBackbone(const std::string& path) {
  return std::make_unique<LearnedBackbone>(path.empty() ? "learned" : "learned:" + path,
                                           path.empty() ? ShippedBackboneWeights() : path);
}

}  // namespace g2p
