// The stage scheduler: workers take ready stages, each inside a oneTBB arena of its share of cores.
#include "experiments/registry/runner.h"

#include <fcntl.h>
#include <tbb/task_arena.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <mutex>
#include <optional>
#include <thread>

#include "core/io/atomic_file.h"
#include "core/io/output_lock.h"
#include "core/io/termination.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "core/util/process_usage.h"
#include "experiments/cli/version.h"
#include "experiments/registry/stage_kinds.h"
#include "experiments/registry/stage_record.h"

namespace g2p::registry {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

void WriteJson(const std::string& path, const nlohmann::json& j) {
  WriteTextAtomically(path, j.dump(2) + "\n");
}

std::string Minutes(double seconds) {
  return seconds < 90 ? Str(static_cast<int>(seconds + 0.5), " s") : Str(static_cast<int>(seconds / 60 + 0.5), " min");
}

// The lock serialising, across processes, the updates of the store's shared files (journal.jsonl,
// timings.json): a cluster's tasks complete concurrently.
OutputLock StoreFilesLock(const std::string& store) {
  return OutputLock::FileWaiting((fs::path(store) / ".files").string());
}

// All cores unless bounded.
int Cores(int threads) {
  return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

// Stages at once: --jobs, at most one per core of --threads (which all jobs share).
int Jobs(const RunOptions& o) {
  return std::max(1, std::min(o.jobs, Cores(o.threads)));
}

// Said before a run or its estimate when --jobs asked for more stages at once than there are cores.
std::string JobsNote(const RunOptions& o) {
  if (Jobs(o) >= o.jobs) return "";
  return Str("note: --jobs ", o.jobs, " with ", Cores(o.threads), " core", Cores(o.threads) == 1 ? "" : "s",
             " (--threads, shared by all jobs): ", Jobs(o), " stage", Jobs(o) == 1 ? "" : "s", " at a time\n");
}

// Held while a stage turns complete (result.json written, STAGE_DIR.partial renamed), so a
// termination signal never removes a directory that is being renamed into place.
std::mutex& CompletionMutex() {
  static std::mutex m;
  return m;
}

}  // namespace

Timings::Timings(std::string store) : path_((fs::path(store) / "timings.json").string()) {
  Load();
}

void Timings::Load() {
  std::ifstream in(path_);
  if (!in) return;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object()) return;  // a damaged file only loses the estimates
  per_kind_.clear();
  for (const auto& [kind, v] : j.items())
    if (v.is_array() && v.size() == 2 && v[0].is_number() && v[1].is_number())
      per_kind_[kind] = {v[0].get<double>(), v[1].get<double>()};
}

// The first known of: this store's rate under the stage's rate key, the default under it (a
// learner's own), the store's rate for its kind (a learner without a default: the other
// learners'), the default for its kind, one second a unit.
double Timings::Estimate(const Stage& s) const {
  const auto measured = [&](const std::string& key) {
    const auto it = per_kind_.find(key);
    return it != per_kind_.end() && it->second.first > 0 ? it->second.second / it->second.first : -1.0;
  };
  for (const auto& rate : {measured(s.rate_key), DefaultRate(s.rate_key), measured(s.kind), DefaultRate(s.kind)})
    if (rate >= 0) return rate * s.work;
  return s.work;
}

void Timings::Record(const Stage& s, double seconds) {
  const OutputLock lock = StoreFilesLock(fs::path(path_).parent_path().string());
  Load();  // cluster tasks finishing at once each add their own measurement
  for (const std::string& key : {s.kind, s.rate_key}) {
    if (key.empty()) continue;
    auto& [units, total] = per_kind_[key];
    units += s.work;
    total += seconds;
  }
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [kind, v] : per_kind_) j[kind] = {v.first, v.second};
  WriteJson(path_, j);
}

