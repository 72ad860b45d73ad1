// Backbone features, token pooling, normalisers and the encoded training set.
#include "learners/policy/observation.h"

#include <algorithm>
#include <cmath>

#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"

namespace g2p::learners {

void ObservationConfig::Register(ConfigSchema& s) {
  s.Add("backbone", &backbone, "frozen image backbone: embedded, learned[:WEIGHTS], npy:F.npy or onnx:M.onnx");
  s.Add("pool", &pool, "backbone cells per image token side (16/pool tokens a side, per camera)");
}

ObservationEncoder::ObservationEncoder(const ObservationConfig& config)
    : config_(config), backbone_(MakeBackbone(config.backbone)) {
  if (config.pool < 1 || kFeatureGrid % config.pool != 0)
    G2P_FAIL("observation key 'pool' must divide ", kFeatureGrid, ", got ", config.pool);
}

int64_t ObservationEncoder::tokens() const {
  const int64_t side = kFeatureGrid / config_.pool;
  return 2 * side * side;
}

void ObservationEncoder::Encode(const Frame& f, Tensor* policy_features, Tensor* wrist_features, Tensor* tokens) const {
  G2P_CHECK(f.image_size > 0, "a frame without images", f.image_size);
  const int s = static_cast<int>(f.image_size);
  const Tensor policy = backbone_->Features(f.policy_rgb.data(), s, s);  // [C, 16, 16]
  const Tensor wrist = backbone_->Features(f.wrist_rgb.data(), s, s);
  const int64_t c = channels(), side = kFeatureGrid / config_.pool;
  if (policy_features) *policy_features = policy;
  if (wrist_features) *wrist_features = wrist;
  if (!tokens) return;
  NoGradGuard no_grad;
  std::vector<Var> pooled;
  for (const Tensor* x : {&policy, &wrist}) {
    const Var p = AvgPool2d(Var(x->Reshape({1, c, kFeatureGrid, kFeatureGrid})), config_.pool, config_.pool);
    pooled.push_back(Permute(Reshape(p, {c, side * side}), {1, 0}));  // [side², C]
  }
  *tokens = Concat(pooled, 0).value().Contiguous();  // [2·side², C]
}

Normalizer::Normalizer(int64_t dim)
    : mean_(RegisterBuffer("mean", Tensor::Zeros({dim}))), std_(RegisterBuffer("std", Tensor::Full({dim}, 1.0f))) {}

void Normalizer::Fit(const std::vector<double>& rows, double min_std) {
  const int64_t d = dim(), n = static_cast<int64_t>(rows.size()) / d;
  G2P_CHECK(n > 0 && static_cast<int64_t>(rows.size()) == n * d, rows.size(), d);
  for (int64_t k = 0; k < d; ++k) {
    double sum = 0, sq = 0;
    for (int64_t i = 0; i < n; ++i) sum += rows[i * d + k];
    const double mean = sum / n;
    for (int64_t i = 0; i < n; ++i) sq += (rows[i * d + k] - mean) * (rows[i * d + k] - mean);
    mean_.data()[k] = static_cast<float>(mean);
    std_.data()[k] = static_cast<float>(std::max(min_std, std::sqrt(sq / n)));
  }
}

void Normalizer::FitRange(const std::vector<double>& rows, double min_half_range) {
  const int64_t d = dim(), n = static_cast<int64_t>(rows.size()) / d;
  G2P_CHECK(n > 0 && static_cast<int64_t>(rows.size()) == n * d, rows.size(), d);
  for (int64_t k = 0; k < d; ++k) {
    double lo = rows[k], hi = rows[k];
    for (int64_t i = 1; i < n; ++i) {
      lo = std::min(lo, rows[i * d + k]);
      hi = std::max(hi, rows[i * d + k]);
    }
    mean_.data()[k] = static_cast<float>((lo + hi) / 2);
    std_.data()[k] = static_cast<float>(std::max(min_half_range, (hi - lo) / 2));
  }
}

void Normalizer::Normalize(const double* x, float* y) const {
  for (int64_t k = 0; k < dim(); ++k) y[k] = static_cast<float>((x[k] - mean_.data()[k]) / std_.data()[k]);
}

void Normalizer::Unnormalize(const float* y, double* x) const {
  for (int64_t k = 0; k < dim(); ++k) x[k] = static_cast<double>(y[k]) * std_.data()[k] + mean_.data()[k];
}

EncodedDemos EncodeDemos(const TrainSet& data, const ObservationEncoder& encoder, bool full_features,
                         bool privileged_state) {
  EncodedDemos e;
  for (size_t d = 0; d < data.demos.size(); ++d) {
    if (data.demos[d].image_size == 0) G2P_FAIL("demo ", d, " of ", data.task, " has no images to train on");
    e.first_row.push_back(static_cast<int64_t>(e.index.size()));
    for (int64_t t = 0; t < data.demos[d].steps; ++t) e.index.emplace_back(static_cast<int>(d), t);
  }
  const int64_t n = static_cast<int64_t>(e.index.size()), c = encoder.channels(), k = encoder.tokens();
  const int64_t cells = c * kFeatureGrid * kFeatureGrid;
  e.tokens = Tensor::Empty({n, k, c});
  if (full_features) {
    e.policy_features = Tensor::Empty({n, c, kFeatureGrid, kFeatureGrid});
    e.wrist_features = Tensor::Empty({n, c, kFeatureGrid, kFeatureGrid});
  }
  e.proprio.resize(n);
  if (privileged_state) e.privileged_state.resize(n);
  ParallelFor(n, 16, [&](int64_t lo, int64_t hi) {
    for (int64_t r = lo; r < hi; ++r) {
      const Frame f =
          FrameFromDemo(data.demos[e.index[r].first], e.index[r].second, data.InstructionOf(e.index[r].first),
                        privileged_state);
      if (privileged_state) e.privileged_state[r] = f.privileged_state;
      Tensor policy, wrist, tokens;
      encoder.Encode(f, full_features ? &policy : nullptr, full_features ? &wrist : nullptr, &tokens);
      std::copy(tokens.data(), tokens.data() + k * c, e.tokens.data() + r * k * c);
      if (full_features) {
        std::copy(policy.data(), policy.data() + cells, e.policy_features.data() + r * cells);
        std::copy(wrist.data(), wrist.data() + cells, e.wrist_features.data() + r * cells);
      }
      e.proprio[r] = Proprio(f);
    }
  });
  return e;
}

}  // namespace g2p::learners
