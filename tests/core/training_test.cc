// Two small end-to-end trainings that must reach a low loss, and thread-count invariance.
#include <gtest/gtest.h>

#include <cmath>

#include "core/autodiff/ops.h"
#include "core/nn/layers.h"
#include "core/optim/optimizer.h"
#include "core/parallel/parallel.h"
#include "tests/testing/tensors.h"

namespace g2p {
namespace {

TEST(Training, MlpRegressesASmoothFunction) {
  Rng rng(0);
  nn::MLP mlp({2, 64, 64, 1}, rng, nn::Activation::kGelu);
  const Tensor x = testing::RandomTensor({256, 2}, 1);
  Tensor y = Tensor::Empty({256, 1});
  for (int i = 0; i < 256; ++i) y.data()[i] = std::sin(3 * x.at({i, 0})) * x.at({i, 1});
  Adam opt({{"mlp", mlp.Parameters(), 3e-3}});
  double first = 0, last = 0;
  for (int step = 0; step < 600; ++step) {
    opt.ZeroGrad();
    const Var d = mlp(Constant(x)) - Constant(y);
    const Var loss = Mean(d * d);
    loss.Backward();
    opt.Step();
    (step == 0 ? first : last) = loss.value().item();
  }
  EXPECT_LT(last, 0.01 * first) << "first " << first << " last " << last;
  EXPECT_LT(last, 2e-3);
}

// A conv net that must put its heatmap peak on a synthetic blob.
struct BlobNet : Module {
  explicit BlobNet(Rng& rng) : c1(1, 8, 3, rng, {.pad_h = 1, .pad_w = 1}), c2(8, 1, 3, rng, {.pad_h = 1, .pad_w = 1}) {
    RegisterModule("c1", &c1);
    RegisterModule("c2", &c2);
  }
  Var operator()(const Var& x) const { return c2(Relu(c1(x))); }
  nn::Conv2d c1, c2;
};

void MakeBlobs(int n, uint64_t seed, Tensor& images, Tensor& uv) {
  Rng rng(seed);
  images = Tensor::Empty({n, 1, 16, 16});
  uv = Tensor::Empty({n, 2});
  for (int i = 0; i < n; ++i) {
    const double cx = rng.Uniform(3, 13), cy = rng.Uniform(3, 13);
    uv.data()[2 * i] = static_cast<float>(cx / 16);
    uv.data()[2 * i + 1] = static_cast<float>(cy / 16);
    for (int r = 0; r < 16; ++r)
      for (int c = 0; c < 16; ++c) {
        const double d2 = (c + 0.5 - cx) * (c + 0.5 - cx) + (r + 0.5 - cy) * (r + 0.5 - cy);
        images.data()[(i * 16 + r) * 16 + c] = static_cast<float>(std::exp(-d2 / 4.0) + 0.05 * rng.Normal());
      }
  }
}

TEST(Training, ConvNetPutsTheHeatmapPeakOnTheBlob) {
  Rng rng(2);
  BlobNet net(rng);
  Tensor images, uv, test_images, test_uv;
  MakeBlobs(64, 3, images, uv);
  MakeBlobs(32, 4, test_images, test_uv);
  Adam opt({{"net", net.Parameters(), 1e-2}});
  for (int step = 0; step < 300; ++step) {
    opt.ZeroGrad();
    const Var logits = Reshape(net(Constant(images)), {64, 16, 16});
    const Var d = SpatialSoftArgmax(logits) - Constant(uv);
    Mean(d * d).Backward();
    opt.Step();
  }
  // Held-out blobs: the arg-max cell lands within one cell of the centre.
  NoGradGuard no_grad;
  const Tensor logits = net(Constant(test_images)).value();
  int hits = 0;
  for (int i = 0; i < 32; ++i) {
    const float* m = logits.data() + i * 256;
    const int best = static_cast<int>(std::max_element(m, m + 256) - m);
    const double du = (best % 16 + 0.5) / 16 - test_uv.at({i, 0}), dv = (best / 16 + 0.5) / 16 - test_uv.at({i, 1});
    hits += std::sqrt(du * du + dv * dv) * 16 <= 1.5;
  }
  EXPECT_GE(hits, 29) << hits << "/32 peaks on the blob";
}

TEST(Training, ConvStepIsBitIdenticalForAnyThreadCount) {
  auto train = [](int threads) {
    ThreadLimit limit(threads);
    Rng rng(5);
    BlobNet net(rng);
    Tensor images, uv;
    MakeBlobs(16, 6, images, uv);
    Adam opt({{"net", net.Parameters(), 1e-2}});
    for (int step = 0; step < 3; ++step) {
      opt.ZeroGrad();
      Mean(SpatialSoftArgmax(Reshape(net(Constant(images)), {16, 16, 16}))).Backward();
      opt.Step();
    }
    return net.c1.weight.value().ToVector();
  };
  EXPECT_EQ(train(1), train(2));
}

}  // namespace
}  // namespace g2p
