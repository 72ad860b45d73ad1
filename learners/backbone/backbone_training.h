// Training the learned backbone (core/data/backbone/scene_cnn.h) on dense labels of randomised renders
// (scene_targets.h): per 2×2 sub-cell of each 16×16 feature cell, a 1×1-conv head predicts the
// semantic class distribution (soft cross-entropy), the mean log-depth (L1 where something was hit)
// and the class-boundary fraction (binary cross-entropy). Why this objective: the affordance heads
// must find graspable parts of objects in a frame, which needs features that separate objects from
// surfaces and from each other, know what kind each is, and where its edges and height are — what
// segmentation, depth and boundaries supervise, with labels the renderer gives for free. The head
// predicts sub-cell detail from one feature cell, so the features also carry where inside the
// cell things are (the contact heatmap is 64×64, finer than the 16×16 features).
//
// The images come from a BatchSource (experiments/ renders them): scene i of step s is the
// (s·batch + i)-th of the stream, so a resumed run sees the batches an uninterrupted one would.
// Validation scenes come from a stream of their own. The loop keeps OUT.last.safetensors
// (network, head, optimiser, step) for resuming, and writes OUT with the network alone: what
// `learned:OUT` loads.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "core/data/backbone/scene_cnn.h"
#include "core/tensor/tensor.h"
#include "core/util/config.h"

namespace g2p::backbone {

struct TrainOptions {
  std::string out;  // network weights (.safetensors); OUT.last.safetensors, OUT.jsonl beside it
  SceneCnnConfig net;
  int64_t steps = 6000;
  int64_t batch = 32;
  double lr = 2e-3, weight_decay = 1e-4;
  int64_t warmup = 200;
  double depth_weight = 0.5, boundary_weight = 0.5;
  int64_t eval_every = 500;
  int64_t val_images = 256;
  int classes = 0;       // semantic classes of the renders (set by the caller from the scene library)
  int first_object = 0;  // class ids from here on are objects (the validation's object accuracy)
  uint64_t seed = 0;
};
// Every option but `out`, `classes` and `first_object`, by name; with the class count, the run's identity.
ConfigSchema TrainSchema(TrainOptions& o);

// A batch: images [N, 3, 128, 128] in [0, 1], targets [N, Q, 4, 16, 16] (scene_targets.h).
struct SceneBatch {
  Tensor images, targets;
};
// Scenes first…first+n−1 of a stream (0: training, 1: validation); augment: training only.
using BatchSource = std::function<SceneBatch(uint64_t stream, int64_t first, int64_t n, bool augment)>;

struct SceneMetrics {
  double loss = 0;
  double class_accuracy = 0;   // sub-cells whose majority class is predicted, all classes
  double object_accuracy = 0;  // the same over sub-cells whose majority is an object
  double depth_error = 0;      // mean |log-depth error| where something was hit (≈ relative error)
  double boundary_bce = 0;
  int64_t images = 0;
};

struct TrainProgress {
  int64_t step = 0, steps = 0;
  double loss = 0, classes = 0, depth = 0, boundary = 0;
  double val_object_accuracy = -1;  // −1 until the first validation
  double seconds = 0;
};

struct TrainResult {
  SceneMetrics val;  // at the end
  double images_per_s = 0;
  bool resumed = false;
};

TrainResult Train(const TrainOptions& o, const BatchSource& source,
                  const std::function<void(const TrainProgress&)>& progress = {});

}  // namespace g2p::backbone
