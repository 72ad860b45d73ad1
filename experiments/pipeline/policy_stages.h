// The task side of the pipeline as functions: train a learner on the first N demos of a demos
// file, and roll a policy out in a task replica. `g2p train` / `g2p eval` and the experiment
// registry's train and eval stages are these same calls.
#pragma once

#include <functional>
#include <memory>
#include <nlohmann/json_fwd.hpp>
#include <string>
#include <utility>
#include <vector>

#include "learners/policy/learner.h"
#include "sim_bullet/tasks/rollout.h"
#include "sim_bullet/tasks/task.h"

namespace g2p::pipeline {

// The demos' task (from env_args), its instruction and the first n demos in file order (so
// 5 ⊂ 50; n = 0: all). Several files make a multi-task set: the first n demos of each, every
// demo with its own task's instruction, the task named "a+b+c".
learners::TrainSet ReadTrainSet(const std::string& demos_path, int n);
learners::TrainSet ReadTrainSet(const std::vector<std::string>& demos_paths, int n);

struct TrainRequest {
  std::string learner;
  std::vector<std::string> demos;  // one demos file per task (several: a multi-task model)
  std::string out;                 // the run directory (resumes what is there)
  int num_demos = 0;
  uint64_t seed = 0;
  // Learner keys in the order they apply (later wins), each with where it came from, for errors.
  std::vector<Setting> keys;
};
struct TrainSummary {
  std::string task, policy, config_hash;  // config_hash: the policy's keys alone
  std::string trained_by;                 // the training run (learners::PolicyCheckpoint)
  size_t demos = 0;
  double seconds = 0, samples_per_s = 0;
  int64_t steps = 0;
  double final_loss = 0;
};
// Writes out/{config.ini, train.jsonl, last.safetensors, policy.safetensors}.
TrainSummary TrainPolicy(const TrainRequest& r, const std::function<void(const learners::TrainProgress&)>& progress);

// What acts in a rollout, made per rollout (a learned policy's per-rollout state is created here).
struct PolicySource {
  std::string kind;                                // scripted, zero, replay, learned
  std::vector<std::vector<robot::Action>> replay;  // per demo
  std::vector<int64_t> replay_seeds;
  std::shared_ptr<learners::Learner> learner;  // const once loaded: shared by every rollout
  std::string policy_run;                      // the run that trained it (learners::PolicyRunHash)
  std::string learned_hash;                    // policy_run, and the inference keys set on it
  // What a learned policy is told to do; empty: the task's own prompt. Another task's prompt in
  // a shared scene measures whether the instruction, not the scene, decides the goal.
  std::string instruction;
  std::unique_ptr<tasks::Policy> Make(const tasks::TaskInstance& env, int rollout) const;
  uint64_t Seed(uint64_t seed, int rollout) const;  // the task-instance seed of rollout i
};
// "scripted", "zero", "replay:DEMOS.h5" or a run directory (or policy file) of g2p train; a
// learned policy's inference-time keys (Learner::SetInferenceKeys) may be set on it.
PolicySource MakePolicySource(const std::string& spec, const tasks::TaskSpec& task,
                              const std::vector<Setting>& inference = {});

struct Rollouts {
  std::vector<uint64_t> seeds;
  std::vector<tasks::RolloutResult> results;
  int successes() const;
  double mean_steps_to_success() const;
  int count(tasks::Outcome o) const;  // rollouts with that outcome
  // [{seed, success, steps, outcome, releases}] per rollout, as eval's --json and the registry's eval
  // stage write them.
  nlohmann::json PerRollout() const;
  nlohmann::json OutcomeCounts() const;  // {outcome: rollouts}
  std::string OutcomeSummary() const;    // "success 20, held_target 12, held_other 3, no_grasp 15"
  analysis::CloseSummary FirstCloses() const;  // where the hand first closed, over the rollouts
};
// Rollouts in parallel, one world each; options(i, policy) may add a frame hook (videos). With
// `recorded`, every rollout is recorded as a demo (observations with images, actions, rewards,
// states) and handed to it as the rollout ends, from the thread that ran it.
Rollouts RunRollouts(const tasks::TaskSpec& task, const PolicySource& source, int rollouts, uint64_t seed,
                     const std::function<tasks::RolloutOptions(int, const tasks::Policy&)>& options = {},
                     const std::function<void(int done, int successes)>& progress = {},
                     const std::function<void(int rollout, Demo&& demo)>& recorded = {});
// A learned policy's rollouts in lockstep, `batch` worlds at a time: at each step every live
// world's observation goes to the learner's ActTogether (one batched model call for all of them),
// then every world steps; worlds and observations are made in parallel. The same rollouts as
// RunRollouts, each as it would be alone up to the rounding of batched products (none for a
// learner that acts one by one); another source kind, or batch 1, is RunRollouts.
Rollouts RunRolloutsTogether(const tasks::TaskSpec& task, const PolicySource& source, int rollouts, uint64_t seed,
                             int batch, const std::function<void(int done, int successes)>& progress = {});

}  // namespace g2p::pipeline
