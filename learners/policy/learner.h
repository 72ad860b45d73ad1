// The contract every policy learner meets (ACT, Diffusion Policy, the SmolVLA-like VLA, a
// user's own), as MuJoCo separates mjModel from mjData:
//   Learner  the model: configured by key, trained on demos, saved and loaded; once trained it
//            is const and shared by every rollout thread.
//   Policy   one rollout's state (action queue, temporal-ensembling buffer, observation
//            history) over a const Learner, made by NewPolicy(); it acts on Frames only, so a
//            policy cannot see the simulator (the types have no way to reach it).
//
// A learner registers itself in its folder, learners/NAME/, with
//   G2P_REGISTER_LEARNER("act", ActLearner, "Action Chunking with Transformers");
// the build globs every learners/*/ folder and links the library whole, so a registration that
// nothing references is kept (a static library would silently drop it).
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "core/data/io/demos.h"
#include "core/tensor/tensor.h"
#include "core/util/config.h"
#include "core/util/registry.h"
#include "learners/policy/frame.h"

namespace g2p {
struct CheckpointInfo;
}

namespace g2p::learners {

struct OptimiserConfig;
struct AffordanceMethod;

// What an affordance-conditioned policy read out at its last prediction, for drawing: the top-K
// peaks (u, v in [0, 1], strength s) and the sub-goal δ (9-D). Empty for other policies.
struct Readout {
  std::vector<std::array<float, 3>> peaks;
  std::array<float, 9> subgoal{};
};

// The readout of one prediction from its tensors (peaks [1, K, 3], subgoal [1, 9]; either may be
// undefined: no affordance branch, or a part switched off).
Readout ReadoutOf(const Tensor& peaks, const Tensor& subgoal);

class Policy {
 public:
  virtual ~Policy() = default;
  // The action for this step; frames arrive in order from the rollout's first.
  virtual Action Act(const Frame& frame) = 0;
  virtual Readout LastReadout() const { return {}; }
};

// What a learner trains on: demos with images and the task's instruction; or, for a
// multi-task model, demos of several tasks with each demo's own instruction.
struct TrainSet {
  std::string task, instruction;
  std::vector<Demo> demos;
  std::vector<std::string> instructions;  // per demo; empty: every demo's is `instruction`
  const std::string& InstructionOf(size_t demo) const {
    return instructions.empty() ? instruction : instructions.at(demo);
  }
};

struct TrainProgress {
  int64_t step = 0, steps = 0;
  double loss = 0, seconds = 0, samples_per_s = 0;
  std::vector<std::pair<std::string, double>> terms;  // the loss's parts, by name
};

struct TrainOptions {
  std::string out_dir;  // checkpoints and the JSONL log go here; a rerun resumes from it
  uint64_t seed = 0;
  std::function<void(const TrainProgress&)> progress;
};

class Learner {
 public:
  virtual ~Learner() = default;
  virtual std::string name() const = 0;
  // The learner's settings by key, with defaults and help; set them before Train or Load.
  virtual ConfigSchema& config() = 0;
  virtual void Train(const TrainSet& data, const TrainOptions& options) = 0;
  virtual std::unique_ptr<Policy> NewPolicy(uint64_t seed) const = 0;
  // One step of several rollouts at once: frames[i] for policies[i], every policy made by this
  // learner's NewPolicy, so that a learner can batch their model calls (Diffusion Policy samples
  // the sequences due at this step together). Each action is what policies[i]->Act(frames[i])
  // returns, up to the rounding of batched products. The default acts one by one.
  virtual std::vector<Action> ActTogether(const std::vector<Policy*>& policies, const std::vector<Frame>& frames) const;
  // True for the privileged low-dimensional diagnostic: its frames carry the simulator's state.
  virtual bool privileged() const { return false; }
  // The settings every policy learner here shares, as types, for code that works across learners
  // (the conformance suite, the registry's time estimates) instead of keys looked up by name: its
  // optimiser (steps, batch, save_every, …) and its method (target_only / scratch / ours with the
  // readout's switches). The same fields the keys set. Null: a learner without one (a fixture
  // that predicts a constant).
  virtual OptimiserConfig* optimiser() { return nullptr; }
  virtual AffordanceMethod* method() { return nullptr; }
  // A checkpoint of another learner, of another shape, or truncated is refused naming the
  // file and the tensor.
  virtual void Save(const std::string& path) const = 0;
  virtual void Load(const std::string& path) = 0;

  // Sets inference-time keys (ConfigSchema::MarkInference: a sampler, the actions executed per
  // chunk) on a trained or loaded learner and checks the result: how its policies act changes,
  // what it learned does not, so one training is evaluated under several. A training key is
  // refused naming the keys an evaluation may set.
  void SetInferenceKeys(const std::vector<Setting>& settings);

 protected:
  // Throws naming a key whose value breaks a constraint (run after inference keys change).
  virtual void ValidateConfig() const {}
};

// Sets a policy checkpoint's keys on `schema` (its seed and data hash are not keys), after
// checking the checkpoint is `learner`'s: what Load does before building the model it fills.
// Returns the metadata it read.
CheckpointInfo ConfigFromCheckpoint(const std::string& path, const std::string& learner, ConfigSchema& schema);

// A policy checkpoint's metadata: its keys (what Load sets) and `trained_by`, the identity of the
// training run that made it (the g2p.config_hash of that run's last.safetensors: its training
// keys, seed and demos' content). The keys alone do not tell two trainings apart that differ
// only in their seed or demos, so whatever reports on a policy file names it by `trained_by`.
CheckpointInfo PolicyCheckpoint(const std::string& learner, const ConfigSchema& schema, const std::string& trained_by);
// The run that made a policy file (metadata g2p.trained_by); for a file written before policies
// named it, its config hash, which is all such a file can say.
std::string PolicyRunHash(const CheckpointInfo& info);
// Just g2p.trained_by: "" for such an older file (what Load keeps, so a re-save writes no guess).
std::string TrainedBy(const CheckpointInfo& info);

struct LearnerEntry {
  std::string summary;
  std::string source;  // the registering file, so a test can check every folder registers
  std::function<std::unique_ptr<Learner>()> make;
};

Registry<LearnerEntry>& Learners();
std::unique_ptr<Learner> MakeLearner(const std::string& name);  // throws UnknownName

// Folders under learners/ that are shared pieces the learners use, not learners themselves
// (backbone/ trains the frozen image backbone every learner observes through).
inline constexpr std::array<std::string_view, 3> kSharedFolders = {"affordance", "backbone", "policy"};

struct LearnerRegistrar {
  LearnerRegistrar(const std::string& name, LearnerEntry entry) { Learners().Add(name, std::move(entry)); }
};

#define G2P_LEARNER_CONCAT2(a, b) a##b
#define G2P_LEARNER_CONCAT(a, b) G2P_LEARNER_CONCAT2(a, b)
// clang-format off
#define G2P_REGISTER_LEARNER(name, Class, summary)                                          \
  static const ::g2p::learners::LearnerRegistrar G2P_LEARNER_CONCAT(g2p_learner_, __LINE__)( \
      name, ::g2p::learners::LearnerEntry{summary, __FILE__, [] { return std::make_unique<Class>(); }})
// clang-format on

}  // namespace g2p::learners
