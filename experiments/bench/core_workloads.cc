// The core benchmark workloads (see core_workloads.h), measured in-process after warm-up.
#include "experiments/bench/core_workloads.h"

#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/autodiff/ops.h"
#include "core/data/backbone/backbone.h"
#include "core/nn/transformer.h"
#include "core/optim/optimizer.h"
#include "core/parallel/parallel.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "experiments/bench/measure.h"
#include "learners/affordance/heads.h"

namespace g2p::bench {
namespace {

Tensor RandomNormal(const Shape& shape, Rng& rng) {
  Tensor t = Tensor::Empty(shape);
  rng.FillNormal(t, 0.0, 1.0);
  return t;
}

affordance::HeadsTargets RandomTargets(int64_t n, Rng& rng) {
  affordance::HeadsTargets t;
  t.heatmap = Tensor::Empty({n, 64, 64});
  t.uv = Tensor::Empty({n, 2});
  rng.FillUniform(t.uv, 0.05, 0.95);
  for (int64_t i = 0; i < n; ++i) {
    const Tensor g = affordance::GaussianTarget(t.uv.data()[2 * i], t.uv.data()[2 * i + 1], 64, 2.0);
    std::copy(g.data(), g.data() + g.numel(), t.heatmap.data() + i * g.numel());
  }
  t.subgoal = RandomNormal({n, 9}, rng);
  t.contact_valid = Tensor::Full({n}, 1.0f);
  t.subgoal_valid = Tensor::Full({n}, 1.0f);
  return t;
}

double HeadsTrain(const MeasureOptions& m, int64_t channels = 384, int64_t kBatch = 64) {
  Rng rng(0);
  affordance::AffordanceHeads heads(channels, rng);
  const Var features = Constant(RandomNormal({kBatch, channels, 16, 16}, rng));
  const affordance::HeadsTargets targets = RandomTargets(kBatch, rng);
  Adam opt({{"heads", heads.Parameters(), 1e-4}});
  return ItemsPerSecond(
      [&] {
        opt.ZeroGrad();
        affordance::AffordanceLoss(heads(features), targets).total.Backward();
        opt.Step();
      },
      kBatch, m);
}

double HeadsInfer(const MeasureOptions& m) {
  constexpr int64_t kBatch = 64;
  Rng rng(1);
  affordance::AffordanceHeads heads(384, rng);
  const Var features = Constant(RandomNormal({kBatch, 384, 16, 16}, rng));
  return ItemsPerSecond(
      [&] {
        NoGradGuard no_grad;
        heads(features);
      },
      kBatch, m);
}

// The transformer workload as a module so AdamW sees all its parameters.
class ChunkTransformer final : public Module {
 public:
  explicit ChunkTransformer(Rng& rng) : head_(256, 7, rng) {
    const nn::TransformerOptions o{.d_model = 256, .nhead = 8, .dim_feedforward = 1024, .dropout = 0.0};
    for (int i = 0; i < 4; ++i) {
      layers_.push_back(std::make_unique<nn::TransformerEncoderLayer>(o, rng));
      RegisterModule("encoder.layers." + std::to_string(i), layers_.back().get());
    }
    RegisterModule("head", &head_);
  }
  Var operator()(const Var& tokens, Rng& r) const {
    Var h = tokens;
    for (const auto& l : layers_) h = (*l)(h, Tensor(), r);
    return head_(Slice(h, 1, 0, 20));  // [B, 20, 7]
  }

