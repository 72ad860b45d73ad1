// Submitting a plan to Slurm and reading its progress back: sbatch scripts, the submission
// records, and squeue / sacct / scontrol parsed into per-stage states.
#include "experiments/registry/slurm.h"

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/util/check.h"
#include "core/util/text.h"
#include "experiments/registry/runner.h"

namespace g2p::registry {
namespace {

namespace fs = std::filesystem;

// ---- Running Slurm's commands ----

std::string ShellQuote(const std::string& s) {
  std::string q = "'";
  for (char c : s) {
    if (c == '\'')
      q += "'\\''";  // close, an escaped quote, reopen
    else
      q += c;
  }
  return q + "'";
}

std::string CommandLine(const std::vector<std::string>& argv) {
  std::string line;
  for (const std::string& a : argv) {
    if (!line.empty()) line += ' ';
    line += ShellQuote(a);
  }
  return line;
}

struct Output {
  int status = -1;   // the command's exit status; 127 when it is not installed
  std::string text;  // its standard output and error
};

Output Capture(const std::vector<std::string>& argv) {
  Output o;
  FILE* p = ::popen((CommandLine(argv) + " 2>&1").c_str(), "r");
  if (!p) return o;
  char buf[4096];
  for (size_t n; (n = std::fread(buf, 1, sizeof buf, p)) > 0;) o.text.append(buf, n);
  const int w = ::pclose(p);
  o.status = WIFEXITED(w) ? WEXITSTATUS(w) : -1;
  return o;
}

std::vector<std::string> Lines(const std::string& text) {
  std::vector<std::string> out = Split(text, '\n');
  std::erase(out, std::string());
  return out;
}

// ---- What was submitted: STORE/NAME/slurm/submissions.jsonl ----

fs::path SlurmDir(const std::string& store, const Experiment& e) {
  return fs::absolute(fs::path(store) / e.name / "slurm");
}

std::string StageId(const Stage& s) {
  return s.kind + "/" + s.hash;
}

// Each stage's latest array task ("JOB_INDEX"), from every submission so far.
std::map<std::string, std::string> SubmittedTasks(const fs::path& dir) {
  std::map<std::string, std::string> task;
  std::ifstream in(dir / "submissions.jsonl");
  int line = 0;
  for (std::string l; std::getline(in, l);) {
    ++line;
    const auto j = nlohmann::json::parse(l, nullptr, false);
    if (!j.is_object() || !j.contains("job") || !j.contains("stages") || !j["stages"].is_array())
      G2P_FAIL((dir / "submissions.jsonl").string(), ":", line,
               ": not a submission record (expected {\"job\": …, \"stages\": […]}); remove the line to forget it");
    for (size_t i = 0; i < j["stages"].size(); ++i)
      task[j["stages"][i].get<std::string>()] = Str(j["job"].get<std::string>(), "_", i);
  }
  return task;
}

void RecordSubmission(const fs::path& dir, const nlohmann::json& record) {
  std::ofstream(dir / "submissions.jsonl", std::ios::app) << record.dump() << "\n";
}

// ---- What Slurm says ----

struct TaskState {
  std::string state, reason, exit_code;
};

// The queued and running tasks, array elements one per line ("123_4").
std::map<std::string, TaskState> Queue() {
  const Output o = Capture({"squeue", "--me", "-h", "-r", "-o", "%i|%T|%r"});
  if (o.status != 0) G2P_FAIL("squeue failed (exit ", o.status, "): ", o.text, "(is Slurm installed and reachable?)");
  std::map<std::string, TaskState> q;
  for (const std::string& l : Lines(o.text)) {
    const auto f = Split(l, '|');
    if (f.size() >= 3) q[f[0]] = {f[1], f[2], ""};
  }
  return q;
}

// The end states of the given jobs' tasks: sacct where the cluster keeps accounting, else what
// slurmctld still holds (scontrol, for MinJobAge after the end).
std::map<std::string, TaskState> Finished(const std::set<std::string>& jobs) {
  std::map<std::string, TaskState> f;
  if (jobs.empty()) return f;
  std::string ids;
  for (const std::string& j : jobs) ids += (ids.empty() ? "" : ",") + j;
  const Output a = Capture({"sacct", "-n", "-P", "-X", "-j", ids, "-o", "JobID,State,ExitCode,Reason"});
  if (a.status == 0) {
    for (const std::string& l : Lines(a.text)) {
      const auto v = Split(l, '|');
      if (v.size() >= 4) f[v[0]] = {Split(v[1], ' ')[0], v[3], v[2]};  // "CANCELLED by 0" → CANCELLED
    }
    return f;
  }
  for (const std::string& job : jobs) {
    const Output s = Capture({"scontrol", "-o", "show", "job", job});
    if (s.status != 0) continue;  // purged: the store alone tells
    for (const std::string& l : Lines(s.text)) {
      std::map<std::string, std::string> kv;
      for (const std::string& field : Split(l, ' ')) {
        const size_t eq = field.find('=');
        if (eq != std::string::npos) kv[field.substr(0, eq)] = field.substr(eq + 1);
      }
      const std::string id = kv.count("ArrayTaskId") ? kv["ArrayJobId"] + "_" + kv["ArrayTaskId"] : kv["JobId"];
      f[id] = {kv["JobState"], kv["Reason"], kv["ExitCode"]};
    }
  }
  return f;
}

std::string PadLeft(const std::string& s, size_t width) {
  return std::string(width - std::min(width, s.size()), ' ') + s;
}

std::string JobOf(const std::string& task) {
  return task.substr(0, task.find('_'));
}

// ---- Writing the scripts ----

struct Array {
  std::string name;  // "02-train"
  std::string kind;
  std::vector<int> stages;      // plan indices, in array-index order
  std::set<std::string> after;  // jobs (or array tasks) it waits for
  std::string job;              // once submitted
};

std::string Header(const std::string& job_name, const SlurmOptions& o, int cpus) {
  std::string h = "#!/bin/bash\n#SBATCH --job-name=" + job_name + "\n";
  h += Str("#SBATCH --cpus-per-task=", cpus, "\n");
  if (!o.partition.empty()) h += "#SBATCH --partition=" + o.partition + "\n";
  if (!o.time.empty()) h += "#SBATCH --time=" + o.time + "\n";
  if (!o.mem.empty()) h += "#SBATCH --mem=" + o.mem + "\n";
  return h;
}

std::string Dependency(const std::set<std::string>& after, const std::string& type,
                       const std::map<std::string, std::string>& placeholder) {
  if (after.empty()) return "";
  std::string d = "#SBATCH --dependency=" + type;
  for (const std::string& a : after) d += ":" + (placeholder.count(a) ? placeholder.at(a) : a);
  return d + "\n";
}

std::string ArrayScript(const Experiment& e, const Plan& plan, const Array& a, const Invocation& how,
                        const SlurmOptions& o, const fs::path& dir, const std::map<std::string, std::string>& ids) {
  std::string s = Header("g2p-" + e.name + "-" + a.kind, o, o.cpus_per_task);
  s += Str("#SBATCH --array=0-", a.stages.size() - 1, o.max_running > 0 ? Str("%", o.max_running) : "", "\n");
  s += "#SBATCH --output=" + (dir / "logs" / "%A_%a.log").string() + "\n";
  // afterany, not afterok: a task whose input failed starts, finds the input not done and exits at
  // once (RunSingleStage), so one failed training leaves the rest of its array's dependants to run,
  // and a requeued task's first exit can never count as its array's failure.
  s += Dependency(a.after, "afterany", ids);
  if (o.requeue) s += Str("#SBATCH --requeue\n#SBATCH --signal=B:USR1@", o.warn_seconds, "\n");
  s += "# One stage of experiment " + e.name + " per array task, into the shared results store.\nstages=(\n";
  for (int i : a.stages) s += "  " + StageId(plan.stages[i]) + "  # " + plan.stages[i].label + "\n";
  s += ")\ncd " + ShellQuote(how.workdir) + " || exit 1\n";
  s += CommandLine(std::vector<std::string>{how.program}) + " " + CommandLine(how.args) +
       " --stage \"${stages[$SLURM_ARRAY_TASK_ID]}\" &\n";
  // The stage process gets SIGTERM either way; it leaves the stage incomplete and exits. USR1 is
  // Slurm's warning before the time limit: the task then requeues itself to resume.
  s += R"(child=$!
requeue=0
trap 'kill -TERM "$child" 2>/dev/null' TERM
trap 'requeue=1; kill -TERM "$child" 2>/dev/null' USR1
while wait "$child"; [ $? -gt 128 ] && kill -0 "$child" 2>/dev/null; do :; done
wait "$child"
rc=$?
if [ "$requeue" = 1 ] && [ "$rc" != 0 ]; then scontrol requeue "$SLURM_JOB_ID"; fi
exit "$rc"
)";
  return s;
}

std::string ReportScript(const Experiment& e, const std::set<std::string>& after, const Invocation& how,
                         const SlurmOptions& o, const fs::path& dir, const std::map<std::string, std::string>& ids) {
  std::string s = Header("g2p-" + e.name + "-report", o, 1);
  s += "#SBATCH --output=" + (dir / "logs" / "%j-report.log").string() + "\n";
  s += Dependency(after, "afterany", ids);
  s += "# The experiment's results and report, from whatever the stages left in the store.\n";
  s += "cd " + ShellQuote(how.workdir) + " || exit 1\n";
  s += "exec " + CommandLine(std::vector<std::string>{how.program}) + " " + CommandLine(how.args) + " --collect\n";
  return s;
}

std::string Submit(const fs::path& script) {
  const Output o = Capture({"sbatch", "--parsable", script.string()});
  if (o.status != 0) G2P_FAIL(script.string(), ": sbatch refused it (exit ", o.status, "): ", o.text);
  const std::string id = o.text.substr(0, o.text.find_first_of(";\n"));
  if (id.empty() || id.find_first_not_of("0123456789") != std::string::npos)
    G2P_FAIL(script.string(), ": sbatch answered '", o.text, "', expected a job id");
  return id;
}

fs::path NewSubmissionDir(const fs::path& dir) {
  for (int n = 1;; ++n) {
    const fs::path d = dir / Str("submit-", n < 10 ? "00" : n < 100 ? "0" : "", n);
    if (!fs::exists(d)) return d;
  }
}

// The cluster's largest array index + 1 (MaxArraySize, 1001 unless configured).
int MaxArraySize() {
  const Output o = Capture({"scontrol", "show", "config"});
  for (const std::string& l : Lines(o.text))
    if (l.rfind("MaxArraySize", 0) == 0) {
      const size_t eq = l.find('=');
      if (eq != std::string::npos) return std::max(1, std::atoi(l.c_str() + eq + 1));
    }
  return 1001;
}

// The stages to submit grouped into arrays: level = 1 + the highest level of an input also being
// submitted; one array per level and kind, split where it would exceed the cluster's array size.
std::vector<Array> Arrays(const Plan& plan, const std::vector<bool>& todo, const std::map<int, std::string>& inflight,
                          int max_tasks) {
  std::vector<int> level(plan.stages.size(), 0);
  std::map<std::pair<int, std::string>, int> index;  // (level, kind) → array
  std::vector<Array> arrays;
  std::vector<int> array_of(plan.stages.size(), -1);
  for (size_t i = 0; i < plan.stages.size(); ++i) {
    if (!todo[i]) continue;
    for (int d : plan.stages[i].deps)
      if (todo[d]) level[i] = std::max(level[i], level[d] + 1);
  }
  std::vector<int> order;
  for (size_t i = 0; i < plan.stages.size(); ++i)
    if (todo[i]) order.push_back(static_cast<int>(i));
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return level[a] < level[b]; });
  for (int i : order) {
    const auto key = std::make_pair(level[i], plan.stages[i].kind);
    if (!index.count(key) || static_cast<int>(arrays[index[key]].stages.size()) >= max_tasks) {
      index[key] = static_cast<int>(arrays.size());
      arrays.push_back({Str(arrays.size() + 1 < 10 ? "0" : "", arrays.size() + 1, "-", plan.stages[i].kind),
                        plan.stages[i].kind,
                        {},
                        {},
                        ""});
    }
    Array& a = arrays[index[key]];
    a.stages.push_back(i);
    array_of[i] = index[key];
    for (int d : plan.stages[i].deps) {
      if (todo[d]) a.after.insert("@" + arrays[array_of[d]].name);  // resolved once submitted
      if (inflight.count(d)) a.after.insert(inflight.at(d));
    }
  }
  return arrays;
}

}  // namespace