namespace {

struct Outcome {
  StageState state = StageState::kPending;
  std::string error;
  double seconds = -1;  // of a run that completed; < 0 when it was done before or failed
};

// Runs stage i into STAGE_DIR.partial and renames it into place with its result.json, or records
// its failure in STAGE_DIR.failed.json. Inputs are the caller's business.
Outcome ExecuteStage(const Plan& plan, const std::string& store, int i, int threads) {
  const Stage& s = plan.stages[i];
  const std::string dir = StageDir(store, s), partial = dir + ".partial", failed = dir + ".failed.json";
  std::optional<OutputLock> lock;
  try {
    lock.emplace(OutputLock::File(dir));  // a local run and a cluster task never run one stage at once
  } catch (const std::exception& e) {
    return {StageState::kFailed, e.what()};  // not the stage's failure: no STAGE_DIR.failed.json
  }
  std::string damage;
  switch (InspectStage(dir, s, &damage)) {
    case StageRecord::kDone:
      return {StageState::kDone, ""};  // done while we waited
    case StageRecord::kDamaged:
      SetAsideDamaged(dir, damage, std::cerr);
      break;
    case StageRecord::kAbsent:
      break;
  }
  if (!s.resumable) fs::remove_all(partial);
  fs::create_directories(partial);
  StageContext c;
  c.dir = partial;
  for (int d : s.deps) c.inputs.push_back(StageDir(store, plan.stages[d]));
  std::ofstream log(fs::path(partial) / "log.txt", std::ios::app);
  c.log = &log;
  const auto start = Clock::now();
  // The process's CPU time and peak memory around the stage: its own when it ran alone (--jobs 1).
  const double cpu_before = CpuSeconds(SelfUsage());
  try {
    nlohmann::json result;
    tbb::task_arena arena(threads);
    arena.execute([&] { result = s.run(c); });
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    const rusage after = SelfUsage();
    {
      const std::lock_guard<std::mutex> g(CompletionMutex());
      WriteJson(partial + "/result.json", {{"stage", s.kind},
                                           {"label", s.label},
                                           {"key", s.key},
                                           {"config_hash", s.hash},
                                           {"git", cli::GitHash()},
                                           {"seconds", seconds},
                                           {"cpu_s", CpuSeconds(after) - cpu_before},
                                           {"peak_rss_mb", PeakRssMegabytes(after)},
                                           {"result", result}});
      log.close();
      fs::remove(failed);
      fs::rename(partial, dir);  // atomic: the stage is done exactly when its directory exists
    }
    {
      // One line per completion, appended: the store's history (a stage never completes twice).
      const OutputLock files = StoreFilesLock(store);
      std::ofstream(fs::path(store) / "journal.jsonl", std::ios::app)
          << nlohmann::json({{"stage", s.kind}, {"hash", s.hash}, {"label", s.label}, {"seconds", seconds}}).dump()
          << "\n";
    }
    return {StageState::kDone, "", seconds};
  } catch (const std::exception& e) {
    log << "failed: " << e.what() << "\n";
    WriteJson(failed, {{"stage", s.kind},
                       {"label", s.label},
                       {"config_hash", s.hash},
                       {"error", e.what()},
                       {"log", partial + "/log.txt"}});
    return {StageState::kFailed, e.what()};
  }
}

// While a single stage runs: SIGTERM or SIGINT leaves it incomplete and ends the process. The
// handler only writes the signal to a pipe; a thread does the rest outside signal context.
class TerminationGuard {
 public:
  TerminationGuard(std::string dir, bool resumable) : dir_(std::move(dir)), resumable_(resumable) {
    if (::pipe2(pipe_, O_CLOEXEC) != 0) G2P_FAIL("cannot create the termination pipe");
    WritePipe() = pipe_[1];
    struct sigaction sa = {};
    sa.sa_handler = [](int sig) {
      const unsigned char b = static_cast<unsigned char>(sig);
      [[maybe_unused]] const ssize_t n = ::write(WritePipe(), &b, 1);
    };
    sigemptyset(&sa.sa_mask);
    for (int k = 0; k < 2; ++k) ::sigaction(kSignals[k], &sa, &old_[k]);
    watcher_ = std::thread([this] { Watch(); });
  }
  ~TerminationGuard() {
    for (int k = 0; k < 2; ++k) ::sigaction(kSignals[k], &old_[k], nullptr);
    const unsigned char stop = 0;
    [[maybe_unused]] const ssize_t n = ::write(pipe_[1], &stop, 1);
    watcher_.join();
    ::close(pipe_[0]);
    ::close(pipe_[1]);
  }
  TerminationGuard(const TerminationGuard&) = delete;
  TerminationGuard& operator=(const TerminationGuard&) = delete;

