// The learned backbone: its dense targets against a direct count, the network's shapes, the
// weights file loading as `learned:FILE` with the same features, learning on a synthetic scene
// task, exact resumption, and a file of another kind refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "core/data/backbone/backbone.h"
#include "core/data/backbone/scene_cnn.h"
#include "core/io/safetensors.h"
#include "core/nn/checkpoint.h"
#include "core/random/rng.h"
#include "learners/backbone/backbone_training.h"
#include "learners/backbone/scene_targets.h"

namespace g2p::backbone {
namespace {

namespace fs = std::filesystem;
constexpr int S = kTargetSize;

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("g2p_backbone_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// The same quantities counted per output cell (sub-cell → its 16 pixels), not per pixel.
float Reference(const std::vector<int32_t>& mask, const std::vector<float>& depth, int classes, int quantity, int sub,
                int gy, int gx) {
  const int cy = 2 * gy + sub / 2, cx = 2 * gx + sub % 2;
  double sum = 0, valid = 0, log_depth = 0;
  for (int y = 4 * cy; y < 4 * cy + 4; ++y)
    for (int x = 4 * cx; x < 4 * cx + 4; ++x) {
      const int32_t c = mask[y * S + x];
      if (quantity < classes) sum += c == quantity;
      if (depth[y * S + x] > 0) {
        valid += 1;
        log_depth += std::log(depth[y * S + x]);
      }
      bool edge = false;
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int xx = x + dx, yy = y + dy;
        edge |= xx >= 0 && yy >= 0 && xx < S && yy < S && mask[yy * S + xx] != c;
      }
      if (quantity == BoundaryIndex(classes)) sum += edge;
    }
  if (quantity == LogDepthIndex(classes)) return valid > 0 ? static_cast<float>(log_depth / valid) : 0.0f;
  if (quantity == DepthValidIndex(classes)) return static_cast<float>(valid / 16);
  return static_cast<float>(sum / 16);
}

TEST(SceneTargets, MatchADirectCountPerCell) {
  const int classes = 4;
  std::vector<int32_t> mask(S * S);
  std::vector<float> depth(S * S);
  Rng rng(1);
  for (int y = 0; y < S; ++y)
    for (int x = 0; x < S; ++x) {  // blobs of classes, some pixels with no depth
      mask[y * S + x] = static_cast<int32_t>(((x / 7) + (y / 5) * 3) % classes);
      depth[y * S + x] = (x + y) % 11 == 0 ? 0.0f : static_cast<float>(rng.Uniform(0.3, 4.0));
    }
  std::vector<float> out(TargetQuantities(classes) * kSubCells * 256);
  SceneTargets(mask.data(), depth.data(), classes, out.data());
  for (int q = 0; q < TargetQuantities(classes); ++q)
    for (int sub = 0; sub < kSubCells; ++sub)
      for (int gy = 0; gy < 16; ++gy)
        for (int gx = 0; gx < 16; ++gx)
          ASSERT_NEAR(out[((q * kSubCells + sub) * 16 + gy) * 16 + gx], Reference(mask, depth, classes, q, sub, gy, gx),
                      1e-5)
              << "quantity " << q << " sub-cell " << sub << " at " << gx << "," << gy;
}

TEST(SceneTargets, RefuseAClassOutOfRange) {
  std::vector<int32_t> mask(S * S, 0);
  std::vector<float> depth(S * S, 1.0f);
  mask[5 * S + 9] = 3;
  std::vector<float> out(TargetQuantities(3) * kSubCells * 256);
  try {
    SceneTargets(mask.data(), depth.data(), 3, out.data());
    FAIL() << "expected a throw";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("class 3 at (9, 5)"), std::string::npos) << e.what();
  }
}

TEST(SceneCnn, MapsImagesToSixteenBySixteenFeatures) {
  Rng rng(2);
  SceneCnnConfig c;
  c.widths = {8, 16, 24};
  c.blocks = 2;
  SceneCnn net(c, rng);
  Tensor x = Tensor::Zeros({2, 3, 128, 128});
  const Var y = net(Var(x));
  EXPECT_EQ(y.shape(), (Shape{2, 24, 16, 16}));
  EXPECT_EQ(net.channels(), 24);
  SceneCnnConfig bad;
  bad.widths = {8, 16};
  EXPECT_THROW(bad.Validate(), std::exception);
}

// Synthetic scenes: a grey background (class 0, depth 2 m) and one square of class 1 (reddish)
// or class 2 (bluish) at depth 1 m; deterministic in (stream, index).
SceneBatch Squares(uint64_t stream, int64_t first, int64_t n, bool) {
  const int classes = 3;
  const int64_t q = TargetQuantities(classes), per = q * kSubCells * 256, plane = S * S;
  SceneBatch b{Tensor::Empty({n, 3, S, S}), Tensor::Empty({n, q, kSubCells, 16, 16})};
  std::vector<int32_t> mask(S * S);
  std::vector<float> depth(S * S);
  for (int64_t i = 0; i < n; ++i) {
    Rng rng(stream, static_cast<uint64_t>(first + i));
    const int cls = rng.Bernoulli(0.5) ? 1 : 2, side = static_cast<int>(rng.Integer(16, 48));
    const int x0 = static_cast<int>(rng.Integer(0, S - side)), y0 = static_cast<int>(rng.Integer(0, S - side));
    const float grey = static_cast<float>(rng.Uniform(0.3, 0.7));
    float* img = b.images.data() + i * 3 * plane;
    for (int y = 0; y < S; ++y)
      for (int x = 0; x < S; ++x) {
        const bool in = x >= x0 && x < x0 + side && y >= y0 && y < y0 + side;
        mask[y * S + x] = in ? cls : 0;
        depth[y * S + x] = in ? 1.0f : 2.0f;
        const float rgb[3] = {in ? (cls == 1 ? 0.9f : 0.1f) : grey, in ? 0.2f : grey,
                              in ? (cls == 1 ? 0.1f : 0.9f) : grey};
        for (int c = 0; c < 3; ++c) img[c * plane + y * S + x] = rgb[c];
      }
    SceneTargets(mask.data(), depth.data(), classes, b.targets.data() + i * per);
  }
  return b;
}

TrainOptions Small(const std::string& out) {
  TrainOptions o;
  o.out = out;
  o.net.widths = {8, 8, 16};
  o.net.blocks = 1;
  o.batch = 4;
  o.steps = 6;
  o.warmup = 2;
  o.eval_every = 3;
  o.val_images = 8;
  o.classes = 3;
  o.first_object = 1;
  return o;
}

std::vector<double> ValidationLosses(const std::string& jsonl) {
  std::ifstream in(jsonl);
  std::vector<double> out;
  for (std::string line; std::getline(in, line);) {
    const auto j = nlohmann::json::parse(line);
    if (j.contains("val")) out.push_back(j["val"]["loss"].get<double>());
  }
  return out;
}

TEST(BackboneTraining, LearnsSyntheticScenes) {
  const std::string dir = TempDir("learns");
  TrainOptions o = Small(dir + "/net.safetensors");
  o.steps = 200;
  o.eval_every = 25;
  o.batch = 4;
  o.lr = 5e-3;
  const TrainResult r = Train(o, Squares);
  const std::vector<double> losses = ValidationLosses(o.out + ".jsonl");
  ASSERT_EQ(losses.size(), 8u);
  EXPECT_LT(losses.back(), 0.5 * losses.front()) << losses.front() << " → " << losses.back();
  EXPECT_GT(r.val.object_accuracy, 0.5);  // the squares' sub-cells, of classes 1 and 2
  fs::remove_all(dir);
}

TEST(BackboneTraining, WeightsLoadAsALearnedBackboneWithTheSameFeatures) {
  const std::string dir = TempDir("load");
  const TrainOptions o = Small(dir + "/net.safetensors");
  Train(o, Squares);
  const std::unique_ptr<Backbone> b = MakeBackbone("learned:" + o.out);
  EXPECT_EQ(b->channels(), 16);
  EXPECT_EQ(b->name().rfind("learned:" + o.out + "#", 0), 0u) << b->name();
  // The network rebuilt from the file's own metadata, fed the same image, gives the same features.
  SceneCnnConfig c = o.net;
  Rng rng(9);
  SceneCnn net(c, rng);
  LoadModule(net, o.out);
  std::vector<uint8_t> rgb(S * S * 3);
  Tensor x = Tensor::Empty({1, 3, S, S});
  for (int i = 0; i < S * S; ++i)
    for (int ch = 0; ch < 3; ++ch) {
      rgb[i * 3 + ch] = static_cast<uint8_t>((i * 7 + ch * 50) % 256);
      x.data()[ch * S * S + i] = rgb[i * 3 + ch] / 255.0f;
    }
  const Tensor want = net(Var(x)).value(), got = b->Features(rgb.data(), S, S);
  ASSERT_EQ(got.numel(), want.numel());
  for (int64_t i = 0; i < got.numel(); ++i) ASSERT_NEAR(got.data()[i], want.data()[i], 1e-5) << i;
  fs::remove_all(dir);
}

TEST(BackboneTraining, ResumesExactlyAfterAnInterruption) {
  const std::string dir = TempDir("resume");
  const TrainOptions whole = Small(dir + "/whole.safetensors");
  Train(whole, Squares);
  const TrainOptions cut = Small(dir + "/cut.safetensors");
  EXPECT_THROW(Train(cut, Squares,
                     [](const TrainProgress& p) {
                       if (p.step == 4) throw std::runtime_error("killed");
                     }),
               std::runtime_error);
  EXPECT_FALSE(fs::exists(cut.out));
  EXPECT_TRUE(Train(cut, Squares).resumed);
  const auto a = LoadSafetensors(whole.out).tensors, b = LoadSafetensors(cut.out).tensors;
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, t] : a) {
    const Tensor& u = b.at(name);
    ASSERT_EQ(t.numel(), u.numel()) << name;
    for (int64_t i = 0; i < t.numel(); ++i) ASSERT_EQ(t.data()[i], u.data()[i]) << name << "[" << i << "]";
  }
  fs::remove_all(dir);
}

TEST(BackboneTraining, AnotherKindOfCheckpointIsRefusedByName) {
  const std::string dir = TempDir("refuse");
  Rng rng(1);
  nn::Linear layer(2, 2, rng);
  CheckpointInfo info;
  info.learner = "affordance";
  SaveCheckpoint(dir + "/heads.safetensors", layer, nullptr, info);
  try {
    MakeBackbone("learned:" + dir + "/heads.safetensors");
    FAIL() << "expected a throw";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("not backbone weights (learner 'affordance'"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace g2p::backbone
