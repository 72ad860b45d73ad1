// The stage scheduler: workers take ready stages, each inside a oneTBB arena of its share of cores.
#include "experiments/registry/runner.h"

#include <tbb/task_arena.h>
#include <unistd.h>

#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "core/io/atomic_file.h"
#include "core/io/output_lock.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"
#include "experiments/cli/version.h"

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

// Defaults (seconds per unit) measured on a 2-core machine, until this store has measured its own.
double DefaultRate(const std::string& kind) {
  static const std::map<std::string, double> rates = {
      {"play", 4.0},   {"extract", 1.0},     {"features", 6.0}, {"pretrain", 1.0 / 900},
      {"demos", 0.25}, {"train", 1.0 / 150}, {"eval", 0.3}};
  const auto it = rates.find(kind);
  return it == rates.end() ? 1.0 : it->second;
}

}  // namespace

Timings::Timings(std::string store) : path_((fs::path(store) / "timings.json").string()) {
  std::ifstream in(path_);
  if (!in) return;
  const auto j = nlohmann::json::parse(in, nullptr, false);
  if (!j.is_object()) return;  // a damaged file only loses the estimates
  for (const auto& [kind, v] : j.items())
    if (v.is_array() && v.size() == 2) per_kind_[kind] = {v[0].get<double>(), v[1].get<double>()};
}

double Timings::Estimate(const Stage& s) const {
  const auto it = per_kind_.find(s.kind);
  const double rate =
      it != per_kind_.end() && it->second.first > 0 ? it->second.second / it->second.first : DefaultRate(s.kind);
  return rate * s.work;
}

void Timings::Record(const Stage& s, double seconds) {
  auto& [units, total] = per_kind_[s.kind];
  units += s.work;
  total += seconds;
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [kind, v] : per_kind_) j[kind] = {v.first, v.second};
  WriteJson(path_, j);
}

std::vector<StageState> Survey(const Plan& plan, const std::string& store) {
  std::vector<StageState> s;
  for (const Stage& st : plan.stages)
    s.push_back(fs::exists(fs::path(StageDir(store, st)) / "result.json") ? StageState::kDone : StageState::kPending);
  return s;
}

void PrintDryRun(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& out) {
  const std::vector<StageState> states = Survey(plan, store);
  const Timings timings(store);
  std::map<std::string, std::array<double, 3>> per_kind;  // done, to run, estimated seconds
  const std::vector<std::string> order = {"play", "extract", "features", "pretrain", "demos", "train", "eval"};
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
  for (const std::string& kind : order) {
    if (!per_kind.count(kind)) continue;
    const auto& k = per_kind[kind];
    out << "  " << kind << std::string(10 - std::min<size_t>(9, kind.size()), ' ') << static_cast<int>(k[0] + k[1])
        << " stages: " << static_cast<int>(k[0]) << " done, " << static_cast<int>(k[1]) << " to run (about "
        << Minutes(k[2]) << " of work)\n";
  }
  const int jobs = std::max(1, o.jobs);
  out << "estimated wall time with --jobs " << jobs << ": about " << Minutes(total / jobs) << " (per-stage rates from "
      << (fs::exists(fs::path(store) / "timings.json") ? "this store's earlier runs" : "defaults for a 2-core machine")
      << ")\n";
}