 private:
  static constexpr int kSignals[2] = {SIGTERM, SIGINT};
  static int& WritePipe() {
    static int fd = -1;
    return fd;
  }
  void Watch() {
    unsigned char sig = 0;
    while (::read(pipe_[0], &sig, 1) < 0 && errno == EINTR) {
    }
    if (sig == 0) return;  // the stage ended first
    std::lock_guard<std::mutex> g(CompletionMutex());
    if (fs::exists(fs::path(dir_) / "result.json")) ::_exit(0);  // completed just before the signal
    const std::string partial = dir_ + ".partial";
    std::error_code ec;
    if (!resumable_) {
      // Renamed first, so writers still running find no STAGE_DIR.partial to add to.
      const std::string doomed = partial + ".terminated." + std::to_string(::getpid());
      fs::rename(partial, doomed, ec);
      fs::remove_all(doomed, ec);
    }
    RemoveRegisteredFiles();  // the temporaries it was writing and its lock files, as any command's handler does
    std::fprintf(stderr, "\nstage %s: terminated by signal %d; left incomplete (%s)\n", dir_.c_str(), sig,
                 resumable_ ? "its checkpoint resumes on the next run" : "its temporary directory removed");
    ::_exit(128 + sig);
  }
  std::string dir_;
  bool resumable_;
  int pipe_[2] = {-1, -1};
  struct sigaction old_[2] = {};
  std::thread watcher_;
};

}  // namespace

RunReport SurveyReport(const Plan& plan, const std::string& store) {
  RunReport r;
  r.states = Survey(plan, store);
  r.errors.assign(plan.stages.size(), "");
  for (size_t i = 0; i < plan.stages.size(); ++i) {  // deps come before their dependents
    if (r.states[i] == StageState::kDone) {
      ++r.already_done;
      continue;
    }
    const std::string failed = StageDir(store, plan.stages[i]) + ".failed.json";
    for (int d : plan.stages[i].deps)
      if (r.states[d] == StageState::kFailed || r.states[d] == StageState::kSkipped) {
        r.states[i] = StageState::kSkipped;
        r.errors[i] = "skipped: an input stage failed";
      }
    if (r.states[i] == StageState::kPending && fs::exists(failed)) {
      const auto j = nlohmann::json::parse(std::ifstream(failed), nullptr, false);
      r.states[i] = StageState::kFailed;
      r.errors[i] = j.is_object() && j.contains("error") && j["error"].is_string() ? j["error"].get<std::string>()
                                                                                   : "failed (" + failed + ")";
    }
    r.failed += r.states[i] == StageState::kFailed;
    r.skipped += r.states[i] == StageState::kSkipped;
  }
  return r;
}

int FindStage(const Plan& plan, const std::string& selector, const std::string& experiment) {
  for (size_t i = 0; i < plan.stages.size(); ++i) {
    const Stage& s = plan.stages[i];
    if (selector == s.hash || selector == s.kind + "/" + s.hash) return static_cast<int>(i);
  }
  G2P_FAIL(experiment, ": its plan has no stage '", selector, "' (expected KIND/HASH of one of its ",
           plan.stages.size(), " stages; did the experiment file or an overlay change since the stage was submitted?)");
}