int SubmitToSlurm(const Experiment& e, const Plan& plan, const std::string& store, const Invocation& how,
                  const SlurmOptions& o, bool dry_run, std::ostream& out) {
  const fs::path dir = SlurmDir(store, e);
  const std::vector<StageState> states = Survey(plan, store);
  const std::map<std::string, std::string> submitted = SubmittedTasks(dir);
  const std::map<std::string, TaskState> queue =
      submitted.empty() || dry_run ? std::map<std::string, TaskState>{} : Queue();
  std::vector<bool> todo(plan.stages.size(), false);
  std::map<int, std::string> inflight;  // stage → its queued or running task
  int done = 0;
  for (size_t i = 0; i < plan.stages.size(); ++i) {
    const auto t = submitted.find(StageId(plan.stages[i]));
    if (states[i] == StageState::kDone)
      ++done;
    else if (t != submitted.end() && queue.count(t->second))
      inflight[static_cast<int>(i)] = t->second;
    else
      todo[i] = true;
  }
  std::vector<Array> arrays = Arrays(plan, todo, inflight, dry_run ? 1001 : MaxArraySize());
  const int count = static_cast<int>(std::count(todo.begin(), todo.end(), true));
  out << e.name << ": " << plan.stages.size() << " stages: " << done << " done, " << inflight.size()
      << " queued or running in Slurm, " << count << " to submit as " << arrays.size() << " job arrays\n";
  if (count == 0) return static_cast<int>(inflight.size());
  const fs::path sub = NewSubmissionDir(dir);
  std::map<std::string, std::string> ids;  // "@NAME" → job id (or, in a dry run, a placeholder)
  std::set<std::string> all;
  for (Array& a : arrays) {
    const std::string script = ArrayScript(e, plan, a, how, o, dir, ids);
    if (dry_run) {
      out << "\n# " << (sub / (a.name + ".sbatch")).string() << "\n" << script;
      ids["@" + a.name] = "<job of " + a.name + ">";
    } else {
      fs::create_directories(sub);
      fs::create_directories(dir / "logs");
      const fs::path path = sub / (a.name + ".sbatch");
      WriteTextAtomically(path.string(), script);
      a.job = Submit(path);
      ids["@" + a.name] = a.job;
      nlohmann::json stages = nlohmann::json::array();
      for (int i : a.stages) stages.push_back(StageId(plan.stages[i]));
      RecordSubmission(dir, {{"job", a.job},
                             {"kind", a.kind},
                             {"submission", sub.filename().string()},
                             {"script", path.string()},
                             {"submitted", std::time(nullptr)},
                             {"stages", stages}});
      out << "  " << a.name << ": job " << a.job << ", " << a.stages.size() << " tasks"
          << (a.after.empty() ? "" : ", after " + std::to_string(a.after.size()) + " jobs") << "\n";
    }
    all.insert("@" + a.name);
  }
  for (const auto& [stage, task] : inflight) all.insert(JobOf(task));
  const std::string report = ReportScript(e, all, how, o, dir, ids);
  if (dry_run) {
    out << "\n# " << (sub / "report.sbatch").string() << "\n" << report;
  } else {
    WriteTextAtomically((sub / "report.sbatch").string(), report);
    out << "  report: job " << Submit(sub / "report.sbatch") << " (after all of them)\n"
        << "follow it with: g2p run " << e.file << " --status; logs in " << (dir / "logs").string() << "\n";
  }
  return count + static_cast<int>(inflight.size());
}

