// The data pipeline's stages as child processes, timed and measured.
#include "experiments/bench/data_workloads.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/util/check.h"
#include "core/util/process_usage.h"
#include "experiments/registry/plan.h"
#include "learners/affordance/pretrain.h"

extern char** environ;

namespace g2p::bench {
namespace {

namespace fs = std::filesystem;

int64_t BytesOf(const fs::path& p) {
  if (fs::is_regular_file(p)) return static_cast<int64_t>(fs::file_size(p));
  int64_t n = 0;
  if (fs::is_directory(p))
    for (const auto& e : fs::recursive_directory_iterator(p))
      if (e.is_regular_file()) n += static_cast<int64_t>(e.file_size());
  return n;
}

// Runs this g2p with args, output to log; its wall time and peak RSS. A failing stage fails the
// bench, naming the command and its log.
StageCost RunStage(const std::string& stage, const std::vector<std::string>& args, const fs::path& log,
                   const fs::path& output) {
  std::vector<std::string> argv = {fs::read_symlink("/proc/self/exe").string()};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c_argv;
  for (std::string& a : argv) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  posix_spawn_file_actions_t io;
  posix_spawn_file_actions_init(&io);
  posix_spawn_file_actions_addopen(&io, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
  posix_spawn_file_actions_adddup2(&io, STDOUT_FILENO, STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, c_argv[0], &io, nullptr, c_argv.data(), environ);
  posix_spawn_file_actions_destroy(&io);
  if (spawned != 0) G2P_FAIL("bench data: cannot start ", argv[0], ": ", std::strerror(spawned));
  int status = 0;
  rusage usage{};
  if (wait4(pid, &status, 0, &usage) != pid) G2P_FAIL("bench data: lost the ", stage, " process");
  StageCost c;
  c.stage = stage;
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  c.cpu_seconds = CpuSeconds(usage);
  c.peak_rss_bytes = static_cast<int64_t>(usage.ru_maxrss) * 1024;  // Linux reports kilobytes
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string command;
    for (const std::string& a : args) command += " " + a;
    G2P_FAIL("bench data: stage ", stage, " failed (g2p", command, "); its output is in ", log.string());
  }
  c.output_bytes = BytesOf(output);
  return c;
}

std::string Hours(double h) {
  std::ostringstream os;
  os << h;
  return os.str();
}

// The gameplay side of a prior experiment of this amount of play (experiments/registry/plan.h):
// its file, and its play, extract, features and pre-training stages in the order they run.
std::vector<registry::Stage> GameplayChain(const DataOptions& o, const DataRun& r, const fs::path& ini) {
  char minutes[32];
  std::snprintf(minutes, sizeof(minutes), "%.6g", r.minutes);
  std::ofstream(ini) << "[experiment]\ntasks = bowl_on_plate\nmethods =\nprior = true\n[pretrain]\nplayers = "
                     << r.players << "\nminutes = " << minutes << "\nstride = 2\ndr = 1\nbackbone = " << o.backbone
                     << "\nsteps = " << o.pretrain_steps << "\nbatch = " << affordance::PretrainOptions{}.batch
                     << "\nseed = " << o.seed << "\n";
  const registry::Plan plan = registry::BuildPlan(registry::LoadExperiment(ini.string()));
  // The pre-training with domain randomisation (the prior stage's first input) and what it needs.
  std::set<int> chain;
  std::vector<int> open = {plan.stages[plan.prior].deps[0]};
  while (!open.empty()) {
    const int i = open.back();
    open.pop_back();
    if (chain.insert(i).second) open.insert(open.end(), plan.stages[i].deps.begin(), plan.stages[i].deps.end());
  }
  std::vector<registry::Stage> stages;
  for (int i : chain) stages.push_back(plan.stages[i]);  // a plan lists a stage after its inputs
  return stages;
}

// One amount of play: each stage of its chain run by `g2p run --stage` (as a cluster task runs
// one) into a store of its own, so its figures are that process's.
DataRun RunAmount(const DataOptions& o, double hours) {
  DataRun r;
  r.hours = hours;
  PlayShape(hours, o.player_minutes, &r.players, &r.minutes);
  const fs::path dir = fs::path(o.dir) / ("h" + Hours(hours));
  fs::create_directories(dir);
  const std::string ini = (dir / "data.ini").string(), store = (dir / "store").string();
  for (const registry::Stage& s : GameplayChain(o, r, ini))
    r.stages.push_back(RunStage(
        s.kind,
        {"run", ini, "--stage", s.kind + "/" + s.hash, "--store", store, "--threads", std::to_string(o.threads)},
        dir / "stages.log", registry::StageDir(store, s)));
  if (!o.keep) fs::remove_all(dir);
  return r;
}

// Per doubling of play, how much more than linear the time grew between two amounts.
double PerDoublingBeyondLinear(double h1, double t1, double h2, double t2) {
  return std::pow((t2 / t1) / (h2 / h1), 1.0 / std::log2(h2 / h1));
}

struct Scaling {
  std::vector<double> per_doubling;  // between consecutive amounts
  double rss_ratio = 0;              // largest amount's peak RSS over the smallest's
};

Scaling ScalingOf(const std::vector<DataRun>& runs, size_t stage) {
  Scaling s;
  for (size_t i = 1; i < runs.size(); ++i)
    s.per_doubling.push_back(PerDoublingBeyondLinear(runs[i - 1].hours, runs[i - 1].stages[stage].cpu_seconds,
                                                     runs[i].hours, runs[i].stages[stage].cpu_seconds));
  s.rss_ratio = static_cast<double>(runs.back().stages[stage].peak_rss_bytes) / runs[0].stages[stage].peak_rss_bytes;
  return s;
}

}  // namespace

void PlayShape(double hours, double player_minutes, int* players, double* minutes) {
  G2P_CHECK(hours > 0 && player_minutes > 0, "bench data: hours and player minutes must be positive");
  const double total = hours * 60;
  *players = std::max(1, static_cast<int>(std::ceil(total / player_minutes - 1e-9)));
  *minutes = total / *players;
}

std::vector<DataRun> RunDataWorkloads(const DataOptions& o) {
  if (o.hours.empty()) G2P_FAIL("bench data: no --hours given");
  for (size_t i = 0; i < o.hours.size(); ++i)
    if (!(o.hours[i] > 0) || (i > 0 && o.hours[i] <= o.hours[i - 1]))
      G2P_FAIL("bench data: --hours must be positive and increasing, got ", o.hours[i], " at position ", i + 1);
  if (o.dir.empty() || fs::exists(o.dir))
    G2P_FAIL("bench data: --out ", o.dir.empty() ? "(none)" : o.dir,
             " must name a folder that does not exist yet (a resumed stage would not be measured)");
  std::vector<DataRun> runs;
  for (double h : o.hours) runs.push_back(RunAmount(o, h));
  if (!o.keep) fs::remove_all(o.dir);
  return runs;
}

std::string ToJson(const std::vector<DataRun>& runs) {
  nlohmann::json j = nlohmann::json::array();
  for (const DataRun& r : runs) {
    nlohmann::json stages = nlohmann::json::object();
    for (const StageCost& c : r.stages)
      stages[c.stage] = {{"seconds", c.seconds},
                         {"cpu_seconds", c.cpu_seconds},
                         {"peak_rss_bytes", c.peak_rss_bytes},
                         {"output_bytes", c.output_bytes}};
    j.push_back({{"hours", r.hours}, {"players", r.players}, {"minutes_per_player", r.minutes}, {"stages", stages}});
  }
  nlohmann::json scaling = nlohmann::json::object();
  for (size_t s = 0; runs.size() > 1 && s < runs[0].stages.size(); ++s) {
    const Scaling x = ScalingOf(runs, s);
    scaling[runs[0].stages[s].stage] = {{"per_doubling_beyond_linear", x.per_doubling},
                                        {"peak_rss_ratio", x.rss_ratio}};
  }
  return nlohmann::json({{"data", j}, {"scaling", scaling}}).dump();
}

std::string ToTable(const std::vector<DataRun>& runs) {
  std::ostringstream os;
  char line[256];
  os << "g2p bench data (each stage a child process: wall and CPU time, peak RSS, bytes written)\n";
  for (const DataRun& r : runs) {
    std::snprintf(line, sizeof(line), "%g h of play (%d players x %.3g min)\n", r.hours, r.players, r.minutes);
    os << line;
    for (const StageCost& c : r.stages) {
      std::snprintf(line, sizeof(line),
                    "  %-9s wall %8.1f s  CPU %8.1f s (%7.1f s/h)  peak RSS %6.0f MB  wrote %8.0f MB\n",
                    c.stage.c_str(), c.seconds, c.cpu_seconds, c.cpu_seconds / r.hours, c.peak_rss_bytes / 1e6,
                    c.output_bytes / 1e6);
      os << line;
    }
  }
  if (runs.size() < 2) return os.str();
  os << "scaling (CPU time per doubling of play beyond linear, 1.00 = linear; peak RSS largest / smallest)\n";
  for (size_t s = 0; s < runs[0].stages.size(); ++s) {
    const Scaling x = ScalingOf(runs, s);
    std::snprintf(line, sizeof(line), "  %-9s", runs[0].stages[s].stage.c_str());
    os << line;
    for (size_t i = 1; i < runs.size(); ++i) {
      std::snprintf(line, sizeof(line), "  %g→%g h %.2f×", runs[i - 1].hours, runs[i].hours, x.per_doubling[i - 1]);
      os << line;
    }
    std::snprintf(line, sizeof(line), "  RSS %.2f×\n", x.rss_ratio);
    os << line;
  }
  return os.str();
}

}  // namespace g2p::bench
