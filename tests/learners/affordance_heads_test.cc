// The affordance heads: checkpoint names and shapes, and the loss against a direct computation.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "learners/affordance/heads.h"
#include "tests/testing/tensors.h"

namespace g2p::affordance {
namespace {

TEST(AffordanceHeads, NamesAndShapesFollowTheCheckpointContract) {
  Rng rng(0);
  AffordanceHeads heads(32, rng);
  std::vector<std::string> names;
  for (const auto& [n, p] : heads.NamedParameters()) names.push_back(n + ToString(p.shape()));
  EXPECT_EQ(names,
            std::vector<std::string>(
                {"contact.conv1.weight(128,32,3,3)", "contact.conv1.bias(128)", "contact.conv2.weight(64,128,3,3)",
                 "contact.conv2.bias(64)", "contact.head.weight(1,64,1,1)", "contact.head.bias(1)",
                 "subgoal.fc1.weight(256,32)", "subgoal.fc1.bias(256)", "subgoal.fc2.weight(256,256)",
                 "subgoal.fc2.bias(256)", "subgoal.fc3.weight(9,256)", "subgoal.fc3.bias(9)"}));
  const HeadsOutput out = heads(Constant(testing::RandomTensor({2, 32, 16, 16}, 1)));
  EXPECT_EQ(out.heatmap.shape(), Shape({2, 64, 64}));
  EXPECT_EQ(out.subgoal.shape(), Shape({2, 9}));
}

// The contact head computes conv2 over the upsampled map and the head before the last upsample
// (heads.cc says why); the literal order of docs/design.md must give the same logits and the same
// gradients for the features and every contact parameter.
TEST(ContactHead, EqualsTheLiteralUpsampleThenConvolveOrder) {
  Rng rng(3);
  ContactHead head(8, rng);
  std::map<std::string, Var> p;
  for (const auto& [n, v] : head.NamedParameters()) p[n] = v;
  const Var f(testing::RandomTensor({3, 8, 16, 16}, 4), true);
  const Tensor weights = testing::RandomTensor({3, 64, 64}, 5);
  const Conv2dArgs same{.pad_h = 1, .pad_w = 1};
  auto gradients = [&](const Var& logits) {
    for (auto& [n, v] : p) v.ZeroGrad();
    Var(f).ZeroGrad();
    Sum(logits * Constant(weights)).Backward();
    std::map<std::string, Tensor> g{{"features", f.grad().Clone()}};
    for (const auto& [n, v] : p) g[n] = v.grad().Clone();
    return g;
  };
  const Var ours = head(f);
  const auto g_ours = gradients(ours);
  const Var a = UpsampleBilinear2x(Relu(Conv2d(f, p["conv1.weight"], p["conv1.bias"], same)));
  const Var h = UpsampleBilinear2x(Relu(Conv2d(a, p["conv2.weight"], p["conv2.bias"], same)));
  const Var literal = Reshape(Conv2d(h, p["head.weight"], p["head.bias"], {}), {3, 64, 64});
  const auto g_literal = gradients(literal);
  EXPECT_TRUE(testing::AllClose(ours.value(), literal.value(), 1e-5));
  for (const auto& [n, g] : g_literal) EXPECT_TRUE(testing::AllClose(g_ours.at(n), g, 1e-5)) << n;
}

HeadsTargets Targets(int64_t n, Rng& rng) {
  HeadsTargets t;
  t.uv = Tensor::Empty({n, 2});
  rng.FillUniform(t.uv, 0.1, 0.9);
  t.heatmap = Tensor::Empty({n, 64, 64});
  for (int64_t i = 0; i < n; ++i) {
    const Tensor g = GaussianTarget(t.uv.at({i, 0}), t.uv.at({i, 1}), 64, 2.0);
    std::copy(g.data(), g.data() + g.numel(), t.heatmap.data() + i * 4096);
  }
  t.subgoal = testing::RandomTensor({n, 9}, 2);
  t.contact_valid = Tensor::FromVector({n}, std::vector<float>(n, 1.0f));
  t.subgoal_valid = t.contact_valid.Clone();
  return t;
}

TEST(AffordanceLoss, HeatmapTermIsCrossEntropyComputedDirectly) {
  Rng rng(3);
  const Tensor logits = testing::RandomTensor({2, 64, 64}, 4, -2, 2);
  const HeadsTargets t = Targets(2, rng);
  const LossTerms l = AffordanceLoss({Constant(logits), Constant(testing::RandomTensor({2, 9}, 5))}, t);
  double want = 0;
  for (int i = 0; i < 2; ++i) {
    double mx = -1e30, z = 0;
    for (int c = 0; c < 4096; ++c) mx = std::max(mx, static_cast<double>(logits.data()[i * 4096 + c]));
    for (int c = 0; c < 4096; ++c) z += std::exp(logits.data()[i * 4096 + c] - mx);
    for (int c = 0; c < 4096; ++c)
      want -= t.heatmap.data()[i * 4096 + c] * (logits.data()[i * 4096 + c] - mx - std::log(z));
  }
  EXPECT_NEAR(l.heatmap.value().item(), want / 2, 1e-3);
  EXPECT_NEAR(l.total.value().item(),
              l.heatmap.value().item() + l.coord.value().item() + l.position.value().item() + l.rotation.value().item(),
              1e-4);
}

TEST(AffordanceLoss, InvalidFramesContributeNothing) {
  Rng rng(6);
  const HeadsOutput out{Constant(testing::RandomTensor({3, 64, 64}, 7)), Constant(testing::RandomTensor({3, 9}, 8))};
  HeadsTargets t = Targets(3, rng);
  t.contact_valid.data()[2] = 0.0f;
  t.subgoal_valid.data()[1] = 0.0f;
  const LossTerms before = AffordanceLoss(out, t);
  // Change the labels of the masked frames: no term may move.
  for (int c = 0; c < 4096; ++c) t.heatmap.data()[2 * 4096 + c] = c == 0 ? 1.0f : 0.0f;
  t.uv.data()[4] = 0.0f;
  for (int k = 0; k < 9; ++k) t.subgoal.data()[9 + k] = 5.0f;
  const LossTerms after = AffordanceLoss(out, t);
  EXPECT_EQ(before.heatmap.value().item(), after.heatmap.value().item());
  EXPECT_EQ(before.coord.value().item(), after.coord.value().item());
  EXPECT_EQ(before.position.value().item(), after.position.value().item());
  EXPECT_EQ(before.rotation.value().item(), after.rotation.value().item());
}

TEST(GaussianTarget, NormalisedAndPeakedAtTheLabel) {
  const Tensor g = GaussianTarget(0.25, 0.75, 64, 2.0);
  double sum = 0;
  for (float v : g.ToVector()) sum += v;
  EXPECT_NEAR(sum, 1.0, 1e-5);
  const float* d = g.data();
  const int best = static_cast<int>(std::max_element(d, d + 4096) - d);
  EXPECT_EQ(best % 64, 15);  // u = 0.25 → x = 16 lies between cells 15 and 16; centre 15.5
  EXPECT_EQ(best / 64, 47);
}

}  // namespace
}  // namespace g2p::affordance
