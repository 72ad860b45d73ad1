// The observation pipeline every learner shares: the frozen backbone on both cameras, pooled to a
// small token grid (4×4 per camera by default, as ResNet-18's last stage gives on 128×128), the
// policy camera's full feature map for the affordance heads, and proprio; mean–std normalisers
// fitted on the training demos and kept as checkpoint buffers. Training encodes every demo frame
// once (EncodeDemos: the backbone is frozen), rollouts encode each frame online — through the
// same Encode, so the two cannot differ.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "core/data/backbone/backbone.h"
#include "core/nn/module.h"
#include "core/util/config.h"
#include "learners/policy/learner.h"

namespace g2p::learners {

struct ObservationConfig {
  std::string backbone = "embedded";  // a backbone spec (embedded, learned[:FILE], npy:…, onnx:…)
  int pool = 4;                       // backbone cells per token side: 16/pool tokens a side
  void Register(ConfigSchema& s);
};

class ObservationEncoder {
 public:
  explicit ObservationEncoder(const ObservationConfig& config);
  int64_t channels() const { return backbone_->channels(); }
  int64_t tokens() const;  // both cameras
  // policy_features and wrist_features [C, 16, 16] (either may be null), tokens [tokens(), C].
  void Encode(const Frame& frame, Tensor* policy_features, Tensor* wrist_features, Tensor* tokens) const;

 private:
  ObservationConfig config_;
  std::unique_ptr<Backbone> backbone_;
};

// Per-dimension mean and std (buffers "mean", "std"); std is floored so a constant dimension
// (a joint that never moves in the demos) does not blow up.
class Normalizer final : public Module {
 public:
  explicit Normalizer(int64_t dim);
  void Fit(const std::vector<double>& rows, double min_std);  // rows: n × dim
  // Min–max to [−1, 1] instead (Diffusion Policy's action normaliser, whose sampler clips to
  // that range): mean = the range's centre, std = its half-width, floored at min_half_range.
  void FitRange(const std::vector<double>& rows, double min_half_range);
  void Normalize(const double* x, float* y) const;             // one row
  void Unnormalize(const float* y, double* x) const;
  int64_t dim() const { return mean_.numel(); }

 private:
  Tensor mean_, std_;  // handles on the buffers
};

// Every frame of a training set, encoded once. Row r is step index[r].second of demo index[r].first.
struct EncodedDemos {
  // [N, C, 16, 16] each, only when asked for: the affordance heads and keypoint tokens need them.
  Tensor policy_features, wrist_features;
  Tensor tokens;           // [N, T, C]
  std::vector<std::array<double, kProprioDim>> proprio;
  std::vector<std::vector<double>> privileged_state;  // per row, only when asked for (diagnostics)
  std::vector<std::pair<int, int64_t>> index;
  std::vector<int64_t> first_row;  // per demo
};
EncodedDemos EncodeDemos(const TrainSet& data, const ObservationEncoder& encoder, bool full_features,
                         bool privileged_state = false);

}  // namespace g2p::learners
