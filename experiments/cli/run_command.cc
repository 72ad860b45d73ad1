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
registry::Invocation SameInvocation(const po::variables_map& vm, const std::string& file, const std::string& store) {
  registry::Invocation how;
  how.program = fs::read_symlink("/proc/self/exe").string();
  how.workdir = fs::current_path().string();
  how.args = {"run", fs::absolute(file).string()};
  for (const std::string& o : Strings(vm, "overlay")) how.args.insert(how.args.end(), {"--overlay", fs::absolute(o)});
  for (const std::string& s : Strings(vm, "set")) how.args.insert(how.args.end(), {"--set", s});
  how.args.insert(how.args.end(), {"--store", fs::absolute(store).string()});
  return how;
}

registry::SlurmOptions SlurmOptionsOf(const po::variables_map& vm) {
  registry::SlurmOptions o;
  o.partition = vm["partition"].as<std::string>();
  o.time = vm["time"].as<std::string>();
  o.mem = vm["mem"].as<std::string>();
  o.cpus_per_task = vm["cpus-per-task"].as<int>();
  o.max_running = vm["max-running"].as<int>();
  o.requeue = !vm.count("no-requeue");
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
int RunOnSlurm(const po::variables_map& vm, const registry::Experiment& e, const registry::Plan& plan,
               const std::string& file, const std::string& store) {
  const bool dry = vm.count("dry-run") > 0;
  const int outstanding =
      registry::SubmitToSlurm(e, plan, store, SameInvocation(vm, file, store), SlurmOptionsOf(vm), dry, std::cout);
  if (outstanding > 0 || dry) return 0;
  return Collect(e, plan, store);
}

int RunRun(const po::variables_map& vm) {
  if (vm.count("keys")) {
    PrintKeys();
    return 0;
  }
  const std::string file =
      Required<std::string>(vm, "experiment", "(an experiment INI file, e.g. experiments/configs/quick.ini)");
  const registry::Experiment e = registry::LoadExperiment(file, Strings(vm, "overlay"), Strings(vm, "set"));
  const std::string store = vm["store"].as<std::string>();
  const registry::Plan plan = registry::BuildPlan(e);
  const std::string backend = vm["backend"].as<std::string>();
  if (backend != "local" && backend != "slurm")
    throw UsageError("--backend must be local or slurm, got '" + backend + "'");
  if (vm.count("stage")) {
    const int i = registry::FindStage(plan, vm["stage"].as<std::string>(), file);
    return registry::RunSingleStage(plan, store, i, vm["threads"].as<int>(), std::cerr) == registry::StageState::kDone
               ? 0
               : 1;
  }
  if (vm.count("collect")) return Collect(e, plan, store);
  if (vm.count("status")) return registry::PrintSlurmStatus(e, plan, store, std::cout) > 0 ? 1 : 0;
  if (backend == "slurm") return RunOnSlurm(vm, e, plan, file, store);
  registry::RunOptions o;
  o.jobs = vm["jobs"].as<int>();
  o.threads = vm["threads"].as<int>();
  if (o.jobs < 1) throw UsageError("--jobs must be at least 1");
  if (vm.count("dry-run")) {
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

int RunRuns(const po::variables_map& vm) {
  const std::string store = vm["store"].as<std::string>(),
                    what = Required<std::string>(vm, "action", "(ls, show or rm)");
  const std::string name = vm.count("name") ? vm["name"].as<std::string>() : "";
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

int RunReport(const po::variables_map& vm) {
  const fs::path dir =
      fs::path(Required<std::string>(vm, "runs", "(an experiment's folder in the store, e.g. runs/quick)"));
  const std::string format = vm["format"].as<std::string>();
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
  return {{"run", "run an experiment (INI): its stages in parallel and resumably, into the store; then its report",
           [](po::options_description& d, po::positional_options_description& p) {
             d.add_options()("experiment", po::value<std::string>(), "experiment file (experiments/configs/*.ini)")(
                 "overlay", po::value<std::vector<std::string>>()->multitoken(), "INI files laid over it, in order")(
                 "set", po::value<std::vector<std::string>>()->multitoken(),
                 "key=value overriding any key (seeds=0,1,2)")("jobs", po::value<int>()->default_value(1),
                                                               "stages at once (the cores are divided among them)")(
                 "store", po::value<std::string>()->default_value("runs"), "results store")(
                 "dry-run", "print the stage graph: done, to run, estimated time (slurm: the sbatch scripts)")(
                 "keys", "list every key an experiment file may set")(
                 "backend", po::value<std::string>()->default_value("local"),
                 "local (this machine's cores) or slurm (job arrays on a cluster sharing the store's filesystem)")(
                 "partition", po::value<std::string>()->default_value(""), "slurm: the partition (default: Slurm's)")(
                 "time", po::value<std::string>()->default_value(""), "slurm: each task's time limit, HH:MM:SS")(
                 "cpus-per-task", po::value<int>()->default_value(2), "slurm: cores per stage")(
                 "mem", po::value<std::string>()->default_value(""), "slurm: memory per stage (e.g. 8G)")(
                 "max-running", po::value<int>()->default_value(0), "slurm: tasks of one array at once (0: no limit)")(
                 "no-requeue", "slurm: a task warned of its time limit ends instead of requeueing itself")(
                 "status", "slurm: done / running / pending / failed per stage kind, failures with their logs")(
                 "stage", po::value<std::string>(), "run this one stage (KIND/HASH) as a cluster task does")(
                 "collect", "write the results and report from the store without running anything");
             p.add("experiment", 1);
           },
           RunRun},
          {"runs", "the results store: ls (experiments), show NAME (its cells), rm NAME",
           [](po::options_description& d, po::positional_options_description& p) {
             d.add_options()("action", po::value<std::string>(), "ls, show or rm")("name", po::value<std::string>(),
                                                                                   "an experiment in the store")(
                 "store", po::value<std::string>()->default_value("runs"), "results store");
             p.add("action", 1).add("name", 1);
           },
           RunRuns},
          {"report", "an experiment's report: its table beside the paper's, the claims' verdicts, charts",
           [](po::options_description& d, po::positional_options_description& p) {
             d.add_options()("runs", po::value<std::string>(),
                             "the experiment's folder in the store (runs/NAME), or a tune's (runs/tunes/NAME)")(
                 "format", po::value<std::string>()->default_value("md"),
                 "md or csv to standard output; html: write RUNS/report/report.html and print its path");
             p.add("runs", 1);
           },
           RunReport}};
}

}  // namespace

G2P_REGISTER_COMMANDS(RunCommands);

}  // namespace g2p::cli
