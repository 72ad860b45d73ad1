// The conformance suite every registered learner passes without a test of its own: it trains a
// few steps on a tiny demos set and the loss falls; save → load gives bit-identical actions; the
// same seed gives the same actions for 1 and 2 threads; another learner's, a reshaped or a
// truncated checkpoint is refused naming the file (and the tensor); a new policy per rollout
// makes two rollouts over the same frames identical.
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <map>

#include "core/data/backbone/backbone.h"
#include "core/io/safetensors.h"
#include "core/nn/checkpoint.h"
#include "core/nn/layers.h"
#include "core/parallel/parallel.h"
#include "core/random/rng.h"
#include "learners/affordance/heads.h"
#include "learners/policy/learner.h"
#include "learners/policy/method.h"
#include "learners/policy/optimiser_config.h"
#include "tests/testing/errors.h"
#include "tests/testing/learners.h"

namespace g2p::learners {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

std::string Temp(const std::string& name) {
  return testing::ScratchPath("conformance", name);
}

TrainSet TinySet() {
  return testing::TinyTrainSet(3);
}

// A learner made small and short through its optimiser's settings (every policy learner has
// them, as a type) and, where it has them, the usual width keys (each learner names its own).
std::unique_ptr<Learner> Small(const std::string& name, int64_t steps = 40) {
  auto l = MakeLearner(name);
  OptimiserConfig* opt = l->optimiser();
  if (opt == nullptr) throw std::runtime_error(name + " has no optimiser settings (Learner::optimiser)");
  opt->steps = steps;
  opt->batch = 8;
  opt->warmup = 5;
  opt->save_every = 1000;
  opt->lr = 1e-3;
  ConfigSchema& c = l->config();
  for (const auto& [key, value] : std::vector<std::pair<std::string, std::string>>{{"d_model", "32"},
                                                                                   {"feedforward", "64"},
                                                                                   {"heads", "4"},
                                                                                   {"encoder_layers", "1"},
                                                                                   {"dropout", "0"},
                                                                                   {"down_dims", "32,64"},
                                                                                   {"width", "32"},
                                                                                   {"layers", "2"}})
    if (c.Has(key)) c.Set(key, value);
  return l;
}

// Method `name` with pre-trained heads at `checkpoint` (ours) or none.
void UseMethod(Learner& l, const std::string& name, const std::string& checkpoint = "") {
  AffordanceMethod* method = l.method();
  ASSERT_NE(method, nullptr) << l.name();
  method->name = name;
  method->checkpoint = checkpoint;
}

std::vector<Action> Rollout(const Learner& l, uint64_t seed, const TrainSet& s, int steps) {
  auto policy = l.NewPolicy(seed);
  std::vector<Action> out;
  for (int t = 0; t < steps; ++t) out.push_back(policy->Act(FrameFromDemo(s.demos[0], t, s.instruction)));
  return out;
}

class Conformance : public ::testing::TestWithParam<std::string> {};

// 150 steps, and the last ten's mean below 0.8 of the first ten's: a denoising loss (Diffusion
// Policy's ε-prediction, a flow-matching velocity) has a floor far above zero and falls slower
// than a regression's, so the bar is the one both kinds clear.
TEST_P(Conformance, TrainsAndTheLossFalls) {
  auto l = Small(GetParam(), 150);
  std::vector<double> losses;
  TrainOptions o;
  o.out_dir = Temp(GetParam() + "_falls");
  o.progress = [&](const TrainProgress& p) { losses.push_back(p.loss); };
  l->Train(TinySet(), o);
  ASSERT_EQ(losses.size(), 150u);
  const auto mean = [&](size_t a, size_t b) {
    double s = 0;
    for (size_t i = a; i < b; ++i) s += losses[i];
    return s / (b - a);
  };
  EXPECT_LT(mean(140, 150), 0.8 * mean(0, 10)) << GetParam();
}

TEST_P(Conformance, SaveLoadGivesBitIdenticalActions) {
  auto a = Small(GetParam());
  const TrainSet s = TinySet();
  a->Train(s, {Temp(GetParam() + "_save"), 3, {}});
  const std::string path = Temp(GetParam() + "_policy.safetensors");
  a->Save(path);
  auto b = MakeLearner(GetParam());
  b->Load(path);
  EXPECT_EQ(Rollout(*a, 7, s, 12), Rollout(*b, 7, s, 12));
}

TEST_P(Conformance, SameSeedSameActionsForOneAndTwoThreads) {
  const TrainSet s = TinySet();
  std::vector<Action> runs[2];
  for (int threads : {1, 2}) {
    ThreadLimit limit(threads);
    auto l = Small(GetParam());
    l->Train(s, {Temp(GetParam() + "_threads" + std::to_string(threads)), 5, {}});
    runs[threads - 1] = Rollout(*l, 1, s, 12);
  }
  EXPECT_EQ(runs[0], runs[1]);
}

TEST_P(Conformance, RefusesAnotherLearnersReshapedOrTruncatedCheckpoints) {
  auto l = Small(GetParam(), 2);
  l->Train(TinySet(), {Temp(GetParam() + "_refuse"), 0, {}});
  const std::string good = Temp(GetParam() + "_good.safetensors");
  l->Save(good);
  // Another learner's checkpoint.
  Rng rng(0);
  nn::Linear other(3, 2, rng);
  const std::string foreign = Temp("foreign.safetensors");
  SaveCheckpoint(foreign, other, nullptr, {"someone_else", "", "", 0, {}});
  const std::string e1 = ErrorOf([&] { MakeLearner(GetParam())->Load(foreign); });
  EXPECT_NE(e1.find(foreign), std::string::npos) << e1;
  EXPECT_NE(e1.find("someone_else"), std::string::npos) << e1;
  // A tensor of another shape, under the right learner's name.
  SafetensorsFile f = LoadSafetensors(good);
  const std::string victim = f.tensors.begin()->first;
  f.tensors[victim] = Tensor::Zeros({1, 1, 1, 1, 1});
  const std::string reshaped = Temp(GetParam() + "_reshaped.safetensors");
  SaveSafetensors(reshaped, f.tensors, StorageType::kF32, f.metadata);
  const std::string e2 = ErrorOf([&] { MakeLearner(GetParam())->Load(reshaped); });
  EXPECT_NE(e2.find(reshaped), std::string::npos) << e2;
  EXPECT_NE(e2.find("'" + victim + "'"), std::string::npos) << e2;
  // A truncated file.
  fs::copy_file(good, Temp("cut.safetensors"), fs::copy_options::overwrite_existing);
  fs::resize_file(Temp("cut.safetensors"), fs::file_size(good) / 2);
  const std::string e3 = ErrorOf([&] { MakeLearner(GetParam())->Load(Temp("cut.safetensors")); });
  EXPECT_NE(e3.find(Temp("cut.safetensors")), std::string::npos) << e3;
}

TEST_P(Conformance, ANewPolicyPerRolloutMakesRolloutsIdentical) {
  auto l = Small(GetParam());
  const TrainSet s = TinySet();
  l->Train(s, {Temp(GetParam() + "_reset"), 9, {}});
  const auto first = Rollout(*l, 4, s, 14);
  EXPECT_EQ(first, Rollout(*l, 4, s, 14));
  EXPECT_FALSE(first.empty());
}

// Resuming: a run killed after its checkpoint at step 6 and rerun into the same directory ends
// with the same weights and optimiser state, bit for bit, as a run never killed; another
// configuration in that directory is refused, naming the key that differs.
TEST_P(Conformance, AKilledRunResumesBitForBit) {
  const TrainSet s = TinySet();
  const auto run = [&](const std::string& dir, const std::function<void(const TrainProgress&)>& progress) {
    auto l = Small(GetParam(), 9);
    l->optimiser()->save_every = 3;
    l->Train(s, {Temp(GetParam() + dir), 2, progress});
  };
  run("_straight", {});
  EXPECT_THROW(run("_killed",
                   [](const TrainProgress& p) {
                     if (p.step == 7) throw std::runtime_error("killed");
                   }),
               std::runtime_error);
  double straight_loss = 0, rerun_loss = -1;
  int64_t rerun_step = 0;
  run("_straight2", [&](const TrainProgress& p) { straight_loss = p.loss; });
  run("_killed", {});
  // Rerun after its end (killed after the last checkpoint): nothing to train, and the progress it
  // reports is the last step's, as logged — the final loss a results store records.
  run("_straight2", [&](const TrainProgress& p) { rerun_loss = p.loss, rerun_step = p.step; });
  EXPECT_EQ(rerun_step, 9);
  EXPECT_EQ(rerun_loss, straight_loss) << "the final loss of a run resumed at its end";
  const auto a = LoadSafetensors(Temp(GetParam() + "_straight") + "/last.safetensors").tensors;
  const auto b = LoadSafetensors(Temp(GetParam() + "_killed") + "/last.safetensors").tensors;
  ASSERT_EQ(a.size(), b.size());
  for (const auto& [k, v] : a) EXPECT_EQ(v.ToVector(), b.at(k).ToVector()) << GetParam() << " " << k;
  auto other = Small(GetParam(), 11);
  other->optimiser()->save_every = 3;
  const std::string e = ErrorOf([&] { other->Train(s, {Temp(GetParam() + "_killed"), 2, {}}); });
  EXPECT_NE(e.find("steps: 11 here, 9 there"), std::string::npos) << e;
}

// Inference-time keys (for a learner whose policies execute chunks, n_action_steps among them):
// set on a loaded policy they change how it acts, not what it learned; a bad value is refused by
// the learner's own checks, a training key by name; a resumed training does not count them as
// part of its identity.
TEST_P(Conformance, InferenceKeysChangeHowItActsNotWhatItLearned) {
  auto a = Small(GetParam(), 9);
  if (!a->config().IsInference("n_action_steps")) GTEST_SKIP() << GetParam() << " has no n_action_steps";
  const TrainSet s = TinySet();
  a->Train(s, {Temp(GetParam() + "_inference"), 5, {}});
  const std::string path = Temp(GetParam() + "_inference.safetensors");
  a->Save(path);
  auto b = MakeLearner(GetParam());
  b->Load(path);
  b->SetInferenceKeys({{"n_action_steps", "1", "--set"}});
  EXPECT_NE(Rollout(*a, 7, s, 12), Rollout(*b, 7, s, 12)) << "re-planning every step acted as the default";
  b->SetInferenceKeys({{"n_action_steps", a->config().Get("n_action_steps"), "--set"}});
  EXPECT_EQ(Rollout(*a, 7, s, 12), Rollout(*b, 7, s, 12)) << "the default restored acted otherwise";
  const std::string fixed = ErrorOf([&] { b->SetInferenceKeys({{"steps", "3", "--set"}}); });
  EXPECT_NE(fixed.find("--set: " + GetParam() + " key 'steps' is fixed by training"), std::string::npos) << fixed;
  EXPECT_NE(fixed.find("n_action_steps"), std::string::npos) << fixed;
  const std::string zero = ErrorOf([&] { b->SetInferenceKeys({{"n_action_steps", "0", "--set"}}); });
  EXPECT_NE(zero.find("'n_action_steps' must be"), std::string::npos) << zero;
  auto resumed = Small(GetParam(), 9);
  resumed->config().Set("n_action_steps", "1");
  EXPECT_NO_THROW(resumed->Train(s, {Temp(GetParam() + "_inference"), 5, {}}));
}

// The training steps' random streams (for a learner that has the key): their version is part
// of a run's identity at 2, left out at 1 (what runs stored before it existed used), decides
// what is learned, and a checkpoint whose text does not name it loads as 1.
TEST_P(Conformance, TheTrainingStreamsVersionIsPartOfARunsIdentity) {
  const std::vector<std::string> versions = {"2", "1"};
  std::vector<std::unique_ptr<Learner>> l;
  for (const std::string& version : versions) {
    l.push_back(Small(GetParam(), 6));
    if (!l.back()->config().Has("rng_streams")) GTEST_SKIP() << GetParam() << " has no rng_streams";
    l.back()->config().Set("rng_streams", version);
  }
  EXPECT_NE(l[0]->config().Canonical(ConfigSchema::Part::kTraining).find("rng_streams=2\n"), std::string::npos);
  EXPECT_EQ(l[1]->config().Canonical(ConfigSchema::Part::kTraining).find("rng_streams"), std::string::npos);
  const TrainSet s = TinySet();
  for (size_t i = 0; i < l.size(); ++i) {
    const std::string dir = Temp(GetParam() + "_streams" + versions[i]);
    l[i]->Train(s, {dir, 0, {}});
    l[i]->Save(dir + ".safetensors");
    auto loaded = MakeLearner(GetParam());
    loaded->Load(dir + ".safetensors");
    EXPECT_EQ(loaded->config().Get("rng_streams"), versions[i]) << "a text without the key loads as version 1";
  }
  EXPECT_NE(Rollout(*l[0], 7, s, 4), Rollout(*l[1], 7, s, 4)) << "the streams decide the minibatches and noise";
  l[0]->config().Set("rng_streams", "3");
  const std::string refused = ErrorOf([&] { l[0]->Train(s, {Temp(GetParam() + "_streams3"), 0, {}}); });
  EXPECT_NE(refused.find(GetParam() + " key 'rng_streams' must be 1 or 2, got 3"), std::string::npos) << refused;
}

// The methods (for a learner that has them): ours starts from the pre-trained heads and
// fine-tunes them through the behaviour-cloning loss unless frozen; ours without heads is
// refused. The heads are the checkpoint's tensors under "affordance.heads.".
std::map<std::string, Tensor> HeadTensors(const Learner& l, const std::string& path) {
  l.Save(path);
  std::map<std::string, Tensor> heads;
  for (const auto& [name, t] : LoadSafetensors(path).tensors) {
    const size_t at = name.find("affordance.heads.");
    if (at != std::string::npos) heads[name.substr(at + std::string("affordance.heads.").size())] = t;
  }
  return heads;
}

// The channels of the backbone a learner observes through at its defaults: the pre-trained heads
// it is given read features of that many channels.
int64_t DefaultBackboneChannels(const std::string& learner) {
  const auto l = MakeLearner(learner);
  return l->config().Has("backbone") ? MakeBackbone(l->config().Get("backbone"))->channels() : g2p::kEmbeddedChannels;
}

TEST_P(Conformance, OursFineTunesThePretrainedHeadsUnlessFrozen) {
  if (MakeLearner(GetParam())->method() == nullptr) GTEST_SKIP() << GetParam() << " has no methods";
  Rng rng(42);
  affordance::AffordanceHeads pretrained(DefaultBackboneChannels(GetParam()), rng);
  const std::string ckpt = Temp("pretrained_heads.safetensors");
  SaveModule(pretrained, ckpt);
  const auto loaded = LoadSafetensors(ckpt).tensors;
  for (const bool freeze : {false, true}) {
    auto l = Small(GetParam(), 4);
    UseMethod(*l, "ours", ckpt);
    l->method()->freeze = freeze;
    l->Train(TinySet(), {Temp(GetParam() + (freeze ? "_frozen" : "_ours")), 0, {}});
    const auto heads = HeadTensors(*l, Temp(GetParam() + "_heads.safetensors"));
    ASSERT_EQ(heads.size(), loaded.size()) << GetParam();
    bool same = true;
    for (const auto& [k, v] : loaded) same = same && v.ToVector() == heads.at(k).ToVector();
    EXPECT_EQ(same, freeze) << GetParam() << (freeze ? ": frozen heads moved" : ": ours left the heads as loaded");
  }
  // Scratch: the heads start random and move, unless their learning rate is 0.
  std::map<std::string, Tensor> moved, still;
  for (const char* scale : {"0.1", "0"}) {
    auto l = Small(GetParam(), 4);
    UseMethod(*l, "scratch");
    l->method()->lr_scale = std::stod(scale);
    l->Train(TinySet(), {Temp(GetParam() + "_scratch" + scale), 0, {}});
    (std::string(scale) == "0" ? still : moved) = HeadTensors(*l, Temp(GetParam() + "_heads.safetensors"));
  }
  bool same = true;
  for (const auto& [k, v] : moved) same = same && v.ToVector() == still.at(k).ToVector();
  EXPECT_FALSE(same) << GetParam() << ": scratch heads did not train";
  auto l = Small(GetParam(), 4);
  UseMethod(*l, "ours");
  const std::string e = ErrorOf([&] { l->Train(TinySet(), {Temp(GetParam() + "_none"), 0, {}}); });
  EXPECT_NE(e.find("method 'ours' needs affordance.checkpoint"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] {
              l->config().Set("method", "ourz");  // the key's own check, as an experiment file would set it
              l->Train(TinySet(), {Temp(GetParam() + "_x"), 0, {}});
            }).find("did you mean 'ours'"),
            std::string::npos);
}

