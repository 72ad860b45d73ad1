// `g2p demos` (scripted demonstrations into a robomimic-layout file) and `g2p eval` (rollouts
// of a policy in a task replica, in parallel, with success rate, steps and optional videos).
#include <atomic>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/data/io/demos.h"
#include "core/io/atomic_file.h"
#include "core/io/output_lock.h"
#include "core/nn/checkpoint.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/pipeline/policy_stages.h"
#include "experiments/pipeline/rollout_recorder.h"
#include "experiments/pipeline/stages.h"
#include "experiments/policy/frame_adapter.h"
#include "experiments/video/mp4_writer.h"
#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/rollout.h"

namespace g2p::cli {
namespace {

using tasks::TaskNames;
using tasks::TaskSpec;

// --task under --variation and --operator (docs/tasks.md).
struct TaskChoice {
  std::string task;
  std::optional<std::string> variation;
  std::string operator_style = "consistent";

  void Declare(OptionBinder& o, const char* operator_help) {
    const std::string tasks = "task replica: " + JoinNames(TaskNames());
    o.Required("task", &task, tasks.c_str())
        .Maybe("variation", &variation,
               "scene profile: libero (LIBERO-Goal's sizes, spans and fixed yaws; the LIBERO-Goal replicas' "
               "default), wide (real-world sizes, wider spans, the cheese turned), lab (the primitives' default) or "
               "lab_narrow (their scenes at LIBERO's ±1.5 cm spans)")
        .Add("operator", &operator_style, operator_help);
  }
  const TaskSpec& Spec() const {
    tasks::TaskSetting setting;
    if (variation) setting.variation = *variation;
    setting.operator_style = operator_style;
    return tasks::FindTask(task, setting);
  }
};

struct DemosArgs {
  TaskChoice task;
  int num = 50;
  uint64_t seed = 0;
  std::string out;
  bool no_next_obs = false;
  double valid_fraction = 0.1;
};

void DeclareDemos(OptionBinder& o, DemosArgs& a) {
  a.task.Declare(o,
                 "consistent (one operator's habits: free choices nearly the same every demo) or diverse "
                 "(each drawn anew over its whole range)");
  o.Add("num", &a.num, "successful demos to keep")
      .Add("seed", &a.seed, "first task-instance seed")
      .Required("out", &a.out, "demos file to write")
      .Flag("no-next-obs", &a.no_next_obs,
            "leave out next_obs/ (robomimic reads it by default; about doubles the file)")
      .Add("valid-fraction", &a.valid_fraction,
           "share of the demos named in mask/valid (robomimic's validation filter key), the rest in mask/train");
}

int RunDemos(const DemosArgs& a, const GivenOptions&) {
  const TaskSpec& task = a.task.Spec();
  const int n = a.num;
  const uint64_t seed = a.seed;
  const std::string& out = a.out;
  if (n <= 0) throw UsageError("--num must be positive");
  DemosOptions layout;
  layout.next_obs = !a.no_next_obs;
  layout.valid_fraction = a.valid_fraction;
  if (!(layout.valid_fraction >= 0 && layout.valid_fraction < 1))
    throw UsageError(Str("--valid-fraction must be in [0, 1), got ", layout.valid_fraction));
  const OutputLock lock = FileOutput(out, "out");
  const pipeline::DemosResult r = pipeline::ScriptedDemos(
      task, n, seed, out,
      [n](int kept, int attempts) { ShowProgress(Str("demos: ", kept, "/", n, " kept of ", attempts, " attempts")); },
      layout);
  EndProgress();
  const int64_t steps = r.steps;
  std::printf("wrote %s: %d demos of %s (%s, %s operator), %lld steps (%.0f per demo)\n", out.c_str(), n,
              task.name().c_str(), task.variation().c_str(), tasks::Name(task.operator_style()).c_str(),
              static_cast<long long>(steps), static_cast<double>(steps) / n);
  return 0;
}

// A rollout's frames into an mp4, captioned; a learned policy's affordance readout (its top-K
// peaks and the sub-goal's displacement) drawn on each frame.
std::function<void(const std::vector<uint8_t>&, const tasks::TaskInstance&)> VideoHook(
    const TaskSpec& task, const tasks::Policy& policy, const std::string& dir, int i,
    std::unique_ptr<video::Mp4Writer>& mp4) {
  mp4 = std::make_unique<video::Mp4Writer>(dir + "/" + task.name() + "_" + std::to_string(i) + ".mp4",
                                           tasks::kImageSize, tasks::kImageSize, robot::kControlHz);
  const auto* learned = dynamic_cast<const experiments::LearnedTaskPolicy*>(&policy);
  video::Mp4Writer* out = mp4.get();
  return [&task, learned, out](const std::vector<uint8_t>& rgb, const tasks::TaskInstance& e) {
    std::vector<video::Caption> captions = {
        {task.prompt(), false}, {"step " + std::to_string(e.steps()), false}, {e.success() ? "success" : "", true}};
    std::vector<video::Marker> markers;
    if (learned) {
      const learners::Readout r = learned->policy().LastReadout();
      for (const auto& p : r.peaks) markers.push_back({p[0], p[1], p[2]});
      if (!r.peaks.empty() || r.subgoal != std::array<float, 9>{})
        captions.push_back({Str("subgoal dp (mm) ", static_cast<int>(1000 * r.subgoal[0]), " ",
                                static_cast<int>(1000 * r.subgoal[1]), " ", static_cast<int>(1000 * r.subgoal[2])),
                            false});
    }
    out->Write(rgb, captions, markers);
  };
}

// A recording's env_args: the demos' (so readers and `g2p train` take it as demos of the task),
// and what made the rollouts.
std::string RecordingArgs(const TaskSpec& task, const std::string& policy, int rollouts, uint64_t seed) {
  nlohmann::json j = nlohmann::json::parse(pipeline::EnvArgs(task, seed));
  j["recorded_policy"] = policy;
  j["rollouts"] = rollouts;
  return j.dump();
}

// Nothing g2p eval writes may be what acts: the replayed demos, or the trained run and its policy file.
void RefuseWritingOverThePolicy(const TaskSpec& task, const std::string& policy_spec, const std::string& record,
                                const std::string& video_dir, int rollouts) {
  const std::string policy_input = policy_spec.rfind("replay:", 0) == 0 ? policy_spec.substr(7) : policy_spec;
  std::vector<std::string> outputs;
  if (!record.empty()) outputs.push_back(record);
  for (int i = 0; !video_dir.empty() && i < rollouts; ++i)
    outputs.push_back(video_dir + "/" + task.name() + "_" + std::to_string(i) + ".mp4");
  RefuseOverwritingInputs(outputs, {policy_input});
}

// An evaluation's identity: the task under its setting, what acted, the rollouts and their seeds.
std::string EvalHash(const TaskSpec& task, const pipeline::PolicySource& source, const std::string& policy_spec,
                     int rollouts, uint64_t seed, int batch) {
  return HashHex(task.name() + "|" + task.SettingKey() + "|" +
                 (source.kind == "learned" ? "learned:" + source.learned_hash : policy_spec) + "|" +
                 std::to_string(rollouts) + "|" + std::to_string(seed) +
                 (source.instruction.empty() ? "" : "|instruction:" + source.instruction) +
                 (batch > 1 ? "|batch:" + std::to_string(batch) : ""));
}

struct EvalArgs {
  TaskChoice task;
  std::string policy = "scripted";
  int rollouts = 50;
  uint64_t seed = 1000;
  std::optional<std::string> video, record, instruction;
  std::vector<std::string> set;
  int batch = 1;
  bool json = false;
};

void DeclareEval(OptionBinder& o, EvalArgs& a) {
  a.task.Declare(o, "the scripted policy's operator: consistent or diverse (as g2p demos)");
  o.Add("policy", &a.policy, "what acts: scripted, zero, replay:DEMOS.h5, or RUN_DIR of g2p train")
      .Add("rollouts", &a.rollouts, "rollouts, one world each, in parallel")
      .Add("seed", &a.seed, "rollout i runs task-instance seed S+i")
      .Maybe("video", &a.video, "write an mp4 per rollout into this folder")
      .Maybe("record", &a.record,
             "write every rollout into this demos file (robomimic layout; rewards mark where the task holds)")
      .Repeated("set", &a.set, "key=value for a trained policy's inference-time keys (a sampler, actions per chunk)")
      .Maybe("instruction", &a.instruction,
             "tell a learned policy this instead of the task's prompt (success is still the task's)")
      .Add("batch", &a.batch,
           "a learned policy's rollouts in lockstep, N worlds at a time, acting in one batched model call "
           "(Diffusion Policy samples the due sequences together; results within rounding of unbatched)")
      .Flag("json", &a.json, "print JSON (success_rate, rollouts, mean_steps_to_success, per rollout)");
}

int RunEval(const EvalArgs& a, const GivenOptions&) {
  const TaskSpec& task = a.task.Spec();
  const std::string& policy_spec = a.policy;
  pipeline::PolicySource source = pipeline::MakePolicySource(policy_spec, task, SettingsOf(a.set));
  if (a.instruction) {
    if (source.kind != "learned") throw UsageError("--instruction is for a learned policy, not '" + policy_spec + "'");
    source.instruction = *a.instruction;
  }
  const int rollouts = a.rollouts;
  const uint64_t seed = a.seed;
  if (rollouts <= 0) throw UsageError("--rollouts must be positive");
  const std::string video_dir = a.video.value_or("");
  if (!video_dir.empty()) std::filesystem::create_directories(video_dir);
  std::vector<std::unique_ptr<video::Mp4Writer>> videos(rollouts);
  const auto options = [&](int i, const tasks::Policy& policy) {
    tasks::RolloutOptions o;
    if (!video_dir.empty()) o.on_frame = VideoHook(task, policy, video_dir, i, videos[i]);
    return o;
  };
  const int batch = a.batch;
  if (batch <= 0) throw UsageError("--batch must be positive");
  if (batch > 1 && !video_dir.empty()) throw UsageError("--video records rollouts one at a time: drop --batch");
  const std::string record = a.record.value_or("");
  if (batch > 1 && !record.empty()) throw UsageError("--record records rollouts one at a time: drop --batch");
  RefuseWritingOverThePolicy(task, policy_spec, record, video_dir, rollouts);
  std::optional<OutputLock> record_lock;
  std::unique_ptr<pipeline::RolloutRecorder> recorder;
  if (!record.empty()) {
    if (std::filesystem::path(record).has_parent_path())
      std::filesystem::create_directories(std::filesystem::path(record).parent_path());
    record_lock.emplace(FileOutput(record, "record"));
    recorder = std::make_unique<pipeline::RolloutRecorder>(record, RecordingArgs(task, policy_spec, rollouts, seed));
  }
  std::function<void(int, Demo&&)> recorded;
  if (recorder)
    recorded = [&](int i, Demo&& d) {
      recorder->Add(i, std::move(d));
    };
  const auto shown = [](int done, int ok) {
    ShowProgress(Str("eval: ", done, " rollouts, ", ok, " successes"));
  };
  const pipeline::Rollouts r = batch > 1
                                   ? pipeline::RunRolloutsTogether(task, source, rollouts, seed, batch, shown)
                                   : pipeline::RunRollouts(task, source, rollouts, seed, options, shown, recorded);
  for (auto& v : videos)
    if (v) v->Finish();  // each video complete and in place, or an error naming it
  videos.clear();
  if (recorder) recorder->Finish(rollouts);
  EndProgress();
  const int ok = r.successes();
  const double rate = static_cast<double>(ok) / rollouts;
  const std::string hash = EvalHash(task, source, policy_spec, rollouts, seed, batch);
  if (a.json) {
    const nlohmann::json j = {
        {"task", task.name()},
        {"variation", task.variation()},
        {"policy", policy_spec},
        {"policy_run", source.policy_run.empty() ? nlohmann::json() : nlohmann::json(source.policy_run)},
        {"instruction", source.instruction.empty() ? task.prompt() : source.instruction},
        {"rollouts", rollouts},
        {"seed", seed},
        {"success_rate", rate},
        {"successes", ok},
        {"mean_steps_to_success", ok ? nlohmann::json(r.mean_steps_to_success()) : nlohmann::json()},
        {"horizon", task.horizon()},
        {"config_hash", hash},
        {"outcomes", r.OutcomeCounts()},
        {"per_rollout", r.PerRollout()}};
    std::cout << j.dump(2) << "\n";
  } else {
    std::printf("%s (%s), policy %s: success %d/%d (%.1f%%), mean steps to success %.1f, config %s\n",
                task.name().c_str(), task.variation().c_str(), policy_spec.c_str(), ok, rollouts, 100 * rate,
                r.mean_steps_to_success(), hash.c_str());
    std::printf("outcomes: %s\n", r.OutcomeSummary().c_str());
    std::printf("first close: %s\n", analysis::SummaryText(r.FirstCloses()).c_str());
    if (!video_dir.empty()) std::printf("videos in %s\n", video_dir.c_str());
    if (!record.empty()) std::printf("rollouts recorded in %s\n", record.c_str());
  }
  return 0;
}

}  // namespace

std::vector<Command> RobotCommands() {
  return {
      BoundCommand<DemosArgs>("demos", "scripted demonstrations of a task replica into a robomimic-layout HDF5 file",
                              DeclareDemos, RunDemos),
      BoundCommand<EvalArgs>("eval", "rollouts of a policy in a task replica: success rate, steps, videos", DeclareEval,
                             RunEval)};
}

G2P_REGISTER_COMMANDS(RobotCommands);

}  // namespace g2p::cli