StageState RunSingleStage(const Plan& plan, const std::string& store, int stage, int threads, std::ostream& progress) {
  const Stage& s = plan.stages[stage];
  const std::string dir = StageDir(store, s);
  if (StageDone(dir, s)) {
    progress << "stage " << s.label << ": already done (" << dir << ")\n";
    return StageState::kDone;
  }
  for (int d : s.deps)
    if (!StageDone(StageDir(store, plan.stages[d]), plan.stages[d]))
      G2P_FAIL("stage ", s.label, ": its input stage ", plan.stages[d].label, " (", StageDir(store, plan.stages[d]),
               ") is not done (it failed, was cancelled or never ran), so this stage cannot run; `g2p run … --status` "
               "says why, and the next run or submission runs both");
  const int cores = Cores(threads);
  const TerminationGuard guard(dir, s.resumable);
  progress << "stage " << s.label << " (" << s.kind << "/" << s.hash << ") on " << cores << " threads\n";
  const Outcome r = ExecuteStage(plan, store, stage, cores);
  if (r.seconds >= 0) Timings(store).Record(s, r.seconds);
  if (r.state == StageState::kFailed) progress << "failed: " << s.label << ": " << r.error << "\n";
  return r.state;
}

std::vector<StageState> Survey(const Plan& plan, const std::string& store) {
  std::vector<StageState> s;
  for (const Stage& st : plan.stages)
    s.push_back(StageDone(StageDir(store, st), st) ? StageState::kDone : StageState::kPending);
  return s;
}

void PrintDryRun(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& out) {
  const std::vector<StageState> states = Survey(plan, store);
  const Timings timings(store);
  std::map<std::string, std::array<double, 3>> per_kind;  // done, to run, estimated seconds
  double total = 0;
  for (size_t i = 0; i < plan.stages.size(); ++i) {
    const Stage& s = plan.stages[i];
    auto& k = per_kind[s.kind];
    if (states[i] == StageState::kDone) {
      ++k[0];
    } else {
      ++k[1];
      k[2] += timings.Estimate(s);
      total += timings.Estimate(s);
    }
  }
  out << plan.cells.size() << " grid cells (train + eval runs), " << plan.stages.size() << " stages:\n";
  for (const std::string& kind : StageKinds().Names()) {
    if (!per_kind.count(kind)) continue;
    const auto& k = per_kind[kind];
    out << "  " << kind << std::string(10 - std::min<size_t>(9, kind.size()), ' ') << static_cast<int>(k[0] + k[1])
        << " stages: " << static_cast<int>(k[0]) << " done, " << static_cast<int>(k[1]) << " to run (about "
        << Minutes(k[2]) << " of work)\n";
  }
  const int jobs = Jobs(o);
  out << JobsNote(o) << "estimated wall time with --jobs " << jobs << ": about " << Minutes(total / jobs)
      << " (per-stage rates from "
      << (fs::exists(fs::path(store) / "timings.json") ? "this store's earlier runs" : "defaults for a 2-core machine")
      << ")\n";
}

namespace {

// The run's workers share one scheduler: the stages' states (under its mutex), which are taken,
// how many are running, and the progress line.
class Scheduler {
 public:
  Scheduler(const Plan& plan, const std::string& store, int jobs, int threads_per_job, RunReport& report,
            Timings& timings, std::ostream& progress)
      : plan_(plan),
        store_(store),
        jobs_(jobs),
        threads_per_job_(threads_per_job),
        report_(report),
        timings_(timings),
        progress_(progress),
        taken_(plan.stages.size(), false) {}

