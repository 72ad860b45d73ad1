// The learned backbone's training loop (backbone_training.h).
#include "learners/backbone/backbone_training.h"

#include <chrono>
#include <cmath>
#include <fstream>
#include <future>
#include <nlohmann/json.hpp>

#include "core/io/safetensors.h"
#include "core/io/step_log.h"
#include "core/nn/checkpoint.h"
#include "core/optim/optimizer.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/backbone/scene_targets.h"

namespace g2p::backbone {
namespace {

constexpr uint64_t kTrainStream = 0, kValStream = 1;

// The training head: a 1×1 conv from the features to (classes + 2) × 4 sub-cell predictions
// (class logits, log-depth, boundary logit), reshaped to the targets' [N, Q, 4, 16, 16].
class SceneHead final : public Module {
 public:
  SceneHead(int64_t channels, int classes, Rng& rng)
      : classes_(classes), conv_(channels, (classes + 2) * kSubCells, 1, rng) {
    RegisterModule("conv", &conv_);
  }
  Var operator()(const Var& features) const {
    const int64_t n = features.shape()[0];
    return Reshape(conv_(features), {n, classes_ + 2, kSubCells, kFeatureGrid, kFeatureGrid});
  }

 private:
  int64_t classes_;
  nn::Conv2d conv_;
};

// The network and its head under one name each, as one checkpoint holds them.
struct Model final : Module {
  Model(const TrainOptions& o, Rng& rng) : net(o.net, rng), head(net.channels(), o.classes, rng) {
    RegisterModule("net", &net);
    RegisterModule("head", &head);
  }
  SceneCnn net;
  SceneHead head;
};

struct Loss {
  Var total, classes, depth, boundary;
  double depth_weight = 0;  // the pixels (in sub-cells) that hit something: depth's normaliser, ≥ 1
};

Loss SceneLoss(const Var& pred, const Tensor& targets, const TrainOptions& o) {
  const int k = o.classes;
  const Var t(targets);
  const double cells = static_cast<double>(pred.shape()[0] * kSubCells * kFeatureGrid * kFeatureGrid);
  Loss l;
  l.classes = Scale(Sum(Slice(t, 1, 0, k) * LogSoftmax(Slice(pred, 1, 0, k), 1)), -1.0 / cells);
  const Var valid = Slice(t, 1, DepthValidIndex(k), DepthValidIndex(k) + 1);
  l.depth_weight = std::max(1.0, static_cast<double>(Sum(valid).value().data()[0]));
  l.depth = Scale(Sum(valid * Abs(Slice(pred, 1, k, k + 1) - Slice(t, 1, LogDepthIndex(k), LogDepthIndex(k) + 1))),
                  1.0 / l.depth_weight);
  const Var z = Slice(pred, 1, k + 1, k + 2);  // binary cross-entropy with logits: softplus(z) − t·z
  l.boundary = Mean(Softplus(z) - Slice(t, 1, BoundaryIndex(k), BoundaryIndex(k) + 1) * z);
  l.total = l.classes + Scale(l.depth, o.depth_weight) + Scale(l.boundary, o.boundary_weight);
  return l;
}

// Sub-cells whose majority class is predicted, overall and where the majority is an object class.
struct AccuracyCounts {
  int64_t cells = 0, correct = 0, object_cells = 0, object_correct = 0;
  void Add(const Tensor& pred, const Tensor& targets, int classes, int first_object) {
    const int64_t n = pred.size(0), plane = kSubCells * kFeatureGrid * kFeatureGrid;
    for (int64_t b = 0; b < n; ++b)
      for (int64_t i = 0; i < plane; ++i) {
        const float* p = pred.data() + b * pred.size(1) * plane + i;
        const float* t = targets.data() + b * targets.size(1) * plane + i;
        int best_p = 0, best_t = 0;
        for (int c = 1; c < classes; ++c) {
          if (p[c * plane] > p[best_p * plane]) best_p = c;
          if (t[c * plane] > t[best_t * plane]) best_t = c;
        }
        ++cells;
        correct += best_p == best_t;
        if (best_t >= first_object) {
          ++object_cells;
          object_correct += best_p == best_t;
        }
      }
  }
};

SceneMetrics Validate(const Model& model, const TrainOptions& o, const BatchSource& source) {
  NoGradGuard no_grad;
  SceneMetrics m;
  AccuracyCounts counts;
  double depth_weighted = 0, valid = 0;
  for (int64_t first = 0; first < o.val_images; first += o.batch) {
    const int64_t n = std::min(o.batch, o.val_images - first);
    const SceneBatch b = source(kValStream, first, n, false);
    const Var pred = model.head(model.net(Var(b.images)));
    const Loss l = SceneLoss(pred, b.targets, o);
    m.loss += l.total.value().data()[0] * n;
    m.boundary_bce += l.boundary.value().data()[0] * n;
    depth_weighted += l.depth.value().data()[0] * l.depth_weight;
    valid += l.depth_weight;
    counts.Add(pred.value(), b.targets, o.classes, o.first_object);
    m.images += n;
  }
  m.loss /= static_cast<double>(m.images);
  m.boundary_bce /= static_cast<double>(m.images);
  m.depth_error = depth_weighted / valid;
  m.class_accuracy = static_cast<double>(counts.correct) / static_cast<double>(std::max<int64_t>(1, counts.cells));
  m.object_accuracy =
      static_cast<double>(counts.object_correct) / static_cast<double>(std::max<int64_t>(1, counts.object_cells));
  return m;
}

nlohmann::json MetricsJson(const SceneMetrics& m) {
  return {{"loss", m.loss},
          {"class_accuracy", m.class_accuracy},
          {"object_accuracy", m.object_accuracy},
          {"depth_abs_log_error", m.depth_error},
          {"boundary_bce", m.boundary_bce},
          {"images", m.images}};
}

std::future<SceneBatch> Prefetch(const BatchSource& source, const TrainOptions& o, int64_t step) {
  return std::async(std::launch::async,
                    [&source, &o, step] { return source(kTrainStream, step * o.batch, o.batch, true); });
}

}  // namespace

ConfigSchema TrainSchema(TrainOptions& o) {
  ConfigSchema s("backbone");
  o.net.Register(s);
  s.Add("steps", &o.steps, "optimiser steps");
  s.Add("batch", &o.batch, "rendered scenes per step");
  s.Add("lr", &o.lr, "peak learning rate (AdamW, warm-up + cosine)");
  s.Add("weight_decay", &o.weight_decay, "AdamW's decoupled weight decay");
  s.Add("warmup", &o.warmup, "linear warm-up steps");
  s.Add("depth_weight", &o.depth_weight, "weight of the log-depth L1 term");
  s.Add("boundary_weight", &o.boundary_weight, "weight of the class-boundary BCE term");
  s.Add("eval_every", &o.eval_every, "steps between validations (and resumable checkpoints)");
  s.Add("val_images", &o.val_images, "validation scenes (a stream of their own)");
  s.Add("seed", &o.seed, "initialisation and the scene streams");
  s.MarkAtLeast({"lr", "weight_decay", "warmup"}, 0);
  return s;
}

TrainResult Train(const TrainOptions& o, const BatchSource& source,
                  const std::function<void(const TrainProgress&)>& progress) {
  G2P_CHECK(o.classes > 1 && o.first_object >= 0 && o.first_object < o.classes, o.classes, o.first_object);
  if (o.steps <= 0 || o.batch <= 0 || o.eval_every <= 0 || o.val_images <= 0)
    G2P_FAIL("backbone training: steps, batch, eval_every and val_images must be positive");
  TrainOptions copy = o;
  CheckpointInfo info;
  info.learner = kSceneCnnLearner;
  info.config = TrainSchema(copy).Canonical() + "classes=" + std::to_string(o.classes) + "\n";
  Rng init(o.seed, 7);
  Model model(o, init);
  AdamW opt({{"backbone", model.Parameters(), o.lr, o.weight_decay}});
  TrainResult result;
  const std::string last = o.out + ".last.safetensors";
  int64_t start = 0;
  if (const auto stored = ResumeSameRun(last, model, &opt, info)) {
    start = stored->step;
    result.resumed = true;
  }
  const Schedule schedule{Schedule::Kind::kWarmupCosine, o.warmup, o.steps};
  std::ofstream log = OpenStepLog(o.out + ".jsonl", start);
  const auto t0 = std::chrono::steady_clock::now();
  TrainProgress p;
  p.steps = o.steps;
  std::future<SceneBatch> next = start < o.steps ? Prefetch(source, o, start) : std::future<SceneBatch>();
  for (int64_t step = start; step < o.steps; ++step) {
    const SceneBatch batch = next.get();
    if (step + 1 < o.steps) next = Prefetch(source, o, step + 1);
    const Loss l = SceneLoss(model.head(model.net(Var(batch.images))), batch.targets, o);
    opt.ZeroGrad();
    l.total.Backward();
    CheckFiniteStep("backbone training", step, {{"classes", l.classes}, {"depth", l.depth}, {"boundary", l.boundary}},
                    ClipGradNorm(model.Parameters(), 1.0), "non-finite images or targets?");
    opt.SetLrFactor(schedule.Factor(step));
    opt.Step();
    p.step = step + 1;
    p.loss = l.total.value().data()[0];
    p.classes = l.classes.value().data()[0];
    p.depth = l.depth.value().data()[0];
    p.boundary = l.boundary.value().data()[0];
    p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    nlohmann::json line = {{"step", p.step},   {"loss", p.loss},         {"classes", p.classes},
                           {"depth", p.depth}, {"boundary", p.boundary}, {"lr_factor", schedule.Factor(step)}};
    if (p.step % o.eval_every == 0 || p.step == o.steps) {
      model.Train(false);
      result.val = Validate(model, o, source);
      model.Train(true);
      p.val_object_accuracy = result.val.object_accuracy;
      line["val"] = MetricsJson(result.val);
      info.step = p.step;
      SaveCheckpoint(last, model, &opt, info);
    }
    log << line.dump() << "\n" << std::flush;
    if (progress) progress(p);
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  result.images_per_s = seconds > 0 ? static_cast<double>((o.steps - start) * o.batch) / seconds : 0;
  if (result.val.images == 0) result.val = Validate(model, o, source);  // resumed at the end
  info.step = o.steps;
  SaveCheckpoint(o.out, model.net, nullptr, info);
  return result;
}

}  // namespace g2p::backbone
