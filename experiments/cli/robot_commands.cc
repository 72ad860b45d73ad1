// `g2p demos` (scripted demonstrations into a robomimic-layout file) and `g2p eval` (rollouts
// of a policy in a task replica, in parallel, with success rate, steps and optional videos).
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/io/demos.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "experiments/cli/command.h"
#include "experiments/pipeline/stages.h"
#include "experiments/video/mp4_writer.h"
#include "core/nn/checkpoint.h"
#include "experiments/policy/frame_adapter.h"
#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/rollout.h"

namespace g2p::cli {
namespace {

using tasks::TaskSpec;
using tasks::TaskNames;

const TaskSpec& TaskOption(const po::variables_map& vm) {
  return tasks::FindTask(vm["task"].as<std::string>());
}

int RunDemos(const po::variables_map& vm) {
  const TaskSpec& task = TaskOption(vm);
  const int n = vm["num"].as<int>();
  const uint64_t seed = vm["seed"].as<uint64_t>();
  const std::string out = vm["out"].as<std::string>();
  if (n <= 0) throw UsageError("--num must be positive");
  const pipeline::DemosResult r = pipeline::ScriptedDemos(task, n, seed, out, [n](int kept, int attempts) {
    std::cerr << "\rdemos: " << kept << "/" << n << " kept of " << attempts << " attempts" << std::flush;
  });
  std::cerr << "\n";
  const int64_t steps = r.steps;
  std::printf("wrote %s: %d demos of %s, %lld steps (%.0f per demo)\n", out.c_str(), n, task.name().c_str(),
              static_cast<long long>(steps), static_cast<double>(steps) / n);
  return 0;
}

struct PolicyFactory {
  std::string kind;  // scripted, zero, replay, learned
  DemosFile replay;
  std::shared_ptr<learners::Learner> learner;  // const once loaded: shared by every rollout
  std::string learned_hash;                    // the checkpoint's config hash
  std::unique_ptr<tasks::Policy> Make(const tasks::TaskInstance& env, int rollout) const {
    if (kind == "scripted") return std::make_unique<tasks::ScriptedDemonstrator>(env, env.seed());
    if (kind == "zero") return std::make_unique<tasks::ZeroPolicy>();
    if (kind == "learned")
      return std::make_unique<experiments::LearnedTaskPolicy>(learner->NewPolicy(env.seed()), env.spec().prompt(),
                                                              learner->privileged());
    const Demo& d = replay.demos[rollout % replay.demos.size()];
    std::vector<robot::Action> actions(d.steps);
    for (int64_t t = 0; t < d.steps; ++t) std::copy_n(&d.actions[t * kActionDim], kActionDim, actions[t].begin());
    return std::make_unique<tasks::ReplayPolicy>(std::move(actions));
  }
  uint64_t Seed(uint64_t seed, int rollout) const {
    if (kind != "replay") return seed + rollout;
    const Demo& d = replay.demos[rollout % replay.demos.size()];
    if (d.seed < 0) G2P_FAIL("replay: demo ", rollout % replay.demos.size(), " has no seed attribute to start from");
    return static_cast<uint64_t>(d.seed);
  }
};

PolicyFactory PolicyOption(const std::string& spec, const TaskSpec& task) {
  PolicyFactory f;
  if (spec == "scripted" || spec == "zero") {
    f.kind = spec;
  } else if (spec.rfind("replay:", 0) == 0) {
    f.kind = "replay";
    f.replay = ReadDemos(spec.substr(7), /*images=*/false);
    const auto args = nlohmann::json::parse(f.replay.env_args, nullptr, false);
    if (args.is_object() && args.value("task", task.name()) != task.name())
      throw UsageError(spec.substr(7) + " holds demos of " + args.value("task", std::string("?")) + ", not " +
                       task.name());
  } else if (std::filesystem::exists(spec)) {  // a run directory of g2p train, or its policy file
    const std::string file =
        std::filesystem::is_directory(spec) ? (std::filesystem::path(spec) / "policy.safetensors").string() : spec;
    const CheckpointInfo info = ReadCheckpointInfo(file);
    f.kind = "learned";
    f.learner = learners::MakeLearner(info.learner);
    f.learner->Load(file);
    f.learned_hash = info.config_hash;
  } else {
    throw UsageError("--policy must be scripted, zero, replay:DEMOS.h5 or a run directory of g2p train, got '" + spec +
                     "'");
  }
  return f;
}

int RunEval(const po::variables_map& vm) {
  const TaskSpec& task = TaskOption(vm);
  const std::string policy_spec = vm["policy"].as<std::string>();
  const PolicyFactory factory = PolicyOption(policy_spec, task);
  const int rollouts = vm["rollouts"].as<int>();
  const uint64_t seed = vm["seed"].as<uint64_t>();
  if (rollouts <= 0) throw UsageError("--rollouts must be positive");
  const std::string video_dir = vm.count("video") ? vm["video"].as<std::string>() : "";
  if (!video_dir.empty()) std::filesystem::create_directories(video_dir);
  std::vector<tasks::RolloutResult> results(rollouts);
  std::vector<uint64_t> seeds(rollouts);
  std::mutex print;
  std::atomic<int> done{0}, successes{0};
  ParallelFor(rollouts, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      seeds[i] = factory.Seed(seed, static_cast<int>(i));
      tasks::TaskInstance env(task, seeds[i]);
      auto policy = factory.Make(env, static_cast<int>(i));
      tasks::RolloutOptions options;
      std::unique_ptr<video::Mp4Writer> mp4;
      if (!video_dir.empty()) {
        mp4 = std::make_unique<video::Mp4Writer>(video_dir + "/" + task.name() + "_" + std::to_string(i) + ".mp4",
                                                 tasks::kImageSize, tasks::kImageSize, robot::kControlHz);
        const auto* learned = dynamic_cast<const experiments::LearnedTaskPolicy*>(policy.get());
        options.on_frame = [&, learned](const std::vector<uint8_t>& rgb, const tasks::TaskInstance& e) {
          std::vector<video::Caption> captions = {{task.prompt(), false},
                                                  {"step " + std::to_string(e.steps()), false},
                                                  {e.success() ? "success" : "", true}};
          std::vector<video::Marker> markers;
          if (learned) {  // the affordance readout the policy was conditioned on: peaks, and δ's displacement
            const learners::Readout r = learned->policy().LastReadout();
            for (const auto& p : r.peaks) markers.push_back({p[0], p[1], p[2]});
            if (!r.peaks.empty() || r.subgoal != std::array<float, 9>{})
              captions.push_back({Str("subgoal dp (mm) ", static_cast<int>(1000 * r.subgoal[0]), " ",
                                      static_cast<int>(1000 * r.subgoal[1]), " ", static_cast<int>(1000 * r.subgoal[2])),
                                  false});
          }
          mp4->Write(rgb, captions, markers);
        };
      }
      results[i] = tasks::Rollout(env, *policy, options);
      std::lock_guard<std::mutex> lock(print);
      successes += results[i].success;
      std::cerr << "\reval: " << ++done << "/" << rollouts << " rollouts, " << successes << " successes" << std::flush;
    }
  });
  std::cerr << "\n";
  int ok = 0;
  double steps = 0;
  for (const auto& r : results)
    if (r.success) ++ok, steps += r.steps;
  const double rate = static_cast<double>(ok) / rollouts;
  const double mean_steps = ok ? steps / ok : 0.0;
  const std::string hash =
      HashHex(task.name() + "|" + (factory.kind == "learned" ? "learned:" + factory.learned_hash : policy_spec) + "|" +
              std::to_string(rollouts) + "|" + std::to_string(seed));
  if (vm.count("json")) {
    nlohmann::json per = nlohmann::json::array();
    for (int i = 0; i < rollouts; ++i)
      per.push_back({{"seed", seeds[i]}, {"success", results[i].success}, {"steps", results[i].steps}});
    const nlohmann::json j = {{"task", task.name()},
                              {"policy", policy_spec},
                              {"rollouts", rollouts},
                              {"seed", seed},
                              {"success_rate", rate},
                              {"successes", ok},
                              {"mean_steps_to_success", ok ? nlohmann::json(mean_steps) : nlohmann::json()},
                              {"horizon", task.horizon()},
                              {"config_hash", hash},
                              {"per_rollout", per}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s, policy %s: success %d/%d (%.1f%%), mean steps to success %.1f, config %s\n", task.name().c_str(),
                policy_spec.c_str(), ok, rollouts, 100 * rate, mean_steps, hash.c_str());
    if (!video_dir.empty()) std::printf("videos in %s\n", video_dir.c_str());
  }
  return 0;
}


}  // namespace

