// Training and rollouts of policies.
#include "experiments/pipeline/policy_stages.h"

#include <algorithm>
#include <cctype>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/data/io/demos.h"
#include "core/io/atomic_file.h"
#include "core/nn/checkpoint.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "experiments/policy/frame_adapter.h"
#include "sim_bullet/tasks/demonstrator.h"

namespace g2p::pipeline {

namespace fs = std::filesystem;

namespace {

std::string Lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

// The task a file's demos are of and its instruction: env_args' task (g2p's files), else
// problem_info's language_instruction (LIBERO's), the task being the replica with that prompt if
// one has it (LIBERO-Goal's three do), else the name of LIBERO's BDDL file — trainable, with no
// replica to evaluate it in.
void TaskOf(const DemosFile& f, const std::string& path, learners::TrainSet& set) {
  const auto args = nlohmann::json::parse(f.env_args, nullptr, false);
  if (!args.is_object()) G2P_FAIL(path, ": data attribute env_args is not a JSON object");
  if (args.contains("task") && args["task"].is_string()) {
    set.task = args["task"].get<std::string>();
    set.instruction = tasks::FindTask(set.task).prompt();
    return;
  }
  const auto problem = nlohmann::json::parse(f.problem_info.empty() ? "null" : f.problem_info, nullptr, false);
  if (!problem.is_object() || !problem.contains("language_instruction") || !problem["language_instruction"].is_string())
    G2P_FAIL(path,
             ": data attribute env_args has no \"task\" (g2p's demos) and problem_info no "
             "\"language_instruction\" (LIBERO's): expected JSON naming the task or its instruction");
  set.instruction = problem["language_instruction"].get<std::string>();
  for (const std::string& name : tasks::TaskNames())
    if (Lower(tasks::FindTask(name).prompt()) == Lower(set.instruction)) set.task = name;
  if (!set.task.empty()) return;
  if (args.contains("bddl_file") && args["bddl_file"].is_string())  // LIBERO names a task so
    set.task = fs::path(args["bddl_file"].get<std::string>()).stem().string();
  else if (problem.contains("problem_name") && problem["problem_name"].is_string())  // a whole suite's name
    set.task = problem["problem_name"].get<std::string>();
  else
    set.task = "libero";
}

}  // namespace

learners::TrainSet ReadTrainSet(const std::string& path, int n) {
  DemosFile f = ReadDemos(path);
  learners::TrainSet set;
  TaskOf(f, path, set);
  if (n < 0 || n > static_cast<int>(f.demos.size()))
    G2P_FAIL(path, " holds ", f.demos.size(), " demos; ", n, " were asked for");
  f.demos.resize(n > 0 ? n : f.demos.size());
  set.demos = std::move(f.demos);
  return set;
}

learners::TrainSet ReadTrainSet(const std::vector<std::string>& paths, int n) {
  if (paths.empty()) G2P_FAIL("no demos files to train on");
  if (paths.size() == 1) return ReadTrainSet(paths[0], n);
  learners::TrainSet set;
  for (const std::string& path : paths) {
    learners::TrainSet one = ReadTrainSet(path, n);
    set.task += (set.task.empty() ? "" : "+") + one.task;
    if (set.instruction.empty()) set.instruction = one.instruction;
    set.instructions.insert(set.instructions.end(), one.demos.size(), one.instruction);
    for (Demo& d : one.demos) set.demos.push_back(std::move(d));
  }
  return set;
}

namespace {

void WriteConfig(const std::string& dir, const TrainRequest& r, const learners::TrainSet& set,
                 learners::Learner& learner) {
  std::string demos;
  for (const std::string& d : r.demos) demos += (demos.empty() ? "" : ", ") + fs::absolute(d).string();
  std::string ini = "# g2p train: the resolved configuration of this run\nlearner = " + r.learner +
                    "\ntask = " + set.task + "\ndemos = " + demos +
                    "\nnum_demos = " + std::to_string(set.demos.size()) + "\nseed = " + std::to_string(r.seed) +
                    "\n\n[" + r.learner + "]\n";
  for (const auto& k : learner.config().keys()) ini += k.name + " = " + k.get() + "\n";
  WriteTextAtomically((fs::path(dir) / "config.ini").string(), ini);
}

}  // namespace

TrainSummary TrainPolicy(const TrainRequest& r, const std::function<void(const learners::TrainProgress&)>& progress) {
  auto learner = learners::MakeLearner(r.learner);
  for (const auto& k : r.keys) learner->config().Set(k.key, k.value, k.where);
  const learners::TrainSet set = ReadTrainSet(r.demos, r.num_demos);
  fs::create_directories(r.out);
  WriteConfig(r.out, r, set, *learner);
  TrainSummary s;
  const auto t0 = std::chrono::steady_clock::now();
  learners::TrainProgress last;
  learner->Train(set, {r.out, r.seed, [&](const learners::TrainProgress& p) {
                         last = p;
                         if (progress) progress(p);
                       }});
  s.policy = (fs::path(r.out) / "policy.safetensors").string();
  learner->Save(s.policy);
  WriteConfig(r.out, r, set, *learner);  // again: training sets keys from the data (a vocabulary, a state size)
  s.task = set.task;
  s.demos = set.demos.size();
  s.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  s.samples_per_s = last.samples_per_s;
  s.steps = last.steps;
  s.final_loss = last.loss;
  const CheckpointInfo saved = ReadCheckpointInfo(s.policy);
  s.config_hash = saved.config_hash;
  s.trained_by = learners::PolicyRunHash(saved);
  return s;
}

std::unique_ptr<tasks::Policy> PolicySource::Make(const tasks::TaskInstance& env, int rollout) const {
  if (kind == "scripted") return std::make_unique<tasks::ScriptedDemonstrator>(env, env.seed());
  if (kind == "zero") return std::make_unique<tasks::ZeroPolicy>();
  if (kind == "learned")
    return std::make_unique<experiments::LearnedTaskPolicy>(
        learner->NewPolicy(env.seed()), instruction.empty() ? env.spec().prompt() : instruction, learner->privileged());
  return std::make_unique<tasks::ReplayPolicy>(replay[rollout % replay.size()]);
}

uint64_t PolicySource::Seed(uint64_t seed, int rollout) const {
  if (kind != "replay") return seed + rollout;
  const int64_t s = replay_seeds[rollout % replay.size()];
  if (s < 0) G2P_FAIL("replay: demo ", rollout % replay.size(), " has no seed attribute to start from");
  return static_cast<uint64_t>(s);
}

PolicySource MakePolicySource(const std::string& spec, const tasks::TaskSpec& task,
                              const std::vector<Setting>& inference) {
  PolicySource f;
  if (!inference.empty() && !fs::exists(spec))
    G2P_FAIL(inference.front().where, ": learner key '", inference.front().key,
             "' applies to a trained policy, not to '", spec, "'");
  if (spec == "scripted" || spec == "zero") {
    f.kind = spec;
  } else if (spec.rfind("replay:", 0) == 0) {
    f.kind = "replay";
    const DemosFile demos = ReadDemos(spec.substr(7), /*images=*/false);
    // Actions replayed in another task's worlds mean nothing: the file must say whose they are.
    const auto args = nlohmann::json::parse(demos.env_args, nullptr, false);
    if (!args.is_object() || !args.contains("task") || !args["task"].is_string())
      G2P_FAIL(spec.substr(7), ": data attribute env_args names no task (expected JSON with \"task\": \"", task.name(),
               "\"), so its actions cannot be replayed on ", task.name());
    if (args["task"].get<std::string>() != task.name())
      G2P_FAIL(spec.substr(7), " holds demos of ", args["task"].get<std::string>(), ", not ", task.name());
    // Files made before scene profiles existed name none, and are replayed as they are.
    if (args.contains("variation") && args["variation"].is_string() &&
        args["variation"].get<std::string>() != task.variation())
      G2P_FAIL(spec.substr(7), " holds demos of variation ", args["variation"].get<std::string>(), ", not ",
               task.variation(), ": replay them with --variation ", args["variation"].get<std::string>());
    if (demos.demos.empty()) G2P_FAIL(spec.substr(7), " holds no demos to replay");
    for (const Demo& d : demos.demos) {
      std::vector<robot::Action> actions(d.steps);
      for (int64_t t = 0; t < d.steps; ++t) std::copy_n(&d.actions[t * kActionDim], kActionDim, actions[t].begin());
      f.replay.push_back(std::move(actions));
      f.replay_seeds.push_back(d.seed);
    }
  } else if (fs::exists(spec)) {  // a run directory of g2p train, or its policy file
    const std::string file = fs::is_directory(spec) ? (fs::path(spec) / "policy.safetensors").string() : spec;
    if (!fs::is_regular_file(file)) G2P_FAIL(spec, ": no policy.safetensors (expected a run directory of g2p train)");
    const CheckpointInfo info = ReadCheckpointInfo(file);
    f.kind = "learned";
    f.learner = learners::MakeLearner(info.learner);
    f.learner->Load(file);
    f.learner->SetInferenceKeys(inference);
    // Named by the run that trained it, not by its keys: two trainings that differ only in
    // their seed or demos hold the same keys.
    f.policy_run = learners::PolicyRunHash(info);
    f.learned_hash = inference.empty()
                         ? f.policy_run
                         : HashHex(f.policy_run + "\n" + f.learner->config().Canonical(ConfigSchema::Part::kInference));
  } else {
    G2P_FAIL("policy must be scripted, zero, replay:DEMOS.h5 or a run directory of g2p train, got '", spec, "'");
  }
  return f;
}

int Rollouts::successes() const {
  int ok = 0;
  for (const auto& r : results) ok += r.success;
  return ok;
}

double Rollouts::mean_steps_to_success() const {
  double steps = 0;
  for (const auto& r : results)
    if (r.success) steps += r.steps;
  return successes() ? steps / successes() : 0.0;
}

int Rollouts::count(tasks::Outcome o) const {
  int n = 0;
  for (const auto& r : results) n += r.outcome() == o;
  return n;
}

nlohmann::json Rollouts::PerRollout() const {
  nlohmann::json per = nlohmann::json::array();
  for (size_t i = 0; i < results.size(); ++i) {
    per.push_back({{"seed", seeds[i]},
                   {"success", results[i].success},
                   {"steps", results[i].steps},
                   {"outcome", tasks::OutcomeName(results[i].outcome())},
                   {"releases", results[i].releases}});
    // null: the gripper never closed (an older result has no key at all).
    per.back()["first_close"] =
        results[i].first_close ? analysis::ToJson(*results[i].first_close) : nlohmann::json(nullptr);
  }
  return per;
}

analysis::CloseSummary Rollouts::FirstCloses() const {
  std::vector<std::optional<analysis::CloseEvent>> events;
  for (const auto& r : results) events.push_back(r.first_close);
  return analysis::Summarise(events);
}

nlohmann::json Rollouts::OutcomeCounts() const {
  nlohmann::json counts = nlohmann::json::object();
  for (const tasks::Outcome o : tasks::kOutcomes) counts[tasks::OutcomeName(o)] = count(o);
  return counts;
}

std::string Rollouts::OutcomeSummary() const {
  std::string s;
  for (const tasks::Outcome o : tasks::kOutcomes) s += Str(s.empty() ? "" : ", ", tasks::OutcomeName(o), " ", count(o));
  return s;
}

Rollouts RunRollouts(const tasks::TaskSpec& task, const PolicySource& source, int rollouts, uint64_t seed,
                     const std::function<tasks::RolloutOptions(int, const tasks::Policy&)>& options,
                     const std::function<void(int, int)>& progress, const std::function<void(int, Demo&&)>& recorded) {
  G2P_CHECK(rollouts > 0, rollouts);
  Rollouts out;
  out.results.resize(rollouts);
  out.seeds.resize(rollouts);
  std::mutex report;
  int done = 0, successes = 0;  // under `report`
  ParallelFor(rollouts, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      out.seeds[i] = source.Seed(seed, static_cast<int>(i));
      tasks::TaskInstance env(task, out.seeds[i]);
      const auto policy = source.Make(env, static_cast<int>(i));
      tasks::RolloutOptions o = options ? options(static_cast<int>(i), *policy) : tasks::RolloutOptions{};
      o.record = static_cast<bool>(recorded);
      Demo demo;  // filled only when recording
      out.results[i] = tasks::Rollout(env, *policy, o, recorded ? &demo : nullptr);
      if (recorded) recorded(static_cast<int>(i), std::move(demo));
      std::lock_guard<std::mutex> lock(report);
      successes += out.results[i].success;
      ++done;
      if (progress) progress(done, successes);
    }
  });
  return out;
}