 private:
  std::vector<std::unique_ptr<nn::TransformerEncoderLayer>> layers_;
  nn::Linear head_;
};

double TransformerTrain(const MeasureOptions& m) {
  constexpr int64_t kBatch = 32;
  Rng rng(2);
  ChunkTransformer model(rng);
  const Var tokens = Constant(RandomNormal({kBatch, 74, 256}, rng));
  const Var target = Constant(RandomNormal({kBatch, 20, 7}, rng));
  AdamW opt({{"model", model.Parameters(), 1e-4, 1e-2}});
  Rng dropout_rng(3);
  return ItemsPerSecond(
      [&] {
        opt.ZeroGrad();
        Mean(Abs(model(tokens, dropout_rng) - target)).Backward();
        opt.Step();
      },
      kBatch, m);
}

// Frames per second of a backbone on one 128×128 frame at a time, on one thread (a rollout's
// worker encodes its frames alone; two cameras per control step).
double BackboneInferFps(const std::string& spec, const MeasureOptions& m) {
  ThreadLimit one(1);
  const std::unique_ptr<Backbone> backbone = MakeBackbone(spec);
  Rng rng(5);
  std::vector<uint8_t> rgb(128 * 128 * 3);
  for (auto& v : rgb) v = static_cast<uint8_t>(rng.Integer(0, 256));
  return ItemsPerSecond([&] { backbone->Features(rgb.data(), 128, 128); }, 1, m);
}

}  // namespace

CoreResults RunCoreWorkloads(double min_seconds, const std::string& only) {
  const MeasureOptions m{.min_seconds = min_seconds};
  CoreResults r;
  r.threads = MaxThreads();
  const std::vector<std::pair<std::string, std::function<void()>>> workloads = {
      {"heads_train_sps",
       [&] {
         r.heads_train_sps = HeadsTrain(m);
       }},
      {"heads_train_embedded_sps",  // the pipeline's shape: the embedded backbone's 40 channels, batch 32
       [&] {
         r.heads_train_embedded_sps = HeadsTrain(m, kEmbeddedChannels, 32);
       }},
      {"heads_infer_sps",
       [&] {
         r.heads_infer_sps = HeadsInfer(m);
       }},
      {"transformer_train_sps",
       [&] {
         r.transformer_train_sps = TransformerTrain(m);
       }},
      {"backbone_infer_fps",
       [&] {
         r.backbone_infer_fps = BackboneInferFps("learned", m);
         r.embedded_infer_fps = BackboneInferFps("embedded", m);
       }},
      {"gemm_gflops",
       [&] {
         r.gemm_gflops = GemmGflops(m);
       }},
  };
  bool found = only.empty();
  for (const auto& [key, run] : workloads)
    if (only.empty() || only == key) {
      run();
      found = true;
    }
  if (!found)
    G2P_FAIL("unknown workload '", only,
             "'. Available: heads_train_sps, heads_train_embedded_sps, heads_infer_sps, transformer_train_sps, "
             "backbone_infer_fps, gemm_gflops.");
  return r;
}

std::string ToJson(const CoreResults& r) {
  const nlohmann::json j = {{"heads_train_sps", r.heads_train_sps},
                            {"heads_train_embedded_sps", r.heads_train_embedded_sps},
                            {"heads_infer_sps", r.heads_infer_sps},
                            {"transformer_train_sps", r.transformer_train_sps},
                            {"backbone_infer_fps", r.backbone_infer_fps},
                            {"embedded_infer_fps", r.embedded_infer_fps},
                            {"gemm_gflops", r.gemm_gflops},
                            {"threads", r.threads}};
  return j.dump();
}

std::string ToTable(const CoreResults& r) {
  std::ostringstream os;
  os.precision(1);
  os << std::fixed << "g2p bench core (" << r.threads << " threads)\n"
     << "  heads_train_sps        " << r.heads_train_sps << "  samples/s\n"
     << "  heads_train_embedded_sps " << r.heads_train_embedded_sps << "  samples/s (C=40, batch 32)\n"
     << "  heads_infer_sps        " << r.heads_infer_sps << "  samples/s\n"
     << "  transformer_train_sps  " << r.transformer_train_sps << "  samples/s\n"
     << "  backbone_infer_fps     " << r.backbone_infer_fps << "  frames/s (learned, 128×128, 1 thread)\n"
     << "  embedded_infer_fps     " << r.embedded_infer_fps << "  frames/s (embedded, 128×128, 1 thread)\n"
     << "  gemm_gflops            " << r.gemm_gflops << "  GFLOP/s\n";
  return os.str();
}

}  // namespace g2p::bench
