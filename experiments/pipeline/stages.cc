// Pipeline stages.
#include "experiments/pipeline/stages.h"

#include <atomic>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/data/io/demos.h"
#include "core/data/io/recording.h"
#include "core/io/file_hash.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "sim_bullet/kitchen/session.h"
#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/rollout.h"

namespace g2p::pipeline {

namespace fs = std::filesystem;

std::vector<std::string> Play(const PlayOptions& o, const std::function<void(int, int, int64_t)>& progress) {
  fs::create_directories(o.out);
  std::vector<std::string> paths(o.players);
  std::atomic<int> done{0};
  std::atomic<int64_t> frames{0};
  std::mutex print;
  // One session per task: each is deterministic on its own, so files are identical for any --threads.
  ParallelFor(o.players, 1, [&](int64_t lo, int64_t hi) {
    for (int64_t p = lo; p < hi; ++p) {
      kitchen::SessionConfig c;
      c.player = static_cast<int>(p);
      c.seed = o.seed;
      c.minutes = o.minutes;
      c.layout = o.layout;
      c.recipe = o.recipe;
      const Recording r = kitchen::PlaySession(c);
      char name[64];
      std::snprintf(name, sizeof(name), "kitchen_s%llu_p%02d.h5", static_cast<unsigned long long>(o.seed),
                    static_cast<int>(p));
      paths[p] = (fs::path(o.out) / name).string();
      WriteRecording(paths[p], r);
      frames += r.frames();
      const int n = ++done;
      std::lock_guard<std::mutex> lock(print);
      if (progress) progress(n, o.players, frames);
    }
  });
  return paths;
}

ExtractResult Extract(const std::vector<std::string>& files, const GraspConfig& config, bool refine,
                      const std::function<void(int, int)>& progress) {
  // Each recording is read, labelled and scored by one worker and dropped before the next, so
  // memory holds the recordings in flight (one per thread), not all of them: hours of play are
  // gigabytes of recordings and a few megabytes of labels.
  struct PerFile {
    Labels labels;  // this recording's alone, its index already the final one
    RecordingIdentity source;
    GraspRuleCounts counts;
    IntervalScores intervals;
    ContactScores contacts;
    SubgoalErrors subgoals;
  };
  std::vector<PerFile> per(files.size());
  std::mutex print;
  int done = 0;
  ParallelFor(static_cast<int64_t>(files.size()), 1, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) {
      const Recording r = ReadRecording(files[i]);
      PerFile& f = per[i];
      const uint32_t rec = static_cast<uint32_t>(i);
      const std::vector<GraspInterval> intervals = DetectGraspIntervals(r, config, &f.counts);
      f.source = {FileContentHash(files[i]), r.frames(), r.seed};
      AppendLabels(r, rec, intervals, f.labels, refine);
      if (!r.true_contacts.empty()) {
        f.intervals = ScoreIntervals(r, intervals);
        f.contacts = ScoreContacts(r, rec, f.labels);
        f.subgoals = ScoreSubgoals(r, rec, f.labels);
      }
      std::lock_guard<std::mutex> lock(print);
      if (progress) progress(++done, static_cast<int>(files.size()));
    }
  });
  ExtractResult x;
  GraspRuleCounts& t = x.counts;
  for (size_t i = 0; i < files.size(); ++i) {
    PerFile& f = per[i];
    x.labels.recordings.push_back(fs::path(files[i]).filename().string());
    x.labels.sources.push_back(f.source);
    MergeLabels(std::move(f.labels), x.labels);
    const GraspRuleCounts& c = f.counts;
    t.candidates += c.candidates, t.too_short += c.too_short, t.truncated += c.truncated;
    t.low_motion += c.low_motion, t.no_keypoint += c.no_keypoint, t.cut_by_dropout += c.cut_by_dropout;
    t.kept += c.kept, t.resumed_closed += c.resumed_closed, t.no_game_grasp += c.no_game_grasp;
    const IntervalScores& s = f.intervals;
    x.intervals.detected += s.detected, x.intervals.truth += s.truth, x.intervals.matched += s.matched;
    x.contacts.labels += f.contacts.labels, x.contacts.hits += f.contacts.hits;
    const SubgoalErrors& e = f.subgoals;
    x.subgoals.position += e.position * e.grasps, x.subgoals.rotation += e.rotation * e.grasps;
    x.subgoals.raw_position += e.raw_position * e.grasps, x.subgoals.raw_rotation += e.raw_rotation * e.grasps;
    x.subgoals.grasps += e.grasps;
  }
  return x;
}