  // Takes the next ready stage, runs it, until none is left and none is running.
  void Work() {
    std::unique_lock<std::mutex> g(m_);
    for (;;) {
      const int i = Next();
      if (i < 0) {
        if (running_ == 0) break;
        changed_.wait(g);
        continue;
      }
      taken_[i] = true;
      ++running_;
      Show();
      g.unlock();
      RunOne(i);
      g.lock();
      --running_;
      Show();
      changed_.notify_all();
    }
    changed_.notify_all();
  }

 private:
  void Show() {  // under m_
    int done = 0, left = 0;
    double left_estimate = 0;  // the stages not finished, at the rates measured so far
    for (size_t i = 0; i < plan_.stages.size(); ++i) {
      done += report_.states[i] == StageState::kDone;
      if (report_.states[i] == StageState::kPending) ++left, left_estimate += timings_.Estimate(plan_.stages[i]);
    }
    progress_ << "\rrun: " << done << "/" << plan_.stages.size() << " stages done, " << running_ << " running, "
              << left - running_ << " waiting, " << report_.failed << " failed, " << report_.skipped
              << " skipped; ETA about " << Minutes(left_estimate / jobs_) << "    " << std::flush;
  }

  // The next stage whose inputs are all done (under m_), stages that feed many others (play …
  // demos) before the per-cell train and eval ones, so every task's demos are ready early; stages
  // behind a failure become skipped.
  int Next() {
    int best = -1;
    for (bool again = true; again;) {
      again = false;
      for (size_t i = 0; i < plan_.stages.size(); ++i) {
        if (taken_[i] || report_.states[i] != StageState::kPending) continue;
        bool ready = true, blocked = false;
        for (int d : plan_.stages[i].deps) {
          ready &= report_.states[d] == StageState::kDone;
          blocked |= report_.states[d] == StageState::kFailed || report_.states[d] == StageState::kSkipped;
        }
        if (blocked) {
          report_.states[i] = StageState::kSkipped;
          report_.errors[i] = "skipped: an input stage failed";
          ++report_.skipped;
          again = true;
        } else if (ready) {
          if (!StageKinds().Get(plan_.stages[i].kind).per_cell) return static_cast<int>(i);
          if (best < 0) best = static_cast<int>(i);
        }
      }
    }
    return best;
  }

  void RunOne(int i) {  // outside m_ while the stage runs
    const Outcome r = ExecuteStage(plan_, store_, i, threads_per_job_);
    std::lock_guard<std::mutex> g(m_);
    if (r.seconds >= 0) timings_.Record(plan_.stages[i], r.seconds);
    report_.states[i] = r.state;
    report_.errors[i] = r.error;
    if (r.state == StageState::kDone) {
      ++(r.seconds >= 0 ? report_.ran : report_.already_done);
    } else {
      ++report_.failed;
      progress_ << "\nfailed: " << plan_.stages[i].label << ": " << r.error << "\n";
    }
  }

  const Plan& plan_;
  const std::string& store_;
  const int jobs_, threads_per_job_;
  RunReport& report_;
  Timings& timings_;
  std::ostream& progress_;
  std::mutex m_;
  std::condition_variable changed_;
  std::vector<bool> taken_;
  int running_ = 0;
};

}  // namespace

RunReport RunPlan(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& progress) {
  const OutputLock lock = OutputLock::Folder(store);  // two runs would race for the same stage folders
  const auto t0 = Clock::now();
  RunReport report;
  report.states = Survey(plan, store);
  report.errors.assign(plan.stages.size(), "");
  for (StageState s : report.states) report.already_done += s == StageState::kDone;
  Timings timings(store);
  const int cores = Cores(o.threads), jobs = Jobs(o);
  progress << JobsNote(o);
  if (!o.dry_run) {
    Scheduler scheduler(plan, store, jobs, std::max(1, cores / jobs), report, timings, progress);
    std::vector<std::thread> workers;
    for (int w = 0; w < jobs; ++w) workers.emplace_back([&] { scheduler.Work(); });
    for (auto& w : workers) w.join();
    progress << "\n";
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return report;
}

}  // namespace g2p::registry