std::vector<Command> RobotCommands() {
  return {
      {"demos", "scripted demonstrations of a task replica into a robomimic-layout HDF5 file",
       [](po::options_description& d, po::positional_options_description&) {
         d.add_options()("task", po::value<std::string>()->required(), ("task replica: " + JoinNames(TaskNames())).c_str())(
             "num", po::value<int>()->default_value(50), "successful demos to keep")(
             "seed", po::value<uint64_t>()->default_value(0), "first task-instance seed")(
             "out", po::value<std::string>()->required(), "demos file to write");
       },
       RunDemos},
      {"eval", "rollouts of a policy in a task replica: success rate, steps, videos",
       [](po::options_description& d, po::positional_options_description&) {
         d.add_options()("task", po::value<std::string>()->required(), ("task replica: " + JoinNames(TaskNames())).c_str())(
             "policy", po::value<std::string>()->default_value("scripted"),
             "what acts: scripted, zero, replay:DEMOS.h5, or RUN_DIR of g2p train")(
             "rollouts", po::value<int>()->default_value(50), "rollouts, one world each, in parallel")(
             "seed", po::value<uint64_t>()->default_value(1000), "rollout i runs task-instance seed S+i")(
             "video", po::value<std::string>(), "write an mp4 per rollout into this folder")(
             "json", "print JSON (success_rate, rollouts, mean_steps_to_success, per rollout)");
       },
       RunEval},
  };
}

G2P_REGISTER_COMMANDS(RobotCommands);

}  // namespace g2p::cli