// robomimic reads type and env_kwargs to make an environment (env_utils.py); the type says what
// made the demos rather than pretending to be robosuite's, so robomimic's rollouts refuse it while
// its training reads the rest. cameras names the obs streams; agentview_camera which camera the
// agentview stream is (the head camera for the robot replicas).
std::string EnvArgs(const tasks::TaskSpec& t, uint64_t seed) {
  const nlohmann::json kwargs = {{"task", t.name()},
                                 {"variation", t.variation()},
                                 {"control_freq", robot::kControlHz},
                                 {"horizon", t.horizon()},
                                 {"camera_names", {"agentview", "eye_in_hand"}},
                                 {"camera_heights", tasks::kImageSize},
                                 {"camera_widths", tasks::kImageSize}};
  const nlohmann::json j = {
      {"type", "g2p.sim_bullet"},
      {"env_kwargs", kwargs},
      {"env_name", t.name()},
      {"task", t.name()},
      {"variation", t.variation()},
      {"operator", tasks::Name(t.operator_style())},
      {"prompt", t.prompt()},
      {"seed", seed},
      {"horizon", t.horizon()},
      {"controller",
       {{"type", "OSC_POSE"},
        {"control_freq", robot::kControlHz},
        {"output_max",
         {robot::kMaxStepM, robot::kMaxStepM, robot::kMaxStepM, robot::kMaxStepRad, robot::kMaxStepRad,
          robot::kMaxStepRad}},
        {"gripper", "-1 open, +1 close; grasp assist when both fingers touch one object while closing"}}},
      {"cameras", {"agentview", "eye_in_hand"}},
      {"agentview_camera", t.policy_camera()},
      {"camera_size", tasks::kImageSize},
      {"simulator", "g2p sim_bullet (Bullet 120 Hz)"}};
  return j.dump();
}

DemosResult ScriptedDemos(const tasks::TaskSpec& task, int n, uint64_t seed, const std::string& out,
                          const std::function<void(int, int)>& progress, const DemosOptions& layout) {
  if (fs::path(out).has_parent_path()) fs::create_directories(fs::path(out).parent_path());
  // Each demo is written when its batch ends, so memory is one batch whatever n is, and a killed
  // run resumes at the batch it was in (attempt seeds follow the attempt count: the same demos).
  DemosWriter writer(out, EnvArgs(task, seed), layout);
  const int batch = 8, max_attempts = 3 * n + 10;
  DemosResult r;
  r.attempts = static_cast<int>(writer.attempts());
  while (writer.demos() < n && r.attempts < max_attempts) {
    std::vector<Demo> demos(batch);
    std::vector<char> ok(batch, 0);
    ParallelFor(batch, 1, [&](int64_t lo, int64_t hi) {
      for (int64_t i = lo; i < hi; ++i) {
        tasks::TaskInstance env(task, seed + r.attempts + i);
        tasks::ScriptedDemonstrator policy(env, seed + r.attempts + i);
        tasks::RolloutOptions options;
        options.record = true;
        options.after_success = kDemoStepsAfterSuccess;
        ok[i] = tasks::Rollout(env, policy, options, &demos[i]).success;
      }
    });
    for (int i = 0; i < batch && writer.demos() + writer.pending() < n; ++i)
      if (ok[i]) writer.Append(demos[i]);
    r.attempts += batch;
    writer.Commit(r.attempts);
    if (progress) progress(static_cast<int>(writer.demos()), r.attempts);
  }
  if (writer.demos() < n) {
    const int64_t kept = writer.demos();
    writer.Abandon();
    G2P_FAIL(task.name(), ": only ", kept, " of ", n, " scripted attempts succeeded in ", r.attempts,
             " tries; nothing written");
  }
  r.steps = writer.Finish();
  r.demos = n;
  return r;
}

}  // namespace g2p::pipeline