int PrintSlurmStatus(const Experiment& e, const Plan& plan, const std::string& store, std::ostream& out) {
  const fs::path dir = SlurmDir(store, e);
  const RunReport stored = SurveyReport(plan, store);
  const std::map<std::string, std::string> submitted = SubmittedTasks(dir);
  const std::map<std::string, TaskState> queue = submitted.empty() ? std::map<std::string, TaskState>{} : Queue();
  std::set<std::string> ended_jobs;
  for (size_t i = 0; i < plan.stages.size(); ++i) {
    const auto t = submitted.find(StageId(plan.stages[i]));
    if (stored.states[i] != StageState::kDone && t != submitted.end() && !queue.count(t->second))
      ended_jobs.insert(JobOf(t->second));
  }
  const std::map<std::string, TaskState> ended = Finished(ended_jobs);
  const std::vector<std::string> columns = {"done", "running", "pending", "failed", "not run"};
  std::map<std::string, std::map<std::string, int>> table;
  std::vector<std::string> kinds, failures;
  for (size_t i = 0; i < plan.stages.size(); ++i) {
    const Stage& s = plan.stages[i];
    if (!table.count(s.kind)) kinds.push_back(s.kind);
    const auto t = submitted.find(StageId(s));
    std::string col = "not run";
    if (stored.states[i] == StageState::kDone) {
      col = "done";
    } else if (t != submitted.end() && queue.count(t->second)) {
      col = queue.at(t->second).state == "RUNNING" || queue.at(t->second).state == "COMPLETING" ? "running" : "pending";
    } else if (t != submitted.end() && ended.count(t->second)) {
      const TaskState& f = ended.at(t->second);
      // Not a failure of its own: it refused to run without an input not done, or (submitted by a build
      // whose arrays used afterok + --kill-on-invalid-dep) Slurm cancelled it for a failed input.
      const bool blocked =
          f.reason.find("Dependency") != std::string::npos ||
          std::any_of(s.deps.begin(), s.deps.end(), [&](int d) { return stored.states[d] != StageState::kDone; });
      if (!blocked) {
        col = "failed";
        const std::string log = (dir / "logs" / (t->second + ".log")).string();
        failures.push_back(Str(s.label, ": Slurm ", f.state, " (exit ", f.exit_code, ", reason ", f.reason, "); log ",
                               log, stored.errors[i].empty() ? "" : "; " + stored.errors[i]));
      }
    } else if (stored.states[i] == StageState::kFailed) {
      col = "failed";
      failures.push_back(s.label + ": " + stored.errors[i] + " (" + StageDir(store, s) + ".failed.json)");
    }
    ++table[s.kind][col];
  }
  out << e.name << ": " << plan.stages.size() << " stages (store " << store << ", Slurm records in " << dir.string()
      << ")\n  " << std::string(10, ' ');
  for (const std::string& c : columns) out << " " << PadLeft(c, 8);
  out << "\n";
  for (const std::string& k : kinds) {
    out << "  " << k << std::string(10 - std::min<size_t>(10, k.size()), ' ');
    for (const std::string& c : columns) out << " " << PadLeft(Str(table[k][c]), 8);
    out << "\n";
  }
  if (!failures.empty()) out << "failed:\n";
  for (const std::string& f : failures) out << "  " << f << "\n";
  return static_cast<int>(failures.size());
}

}  // namespace g2p::registry
