// Optimiser steps against closed-form updates; clipping, schedules and the EMA decay.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <vector>

#include "core/autodiff/ops.h"
#include "core/optim/optimizer.h"
#include "core/parallel/parallel.h"

namespace g2p {
namespace {

Var Param(std::vector<float> v) {
  return Parameter(Tensor::FromVector({static_cast<int64_t>(v.size())}, v));
}
void SetGrad(Var& p, std::vector<float> g) {
  p.mutable_grad() = Tensor::FromVector(p.shape(), g);
}

TEST(Sgd, MomentumMatchesTheRecurrence) {
  Var p = Param({1.0f});
  Sgd opt({{"all", {p}, 0.1}}, 0.9);
  // buf₁ = g, buf₂ = 0.9·buf₁ + g; p ← p − lr·buf
  SetGrad(p, {2.0f});
  opt.Step();
  EXPECT_FLOAT_EQ(p.value().item(), 1.0f - 0.1f * 2.0f);
  SetGrad(p, {1.0f});
  opt.Step();
  EXPECT_FLOAT_EQ(p.value().item(), 0.8f - 0.1f * (0.9f * 2.0f + 1.0f));
}

TEST(Adam, FirstStepsMatchClosedForm) {
  Var p = Param({1.0f, -2.0f});
  Adam opt({{"all", {p}, 0.01}});
  SetGrad(p, {0.5f, -3.0f});
  opt.Step();
  // Step 1: m̂ = g, v̂ = g² ⇒ Δ = −lr·g/(|g| + eps)
  EXPECT_NEAR(p.value().at({0}), 1.0 - 0.01 * 0.5 / (0.5 + 1e-8), 1e-6);  // float32: ~1 ulp
  EXPECT_NEAR(p.value().at({1}), -2.0 + 0.01, 1e-6);
  SetGrad(p, {1.0f, 0.0f});
  opt.Step();
  const double m = 0.9 * 0.1 * 0.5 + 0.1 * 1.0, v = 0.999 * 0.001 * 0.25 + 0.001 * 1.0;
  const double mhat = m / (1 - 0.81), vhat = v / (1 - 0.998001);
  EXPECT_NEAR(p.value().at({0}), 1.0 - 0.01 * 0.5 / (0.5 + 1e-8) - 0.01 * mhat / (std::sqrt(vhat) + 1e-8), 1e-6);
}

TEST(AdamW, DecaysWeightsDecoupledFromTheGradient) {
  Var a = Param({2.0f}), b = Param({2.0f});
  AdamW adamw({{"all", {a}, 0.1, 0.5}});
  Adam adam_l2({{"all", {b}, 0.1, 0.5}});
  SetGrad(a, {0.0f});
  SetGrad(b, {0.0f});
  adamw.Step();
  adam_l2.Step();
  EXPECT_NEAR(a.value().item(), 2.0 * (1 - 0.1 * 0.5), 1e-6);  // only the decay moved it
  EXPECT_NEAR(b.value().item(), 2.0 - 0.1, 1e-6);              // L2 gradient 1.0 normalised by Adam
}

TEST(Optimizer, ParameterGroupsUseTheirOwnLearningRates) {
  Var fast = Param({0.0f}), slow = Param({0.0f});
  Sgd opt({{"policy", {fast}, 1.0}, {"heads", {slow}, 0.1}});
  SetGrad(fast, {1.0f});
  SetGrad(slow, {1.0f});
  opt.SetLrFactor(0.5);
  opt.Step();
  EXPECT_FLOAT_EQ(fast.value().item(), -0.5f);
  EXPECT_FLOAT_EQ(slow.value().item(), -0.05f);
}

TEST(Optimizer, SkipsParametersWithoutGradient) {
  Var p = Param({1.0f});
  Adam opt({{"all", {p}, 0.1}});
  opt.Step();
  EXPECT_EQ(p.value().item(), 1.0f);
}

TEST(ClipGradNorm, ScalesToTheMaximumAndReportsTheNorm) {
  Var a = Param({0.0f, 0.0f}), b = Param({0.0f});
  SetGrad(a, {3.0f, 0.0f});
  SetGrad(b, {4.0f});
  EXPECT_NEAR(ClipGradNorm({a, b}, 1.0), 5.0, 1e-9);
  EXPECT_NEAR(a.grad().at({0}), 3.0 / (5.0 + 1e-6), 1e-6);
  EXPECT_NEAR(b.grad().at({0}), 4.0 / (5.0 + 1e-6), 1e-6);
  EXPECT_NEAR(ClipGradNorm({a, b}, 10.0), 1.0, 1e-5);  // below the maximum: unchanged
  EXPECT_NEAR(b.grad().at({0}), 4.0 / (5.0 + 1e-6), 1e-6);
}

// Large gradients, many spans: the norm against a long-double sum in element order, the same
// bits on one thread and two, and the rescaled gradients element for element.
TEST(ClipGradNorm, MatchesAnIndependentSumOnAnyThreadCountAndRescales) {
  std::vector<std::vector<float>> grads = {std::vector<float>(100003), std::vector<float>(17),
                                           std::vector<float>(70000)};
  long double sq = 0;
  uint64_t state = 12345;
  for (auto& g : grads)
    for (float& x : g) {
      state = state * 6364136223846793005ull + 1442695040888963407ull;
      x = static_cast<float>(static_cast<int64_t>(state >> 40) - (int64_t{1} << 23)) / float(1 << 20);
      sq += static_cast<long double>(x) * x;
    }
  const double want = std::sqrt(static_cast<double>(sq));
  double norms[2];
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    std::vector<Var> params;
    for (const auto& g : grads) {
      params.push_back(Param(std::vector<float>(g.size(), 0.0f)));
      SetGrad(params.back(), g);
    }
    norms[threads - 1] = ClipGradNorm(params, want / 2);
    for (size_t i = 0; i < grads.size(); ++i)
      for (size_t j = 0; j < grads[i].size(); j += 997)
        ASSERT_EQ(params[i].grad().data()[j],
                  static_cast<float>(grads[i][j] * (want / 2 / (norms[threads - 1] + 1e-6))));
  }
  EXPECT_NEAR(norms[0], want, want * 1e-12);  // 170,090 double additions
  EXPECT_EQ(norms[0], norms[1]);
}

TEST(Schedule, WarmupThenHalfCosine) {
  const Schedule s{.kind = Schedule::Kind::kWarmupCosine, .warmup_steps = 10, .total_steps = 110};
  EXPECT_DOUBLE_EQ(s.Factor(0), 0.0);
  EXPECT_DOUBLE_EQ(s.Factor(5), 0.5);
  EXPECT_DOUBLE_EQ(s.Factor(10), 1.0);
  EXPECT_NEAR(s.Factor(60), 0.5, 1e-12);
  EXPECT_NEAR(s.Factor(110), 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(Schedule{}.Factor(1000), 1.0);
}

TEST(Ema, DiffusionPolicyDecayAndAverage) {
  Var p = Param({0.0f});
  Ema ema({p});
  EXPECT_EQ(ema.Decay(0), 0.0);
  EXPECT_EQ(ema.Decay(1), 0.0);
  EXPECT_NEAR(ema.Decay(2), 1.0 - std::pow(2.0, -2.0 / 3.0), 1e-12);
  EXPECT_NEAR(ema.Decay(100000000), 0.9999, 1e-12);
  // Decay 0 at first copies the parameter.
  p.mutable_value().Fill(4.0f);
  ema.Update({p});
  EXPECT_EQ(ema.averaged()[0].item(), 4.0f);
  ema.Update({p});  // step 1: decay 0 again
  p.mutable_value().Fill(0.0f);
  ema.Update({p});  // step 2
  const double d = 1.0 - std::pow(2.0, -2.0 / 3.0);
  EXPECT_NEAR(ema.averaged()[0].item(), d * 4.0, 1e-6);
}

TEST(CheckFiniteStep, NamesTheStepAndTheFirstNonFiniteTermOrTheGradient) {
  const Var ok = Constant(Tensor::Scalar0(1.0f)), bad = Constant(Tensor::Scalar0(NAN));
  EXPECT_NO_THROW(CheckFiniteStep("training", 4, {{"a", ok}, {"b", ok}}, 2.0, "hint"));
  auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::exception& e) {
      return std::string(e.what());
    }
    return std::string("no throw");
  };
  EXPECT_NE(message([&] {
              CheckFiniteStep("training", 4, {{"a", ok}, {"b", bad}}, 2.0, "bad data?");
            }).find("training step 5: loss term 'b' is nan (bad data?)"),
            std::string::npos);
  EXPECT_NE(message([&] {
              CheckFiniteStep("training", 0, {{"a", ok}}, INFINITY, "x");
            }).find("training step 1: the gradient norm is inf (non-finite gradient)"),
            std::string::npos);
}

}  // namespace
}  // namespace g2p