RunReport RunPlan(const Plan& plan, const std::string& store, const RunOptions& o, std::ostream& progress) {
  const OutputLock lock = OutputLock::Folder(store);  // two runs would race for the same stage folders
  const auto t0 = Clock::now();
  RunReport report;
  report.states = Survey(plan, store);
  report.errors.assign(plan.stages.size(), "");
  for (StageState s : report.states) report.already_done += s == StageState::kDone;
  Timings timings(store);
  const int cores = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());
  const int jobs = std::max(1, std::min(o.jobs, cores));
  const int threads_per_job = std::max(1, cores / jobs);

  std::mutex m;
  std::condition_variable changed;
  std::vector<bool> taken(plan.stages.size(), false);
  int running = 0;
  const auto show = [&] {  // under m
    int done = 0, left = 0;
    double left_estimate = 0;  // the stages not finished, at the rates measured so far
    for (size_t i = 0; i < plan.stages.size(); ++i) {
      done += report.states[i] == StageState::kDone;
      if (report.states[i] == StageState::kPending) ++left, left_estimate += timings.Estimate(plan.stages[i]);
    }
    progress << "\rrun: " << done << "/" << plan.stages.size() << " stages done, " << running << " running, "
             << left - running << " waiting, " << report.failed << " failed, " << report.skipped
             << " skipped; ETA about " << Minutes(left_estimate / jobs) << "    " << std::flush;
  };
  // The next stage whose inputs are all done, stages that feed many others (play … demos) before
  // the per-cell train and eval ones, so every task's demos are ready early; stages behind a
  // failure become skipped.
  const auto next = [&]() -> int {
    int best = -1;
    for (bool again = true; again;) {
      again = false;
      for (size_t i = 0; i < plan.stages.size(); ++i) {
        if (taken[i] || report.states[i] != StageState::kPending) continue;
        bool ready = true, blocked = false;
        for (int d : plan.stages[i].deps) {
          ready &= report.states[d] == StageState::kDone;
          blocked |= report.states[d] == StageState::kFailed || report.states[d] == StageState::kSkipped;
        }
        if (blocked) {
          report.states[i] = StageState::kSkipped;
          report.errors[i] = "skipped: an input stage failed";
          ++report.skipped;
          again = true;
        } else if (ready) {
          const bool per_cell = plan.stages[i].kind == "train" || plan.stages[i].kind == "eval";
          if (!per_cell) return static_cast<int>(i);
          if (best < 0) best = static_cast<int>(i);
        }
      }
    }
    return best;
  };
  const auto run_one = [&](int i) {
    const Stage& s = plan.stages[i];
    const std::string dir = StageDir(store, s), partial = dir + ".partial", failed = dir + ".failed.json";
    if (!s.resumable) fs::remove_all(partial);
    fs::create_directories(partial);
    StageContext c;
    c.dir = partial;
    for (int d : s.deps) c.inputs.push_back(StageDir(store, plan.stages[d]));
    std::ofstream log(fs::path(partial) / "log.txt", std::ios::app);
    c.log = &log;
    const auto start = Clock::now();
    try {
      nlohmann::json result;
      tbb::task_arena arena(threads_per_job);
      arena.execute([&] { result = s.run(c); });
      const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
      WriteJson(partial + "/result.json", {{"stage", s.kind},
                                           {"label", s.label},
                                           {"key", s.key},
                                           {"config_hash", s.hash},
                                           {"git", cli::GitHash()},
                                           {"seconds", seconds},
                                           {"result", result}});
      log.close();
      fs::remove(failed);
      fs::rename(partial, dir);  // atomic: the stage is done exactly when its directory exists
      std::lock_guard<std::mutex> g(m);
      // One line per completion, appended: the store's history (a stage never completes twice).
      std::ofstream(fs::path(store) / "journal.jsonl", std::ios::app)
          << nlohmann::json({{"stage", s.kind}, {"hash", s.hash}, {"label", s.label}, {"seconds", seconds}}).dump()
          << "\n";
      timings.Record(s, seconds);
      report.states[i] = StageState::kDone;
      ++report.ran;
    } catch (const std::exception& e) {
      log << "failed: " << e.what() << "\n";
      WriteJson(failed, {{"stage", s.kind},
                         {"label", s.label},
                         {"config_hash", s.hash},
                         {"error", e.what()},
                         {"log", partial + "/log.txt"}});
      std::lock_guard<std::mutex> g(m);
      report.states[i] = StageState::kFailed;
      report.errors[i] = e.what();
      ++report.failed;
      progress << "\nfailed: " << s.label << ": " << e.what() << "\n";
    }
  };
  const auto worker = [&] {
    std::unique_lock<std::mutex> g(m);
    for (;;) {
      const int i = next();
      if (i < 0) {
        if (running == 0) break;
        changed.wait(g);
        continue;
      }
      taken[i] = true;
      ++running;
      show();
      g.unlock();
      run_one(i);
      g.lock();
      --running;
      show();
      changed.notify_all();
    }
    changed.notify_all();
  };
  if (!o.dry_run) {
    std::vector<std::thread> workers;
    for (int w = 0; w < jobs; ++w) workers.emplace_back(worker);
    for (auto& w : workers) w.join();
    progress << "\n";
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  return report;
}

}  // namespace g2p::registry
