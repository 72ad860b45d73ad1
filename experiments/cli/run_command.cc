// `g2p run EXPERIMENT.ini`: an experiment's stage graph, run in parallel and resumably into the
// results store (on this machine, or as Slurm job arrays with --backend slurm), then its report.
// `g2p runs ls|show|rm` inspects the store.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "core/io/output_lock.h"
#include "core/util/check.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/registry/experiment.h"
#include "experiments/registry/plan.h"
#include "experiments/registry/runner.h"
#include "experiments/registry/slurm.h"
#include "experiments/registry/store.h"
#include "experiments/report/report.h"
#include "experiments/tune/tuner.h"

namespace g2p::cli {
namespace {

namespace fs = std::filesystem;

void PrintKeys() {
  for (const auto& k : registry::ExperimentKeyTable())
    std::printf("  %-34s %-7s %-14s %s\n", k.name.c_str(), k.type.c_str(), k.default_value.c_str(), k.help.c_str());
}

// What a cluster task runs to re-create this experiment's plan: the same program, files and
// settings, by absolute path.
struct RunArgs {
  std::optional<std::string> experiment, stage;
  std::vector<std::string> overlay, set;
  int jobs = 1;
  std::string store = "runs", backend = "local";
  bool dry_run = false, keys = false, no_requeue = false, status = false, collect = false;
  registry::SlurmOptions slurm;
};

void DeclareRun(OptionBinder& o, RunArgs& a) {
  o.Maybe("experiment", &a.experiment, "experiment file (experiments/configs/*.ini)")
      .Repeated("overlay", &a.overlay, "INI files laid over it, in order")
      .Repeated("set", &a.set, "key=value overriding any key (seeds=0,1,2)")
      .Add("jobs", &a.jobs, "stages at once (the cores are divided among them)")
      .Add("store", &a.store, "results store")
      .Flag("dry-run", &a.dry_run, "print the stage graph: done, to run, estimated time (slurm: the sbatch scripts)")
      .Flag("keys", &a.keys, "list every key an experiment file may set")
      .Add("backend", &a.backend,
           "local (this machine's cores) or slurm (job arrays on a cluster sharing the store's filesystem)")
      .Add("partition", &a.slurm.partition, "slurm: the partition (default: Slurm's)")
      .Add("time", &a.slurm.time, "slurm: each task's time limit, HH:MM:SS")
      .Add("cpus-per-task", &a.slurm.cpus_per_task, "slurm: cores per stage")
      .Add("mem", &a.slurm.mem, "slurm: memory per stage (e.g. 8G)")
      .Add("max-running", &a.slurm.max_running, "slurm: tasks of one array at once (0: no limit)")
      .Flag("no-requeue", &a.no_requeue, "slurm: a task warned of its time limit ends instead of requeueing itself")
      .Flag("status", &a.status, "slurm: done / running / pending / failed per stage kind, failures with their logs")
      .Maybe("stage", &a.stage, "run this one stage (KIND/HASH) as a cluster task does")
      .Flag("collect", &a.collect, "write the results and report from the store without running anything")
      .Positional("experiment", 1);
}

registry::Invocation SameInvocation(const RunArgs& a, const std::string& file, const std::string& store) {
  registry::Invocation how;
  how.program = fs::read_symlink("/proc/self/exe").string();
  how.workdir = fs::current_path().string();
  how.args = {"run", fs::absolute(file).string()};
  for (const std::string& o : a.overlay) how.args.insert(how.args.end(), {"--overlay", fs::absolute(o)});
  for (const std::string& s : a.set) how.args.insert(how.args.end(), {"--set", s});
  how.args.insert(how.args.end(), {"--store", fs::absolute(store).string()});
  return how;
}

registry::SlurmOptions SlurmOptionsOf(const RunArgs& a) {
  registry::SlurmOptions o = a.slurm;
  o.requeue = !a.no_requeue;
  if (o.cpus_per_task < 1) throw UsageError("--cpus-per-task must be at least 1");
  if (o.max_running < 0) throw UsageError("--max-running must be ≥ 0 (0: no throttle)");
  return o;
}

// The experiment's index and cells, saying where an earlier view of another configuration went.
void WriteResultsSaying(const registry::Experiment& e, const registry::Plan& plan, const registry::RunReport& r,
                        const std::string& store) {
  const std::string kept = registry::WriteResults(e, plan, r, store);
  if (!kept.empty())
    std::fprintf(stderr, "%s: the store's view of another configuration is kept: g2p report %s\n", e.name.c_str(),
                 (fs::path(store) / kept).c_str());
}

// The experiment's results and report from what its stages left in the store.
int Collect(const registry::Experiment& e, const registry::Plan& plan, const std::string& store) {
  const registry::RunReport r = registry::SurveyReport(plan, store);
  WriteResultsSaying(e, plan, r, store);
  const report::Written w = report::WriteReport(store, e.name, (fs::path(store) / e.name / "report").string());
  std::printf("%s: %d of %zu stages done, %d failed, %d skipped\n\n%s\nreport: %s\n", e.name.c_str(), r.already_done,
              plan.stages.size(), r.failed, r.skipped, w.markdown.c_str(), w.html.c_str());
  return r.already_done == static_cast<int>(plan.stages.size()) ? 0 : 1;
}

// --backend slurm: submit what is missing; report when nothing is missing or queued (otherwise the
// submission's report job does).
int RunOnSlurm(const RunArgs& a, const registry::Experiment& e, const registry::Plan& plan, const std::string& file,
               const std::string& store) {
  const bool dry = a.dry_run;
  const int outstanding =
      registry::SubmitToSlurm(e, plan, store, SameInvocation(a, file, store), SlurmOptionsOf(a), dry, std::cout);
  if (outstanding > 0 || dry) return 0;
  return Collect(e, plan, store);
}

int RunRun(const RunArgs& a, const GivenOptions& given) {
  if (a.keys) {
    PrintKeys();
    return 0;
  }
  if (!a.experiment)
    throw UsageError("--experiment is required (an experiment INI file, e.g. experiments/configs/quick.ini)");
  const std::string& file = *a.experiment;
  const registry::Experiment e = registry::LoadExperiment(file, a.overlay, a.set);
  const std::string& store = a.store;
  if (std::error_code ec; fs::exists(store, ec) && !fs::is_directory(store, ec))
    throw UsageError("--store " + store + " is a file; a results store is a folder");
  const registry::Plan plan = registry::BuildPlan(e);
  const std::string& backend = a.backend;
  if (backend != "local" && backend != "slurm")
    throw UsageError("--backend must be local or slurm, got '" + backend + "'");
  if (a.stage) {
    const int i = registry::FindStage(plan, *a.stage, file);
    return registry::RunSingleStage(plan, store, i, given.Threads(), std::cerr) == registry::StageState::kDone ? 0 : 1;
  }
  if (a.collect) return Collect(e, plan, store);
  if (a.status) return registry::PrintSlurmStatus(e, plan, store, std::cout) > 0 ? 1 : 0;
  if (backend == "slurm") return RunOnSlurm(a, e, plan, file, store);
  registry::RunOptions o;
  o.jobs = a.jobs;
  o.threads = given.Threads();
  if (o.jobs < 1) throw UsageError("--jobs must be at least 1");
  if (a.dry_run) {
    registry::PrintDryRun(plan, store, o, std::cout);
    return 0;
  }
  const registry::RunReport r = registry::RunPlan(plan, store, o, std::cerr);
  WriteResultsSaying(e, plan, r, store);
  if (r.ran == 0 && r.failed == 0)
    std::printf("%s: nothing to do: all %zu stages were already done (%s/stages)\n", e.name.c_str(), plan.stages.size(),
                store.c_str());
  else
    std::printf("%s: %d stages ran, %d were done before, %d failed, %d skipped, in %.1f min\n", e.name.c_str(), r.ran,
                r.already_done, r.failed, r.skipped, r.seconds / 60);
  const report::Written w = report::WriteReport(store, e.name, (fs::path(store) / e.name / "report").string());
  std::printf("\n%s\nreport: %s\n", w.markdown.c_str(), w.html.c_str());
  return r.failed > 0 || r.skipped > 0 ? 1 : 0;
}

struct RunsArgs {
  std::optional<std::string> action;
  std::string name, store = "runs";
};

void DeclareRuns(OptionBinder& o, RunsArgs& a) {
  o.Maybe("action", &a.action, "ls, show or rm")
      .Add("name", &a.name, "an experiment in the store")
      .Add("store", &a.store, "results store")
      .Positional("action", 1)
      .Positional("name", 1);
}

int RunRuns(const RunsArgs& a, const GivenOptions&) {
  if (!a.action) throw UsageError("--action is required (ls, show or rm)");
  const std::string &store = a.store, &what = *a.action, &name = a.name;
  if (what == "ls") {
    for (const std::string& n : registry::ListExperiments(store)) {
      const auto j = registry::ReadExperimentIndex(store, n);
      int done = 0;
      for (const auto& c : j["cells"]) done += c["status"] == "done";
      std::printf("%-16s %3d/%-3zu cells done  config %s  %s\n", n.c_str(), done, j["cells"].size(),
                  j.value("config_hash", "").c_str(), j.value("file", "").c_str());
    }
    return 0;
  }
  if (name.empty()) throw UsageError("g2p runs " + what + " needs an experiment name (g2p runs ls lists them)");
  const auto j = registry::ReadExperimentIndex(store, name);
  if (what == "show") {
    std::printf("%s (%s), config %s\n", name.c_str(), j.value("file", "").c_str(), j.value("config_hash", "").c_str());
    for (const auto& c : j["cells"])
      std::printf("  %-52s %-8s %s\n", c["path"].get<std::string>().c_str(), c["status"].get<std::string>().c_str(),
                  c.contains("success_rate") ? Str(100 * c["success_rate"].get<double>(), " %").c_str()
                                             : c.value("error", "").c_str());
    return 0;
  }
  if (what == "rm") {
    // The experiment's index and cells only: stage outputs may be shared by other experiments.
    // Under the store's lock, so a run writing this view is not cut in half.
    const OutputLock lock = OutputLock::Folder(store);
    std::string kept;  // the views of its other configurations are experiments of their own
    for (const std::string& n : registry::ListExperiments(store))
      if (n.rfind(name + "@", 0) == 0) kept += " " + n;
    const fs::path view = fs::path(store) / name;
    if (kept.empty()) {
      fs::remove_all(view);
    } else {  // NAME/slurm records the submissions of every configuration of NAME, the kept ones' too
      for (const auto& e : fs::directory_iterator(view))
        if (e.path().filename() != "slurm") fs::remove_all(e.path());
    }
    std::printf("removed %s (its stages stay in %s/stages, shared with other experiments)\n", view.c_str(),
                store.c_str());
    if (kept.empty()) return 0;
    const std::string records = fs::exists(view / "slurm")
                                    ? "; and " + (view / "slurm").string() + ", the Slurm records of their submissions"
                                    : "";
    std::printf("kept, each removed by its own g2p runs rm NAME@HASH:%s%s\n", kept.c_str(), records.c_str());
    return 0;
  }
  throw UsageError("g2p runs: unknown action '" + what + "' (expected ls, show or rm)");
}

struct ReportArgs {
  std::optional<std::string> runs;
  std::string format = "md";
};

void DeclareReport(OptionBinder& o, ReportArgs& a) {
  o.Maybe("runs", &a.runs, "the experiment's folder in the store (runs/NAME), or a tune's (runs/tunes/NAME)")
      .Add("format", &a.format, "md or csv to standard output; html: write RUNS/report/report.html and print its path")
      .Positional("runs", 1);
}

int RunReport(const ReportArgs& a, const GivenOptions&) {
  if (!a.runs) throw UsageError("--runs is required (an experiment's folder in the store, e.g. runs/quick)");
  const fs::path dir = fs::path(*a.runs);
  const std::string& format = a.format;
  if (fs::exists(dir / "tune.json")) {  // a tune's folder, STORE/tunes/NAME
    if (format != "md") throw UsageError("a tune's report is Markdown (with trajectory.png beside it): --format md");
    std::printf("%s", tune::WriteTuneReport(dir.string()).c_str());
    return 0;
  }
  const fs::path clean = dir.filename().empty() ? dir.parent_path() : dir;  // runs/quick/ as runs/quick
  const std::string store = clean.parent_path().empty() ? "." : clean.parent_path().string();
  const report::Written w = report::WriteReport(store, clean.filename().string(), (clean / "report").string());
  if (format == "md") {
    std::printf("%s", w.markdown.c_str());
  } else if (format == "csv") {
    std::ifstream in(w.csv);
    std::cout << in.rdbuf();
  } else if (format == "html") {
    std::printf("%s\n", w.html.c_str());
  } else {
    throw UsageError("--format must be md, csv or html, got '" + format + "'");
  }
  return 0;
}

std::vector<Command> RunCommands() {
  return {BoundCommand<RunArgs>(
              "run", "run an experiment (INI): its stages in parallel and resumably, into the store; then its report",
              DeclareRun, RunRun),
          BoundCommand<RunsArgs>("runs", "the results store: ls (experiments), show NAME (its cells), rm NAME",
                                 DeclareRuns, RunRuns),
          BoundCommand<ReportArgs>("report",
                                   "an experiment's report: its table beside the paper's, the claims' verdicts, charts",
                                   DeclareReport, RunReport)};
}

}  // namespace

G2P_REGISTER_COMMANDS(RunCommands);

}  // namespace g2p::cli
