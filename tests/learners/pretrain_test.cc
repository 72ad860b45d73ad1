// Pre-training: the feature cache round trip and its checks, the episode split, learning on a
// synthetic task, and exact resumption.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <numeric>
#include <set>

#include "core/io/half.h"
#include "core/io/safetensors.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "learners/affordance/pretrain.h"

namespace g2p::affordance {
namespace {

namespace fs = std::filesystem;

std::string TempDir(const std::string& name) {
  const fs::path p = fs::temp_directory_path() / ("g2p_pretrain_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

// A synthetic cache: 8 episodes of 24 rows; one bright 1×1 patch in channel 0 marks the contact.
CachedSet Synthetic() {
  CachedSet d;
  const int64_t n = 192, c = 8;
  Tensor features = Tensor::Zeros({n, c, 16, 16});
  d.targets = Tensor::Zeros({n, kTargetColumns});
  Rng rng(3);
  for (int e = 0; e < 8; ++e) d.episodes.push_back("episode_" + std::to_string(e));
  for (int64_t i = 0; i < n; ++i) {
    const int64_t px = rng.Integer(1, 15), py = rng.Integer(1, 15);
    features.data()[((i * c) * 16 + py) * 16 + px] = 1.0f;
    for (int64_t k = 1; k < c; ++k) features.data()[(i * c + k) * 256 + rng.Integer(0, 256)] = 0.2f;
    float* t = d.targets.data() + i * kTargetColumns;
    t[kU] = (px + 0.5f) / 16, t[kV] = (py + 0.5f) / 16, t[kContactValid] = 1;
    t[kSubgoal + 3] = 1, t[kSubgoal + 7] = 1;  // identity rotation; zero displacement
    t[kSubgoalValid] = 1, t[kEpisode] = static_cast<float>(i / 24);
  }
  d.features = FeatureRows(features);
  return d;
}

// Every row of a set's features, in order.
Tensor AllRows(const FeatureRows& f) {
  std::vector<int64_t> rows(static_cast<size_t>(f.rows()));
  std::iota(rows.begin(), rows.end(), 0);
  return f.Gather(rows);
}

TEST(FeatureCache, ShardsRoundTripAndABrokenIndexIsNamed) {
  const std::string dir = TempDir("cache");
  const CachedSet d = Synthetic();
  CacheIndex x;
  x.backbone = "test";
  x.channels = 8;
  x.episodes = d.episodes;
  AppendShard(dir, x, "a", AllRows(d.features), d.targets);
  try {  // appended but not finished: a build under way, or one that was killed
    LoadCache(dir);
    ADD_FAILURE() << "an incomplete cache was loaded";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("an incomplete cache"), std::string::npos) << e.what();
  }
  x.complete = true;
  WriteCacheIndex(dir, x);
  const CachedSet back = LoadCache(dir);
  // Read back row by row from the shard (pread), the same values and the same content hash as
  // the rows held in memory.
  EXPECT_EQ(back.features.rows(), d.features.rows());
  EXPECT_EQ(back.features.channels(), d.features.channels());
  EXPECT_EQ(AllRows(back.features).ToVector(), AllRows(d.features).ToVector());
  EXPECT_EQ(back.features.content_hash(), d.features.content_hash());
  EXPECT_EQ(back.features.Gather({191, 0, 191}).ToVector(), d.features.Gather({191, 0, 191}).ToVector());
  EXPECT_EQ(back.targets.ToVector(), d.targets.ToVector());
  EXPECT_EQ(back.episodes, d.episodes);
  x.channels = 9;  // an index that disagrees with its shards
  WriteCacheIndex(dir, x);
  try {
    LoadCache(dir);
    ADD_FAILURE() << "a shard of the wrong shape was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("features_00000.npy"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(FeatureCache, HalfShardsReadBackAsTheirRoundedValuesAndTrainAsInMemory) {
  // Shards in float16, two of them: gathered rows are the float16-rounded values, from the right
  // shard, and pre-training from the cache ends with the weights of pre-training on those rows
  // held in memory (the cache changes where rows come from, not what training sees).
  const std::string dir = TempDir("half");
  const CachedSet d = Synthetic();
  Tensor rows = AllRows(d.features);
  rows.data()[5] = 0.1234567f;  // not representable in float16
  CacheIndex x;
  x.backbone = "test";
  x.channels = 8;
  x.episodes = d.episodes;
  x.storage = StorageType::kF16;
  const int64_t half = rows.size(0) / 2, per = rows.numel() / rows.size(0);
  Tensor a = Tensor::Empty({half, 8, 16, 16}), b = Tensor::Empty({rows.size(0) - half, 8, 16, 16});
  std::copy_n(rows.data(), a.numel(), a.data());
  std::copy_n(rows.data() + half * per, b.numel(), b.data());
  Tensor ta = Tensor::Empty({half, kTargetColumns}), tb = Tensor::Empty({rows.size(0) - half, kTargetColumns});
  std::copy_n(d.targets.data(), ta.numel(), ta.data());
  std::copy_n(d.targets.data() + half * kTargetColumns, tb.numel(), tb.data());
  AppendShard(dir, x, "a", a, ta);
  AppendShard(dir, x, "b", b, tb);
  x.complete = true;
  WriteCacheIndex(dir, x);
  const CachedSet back = LoadCache(dir);
  Tensor rounded = Tensor::Empty(rows.shape());
  for (int64_t i = 0; i < rows.numel(); ++i) rounded.data()[i] = HalfToFloat(FloatToHalf(rows.data()[i]));
  EXPECT_EQ(AllRows(back.features).ToVector(), rounded.ToVector());
  EXPECT_NE(rounded.data()[5], rows.data()[5]);
  CachedSet memory = d;
  memory.features = FeatureRows(rounded);
  EXPECT_EQ(back.features.content_hash(), memory.features.content_hash());
  PretrainOptions o;
  o.steps = 12;
  o.batch = 8;
  o.eval_every = 6;
  o.out = dir + "/from_cache.safetensors";
  Pretrain(back, o);
  o.out = dir + "/from_memory.safetensors";
  Pretrain(memory, o);
  const auto p = LoadSafetensors(dir + "/from_cache.safetensors.last.safetensors").tensors;
  const auto q = LoadSafetensors(dir + "/from_memory.safetensors.last.safetensors").tensors;
  for (const auto& [name, t] : p) EXPECT_EQ(t.ToVector(), q.at(name).ToVector()) << name;
  fs::remove_all(dir);
}

TEST(Pretrain, EpisodesNeverStraddleTheSplit) {
  const CachedSet d = Synthetic();
  std::vector<int64_t> train, val;
  SplitByEpisode(d, 0.25, &train, &val);
  ASSERT_FALSE(val.empty());
  ASSERT_FALSE(train.empty());
  std::set<float> train_eps, val_eps;
  for (int64_t r : train) train_eps.insert(d.targets.data()[r * kTargetColumns + kEpisode]);
  for (int64_t r : val) val_eps.insert(d.targets.data()[r * kTargetColumns + kEpisode]);
  for (float e : val_eps) EXPECT_EQ(train_eps.count(e), 0u) << e;
}

TEST(Pretrain, LearnsTheContactAndResumesExactly) {
  const CachedSet d = Synthetic();
  const std::string dir = TempDir("runs");
  PretrainOptions o;
  o.steps = 80;
  o.batch = 12;
  o.eval_every = 20;
  o.lr = 3e-3;
  o.warmup = 10;
  o.out = dir + "/straight.safetensors";
  const PretrainResult straight = Pretrain(d, o);
  EXPECT_GT(straight.best.pck2, 0.8) << "validation PCK@2";
  EXPECT_LT(straight.best.centre_pck2, 0.3);
  // The same run killed after step 50 (its last checkpoint at 40) and started again: the
  // resumed run redoes 41–50 and ends with the uninterrupted run's weights and moments, bit for bit.
  PretrainOptions again = o;
  again.out = dir + "/resumed.safetensors";
  try {
    Pretrain(d, again, [](const PretrainProgress& p) {
      if (p.step == 50) throw std::runtime_error("killed");
    });
  } catch (const std::runtime_error&) {
  }
  const PretrainResult resumed = Pretrain(d, again);
  EXPECT_TRUE(resumed.resumed);
  const auto a = LoadSafetensors(dir + "/straight.safetensors.last.safetensors").tensors;
  const auto b = LoadSafetensors(dir + "/resumed.safetensors.last.safetensors").tensors;
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [name, t] : a) EXPECT_EQ(t.ToVector(), b.at(name).ToVector()) << name;
  fs::remove_all(dir);
}

// Sub-goals no frame predicts (each row's displacement drawn at random around a lift). from_mean
// starts the sub-goal head at the training rows' mean sub-goal — untrained (lr 0), it scores the
// mean's error exactly, where joint's random initialisation is far off — and keeps it at its own
// best validation, never worse on the held-out episodes than that mean.
TEST(Pretrain, TheKeptSubgoalHeadStartsAtAndIsNoWorseThanTheTrainingMean) {
  CachedSet d = Synthetic();
  Rng rng(11);
  for (int64_t i = 0; i < d.targets.size(0); ++i) {
    float* t = d.targets.data() + i * kTargetColumns;
    t[kSubgoal] = static_cast<float>(rng.Normal(0.0, 0.1));
    t[kSubgoal + 1] = static_cast<float>(rng.Normal(0.0, 0.1));
    t[kSubgoal + 2] = static_cast<float>(0.13 + rng.Normal(0.0, 0.05));
  }
  std::vector<int64_t> train, val;
  SplitByEpisode(d, PretrainOptions{}.val_fraction, &train, &val);
  const AffordanceMetrics mean = MeanSubgoalBaseline(d.targets, train, val);
  const std::string dir = TempDir("subgoal");
  PretrainOptions o;
  o.steps = 40;
  o.batch = 12;
  o.eval_every = 20;
  o.warmup = 10;
  o.lr = 0;
  o.out = dir + "/untrained.safetensors";
  EXPECT_NEAR(Pretrain(d, o).best.position_error_m, mean.position_error_m, 1e-6);
  o.subgoal_fit = "joint";
  o.out = dir + "/untrained_joint.safetensors";
  EXPECT_GT(Pretrain(d, o).best.position_error_m, mean.position_error_m + 0.02);
  o.subgoal_fit = "from_mean";
  o.lr = 3e-3;
  o.out = dir + "/from_mean.safetensors";
  EXPECT_LE(Pretrain(d, o).best.position_error_m, mean.position_error_m + 1e-6);
  o.subgoal_fit = "average";
  EXPECT_THROW(Pretrain(d, o), std::exception);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace g2p::affordance

namespace g2p::affordance {
namespace {

// A task-replica cache: contacts only; the sub-goal targets are zeros and masked out (a zero
// 6-D rotation has no Gram–Schmidt: NaN wherever it is computed).
CachedSet TaskReplicaLike() {
  CachedSet d = Synthetic();
  for (int64_t i = 0; i < d.targets.size(0); ++i) {
    float* t = d.targets.data() + i * kTargetColumns;
    std::fill(t + kSubgoal, t + kSubgoal + 9, 0.0f);
    t[kSubgoalValid] = 0;
  }
  return d;
}

TEST(Pretrain, TrainsOnATaskReplicaCacheWithAFiniteLoss) {
  const std::string dir = TempDir("task_cache");
  PretrainOptions o;
  o.steps = 20;
  o.batch = 8;
  o.eval_every = 10;
  o.out = dir + "/heads.safetensors";
  double last = 0;
  Pretrain(TaskReplicaLike(), o, [&](const PretrainProgress& p) {
    EXPECT_TRUE(std::isfinite(p.loss)) << "step " << p.step;
    EXPECT_EQ(p.rotation, 0.0) << "no valid sub-goal: the term is 0";
    last = p.loss;
  });
  EXPECT_GT(last, 0.0);
  fs::remove_all(dir);
}

TEST(Pretrain, ANonFiniteFeatureStopsTrainingNamingTheStep) {
  const std::string dir = TempDir("nan");
  CachedSet d = Synthetic();
  Tensor poisoned = AllRows(d.features);
  for (int64_t i = 0; i < poisoned.size(0); ++i) poisoned.data()[i * poisoned.numel() / poisoned.size(0)] = NAN;
  d.features = FeatureRows(poisoned);
  PretrainOptions o;
  o.steps = 5;
  o.batch = 4;
  o.out = dir + "/heads.safetensors";
  try {
    Pretrain(d, o);
    ADD_FAILURE() << "trained on NaN features";
  } catch (const Error& e) {
    // ReLU stops the NaN in the forward pass (NaN > 0 is false), not in the weight gradient
    // (NaN · 0): the gradient check is what catches it here.
    const std::string m = e.what();
    EXPECT_NE(m.find("pre-training step 1: "), std::string::npos) << m;
    EXPECT_NE(m.find("nan"), std::string::npos) << m;
  }
  EXPECT_FALSE(fs::exists(o.out + ".last.safetensors")) << "nothing is checkpointed from a poisoned step";
  fs::remove_all(dir);
}

TEST(Pretrain, RefusesToResumeAnotherRunSayingWhatDiffers) {
  const std::string dir = TempDir("mismatch");
  PretrainOptions o;
  o.steps = 20;
  o.batch = 8;
  o.eval_every = 10;
  o.out = dir + "/x.safetensors";
  Pretrain(Synthetic(), o);
  PretrainOptions other = o;
  other.lr = 0.5;
  other.steps = 30;
  try {
    Pretrain(TaskReplicaLike(), other);
    ADD_FAILURE() << "resumed another run's checkpoint";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("holds another run"), std::string::npos) << m;
    EXPECT_NE(m.find("lr: 0.5 here, 0.001 there"), std::string::npos) << m;
    EXPECT_NE(m.find("steps: 30 here, 20 there"), std::string::npos) << m;
    EXPECT_NE(m.find("data_content_hash"), std::string::npos) << m;
  }
  // The same run again resumes (and has nothing left to do).
  EXPECT_TRUE(Pretrain(Synthetic(), o).resumed);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace g2p::affordance