// Ours names its pre-trained heads by content: a training resumes from a copy of the heads at
// another path (a results store moved), and refuses other heads at the same path; the stored
// config still records the path it trained from.
TEST_P(Conformance, OursIsIdentifiedByTheHeadsContentNotTheirPath) {
  if (MakeLearner(GetParam())->method() == nullptr) GTEST_SKIP() << GetParam() << " has no methods";
  Rng rng(42), other_rng(43);
  const int64_t channels = DefaultBackboneChannels(GetParam());
  affordance::AffordanceHeads heads(channels, rng), other(channels, other_rng);
  const std::string first = Temp("heads_first.safetensors"), moved = Temp("heads_moved.safetensors");
  SaveModule(heads, first);
  fs::copy_file(first, moved, fs::copy_options::overwrite_existing);
  const std::string dir = Temp(GetParam() + "_by_content");
  fs::remove_all(dir);
  const auto train = [&](const std::string& ckpt) {
    auto l = Small(GetParam(), 3);
    UseMethod(*l, "ours", ckpt);
    l->Train(TinySet(), {dir, 0, {}});
  };
  train(first);
  const CheckpointInfo stored = ReadCheckpointInfo(dir + "/last.safetensors");
  EXPECT_NE(stored.config.find("affordance.checkpoint=" + first), std::string::npos) << stored.config;
  EXPECT_EQ(ErrorOf([&] { train(moved); }), "") << "the same heads at another path were refused";
  SaveModule(other, moved);
  const std::string e = ErrorOf([&] { train(moved); });
  EXPECT_NE(e.find("holds another run"), std::string::npos) << e;
  EXPECT_NE(e.find("affordance_heads_content_hash"), std::string::npos) << e;
}