Rollouts RunRolloutsTogether(const tasks::TaskSpec& task, const PolicySource& source, int rollouts, uint64_t seed,
                             int batch, const std::function<void(int, int)>& progress) {
  if (source.kind != "learned" || batch <= 1) return RunRollouts(task, source, rollouts, seed, {}, progress);
  G2P_CHECK(rollouts > 0, rollouts);
  Rollouts out;
  out.results.resize(rollouts);
  out.seeds.resize(rollouts);
  const bool privileged = source.learner->privileged();
  const std::string instruction = source.instruction.empty() ? task.prompt() : source.instruction;
  int done = 0, successes = 0;
  for (int first = 0; first < rollouts; first += batch) {  // a wave of worlds, all made before any acts
    const int n = std::min(batch, rollouts - first);
    std::vector<std::unique_ptr<tasks::TaskInstance>> envs(n);
    std::vector<std::unique_ptr<learners::Policy>> policies(n);
    std::vector<std::unique_ptr<tasks::RolloutRun>> runs(n);
    ParallelFor(n, 1, [&](int64_t lo, int64_t hi) {
      for (int64_t i = lo; i < hi; ++i) {
        out.seeds[first + i] = source.Seed(seed, static_cast<int>(first + i));
        envs[i] = std::make_unique<tasks::TaskInstance>(task, out.seeds[first + i]);
        policies[i] = source.learner->NewPolicy(envs[i]->seed());
        runs[i] = std::make_unique<tasks::RolloutRun>(*envs[i], /*images=*/true, privileged, tasks::RolloutOptions{});
      }
    });
    for (;;) {
      std::vector<int> live;
      for (int i = 0; i < n; ++i)
        if (!runs[i]->done()) live.push_back(i);
      if (live.empty()) break;
      std::vector<learners::Policy*> acting(live.size());
      std::vector<learners::Frame> frames(live.size());
      ParallelFor(static_cast<int64_t>(live.size()), 1, [&](int64_t lo, int64_t hi) {
        for (int64_t j = lo; j < hi; ++j) {
          acting[j] = policies[live[j]].get();
          frames[j] = experiments::ToFrame(runs[live[j]]->observation(), instruction);
        }
      });
      const std::vector<robot::Action> actions = source.learner->ActTogether(acting, frames);
      ParallelFor(static_cast<int64_t>(live.size()), 1, [&](int64_t lo, int64_t hi) {
        for (int64_t j = lo; j < hi; ++j) runs[live[j]]->Step(actions[j]);
      });
    }
    for (int i = 0; i < n; ++i) {
      out.results[first + i] = runs[i]->result();
      successes += out.results[first + i].success;
      if (progress) progress(++done, successes);
    }
  }
  return out;
}

}  // namespace g2p::pipeline