// A policy file names the training run that made it: two trainings with the same keys but
// another seed, or other demos, write the same g2p.config and different g2p.trained_by, which is
// the run's own identity (its last.safetensors' hash); loading and saving again keeps it; a file
// written before policies named it falls back to its config hash.
TEST_P(Conformance, APolicyFileNamesTheTrainingRunThatMadeIt) {
  struct Run {
    std::string name;
    uint64_t seed;
    int demos;
  };
  std::map<std::string, CheckpointInfo> saved;
  for (const Run& r : {Run{"a", 0, 3}, Run{"another_seed", 1, 3}, Run{"other_demos", 0, 2}}) {
    const std::string dir = Temp(GetParam() + "_trained_by_" + r.name);
    fs::remove_all(dir);
    auto l = Small(GetParam(), 2);
    l->Train(testing::TinyTrainSet(r.demos), {dir, r.seed, {}});
    l->Save(dir + "/policy.safetensors");
    saved[r.name] = ReadCheckpointInfo(dir + "/policy.safetensors");
    EXPECT_EQ(TrainedBy(saved[r.name]), ReadCheckpointInfo(dir + "/last.safetensors").config_hash) << r.name;
  }
  EXPECT_EQ(saved["a"].config, saved["another_seed"].config) << "the keys do not tell these runs apart";
  EXPECT_EQ(saved["a"].config_hash, saved["another_seed"].config_hash);
  EXPECT_NE(PolicyRunHash(saved["a"]), PolicyRunHash(saved["another_seed"]));
  EXPECT_NE(PolicyRunHash(saved["a"]), PolicyRunHash(saved["other_demos"]));

  auto loaded = MakeLearner(GetParam());
  loaded->Load(Temp(GetParam() + "_trained_by_a/policy.safetensors"));
  const std::string again = Temp(GetParam() + "_trained_by_again.safetensors");
  loaded->Save(again);
  EXPECT_EQ(TrainedBy(ReadCheckpointInfo(again)), TrainedBy(saved["a"])) << "a re-saved policy keeps its run";

  CheckpointInfo older = saved["a"];
  older.extra.clear();
  EXPECT_EQ(TrainedBy(older), "");
  EXPECT_EQ(PolicyRunHash(older), IdentityHash(older));
}

std::vector<std::string> RegisteredLearners() {
  return Learners().Names();
}

INSTANTIATE_TEST_SUITE_P(EveryLearner, Conformance, ::testing::ValuesIn(RegisteredLearners()),
                         [](const auto& info) { return info.param; });

}  // namespace
}  // namespace g2p::learners
