// Tables, claims and pages from the results store.
#include "experiments/report/report.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/random/bootstrap.h"
#include "core/util/check.h"
#include "core/util/text.h"
#include "experiments/pipeline/prior_stage.h"
#include "experiments/registry/plan.h"
#include "experiments/registry/store.h"
#include "experiments/report/charts.h"
#include "experiments/report/first_close_section.h"
#include "experiments/report/paper_values.h"
#include "learners/policy/learner.h"
#include "sim_bullet/tasks/rollout.h"

namespace g2p::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// One cell's result: its rollouts' successes (1, 0) and how they ended, or none when it did not finish.
struct CellResult {
  json cell;
  std::vector<double> rollouts;
  bool done = false;
  std::map<std::string, int> endings;  // per-rollout "outcome" → rollouts (none in older results)
  // Per rollout, where the hand first closed (none: never closed); results before the eval stage
  // recorded it have no events at all.
  std::vector<std::optional<analysis::CloseEvent>> closes;
};

struct Key {  // a table entry: (learner, variant, demos, task)
  std::string learner, variant;
  int demos;
  std::string task;
  auto operator<=>(const Key&) const = default;
};

struct Data {
  json index;
  std::string name;
  std::vector<std::string> learners, variants, tasks;
  std::vector<int> demos;
  std::map<Key, std::map<uint64_t, CellResult>> by_seed;  // entry → seed → its cell's result
  std::vector<json> failures;
  std::map<std::string, int64_t> fewest_steps;  // learner → the fewest training steps of its finished cells
};

template <typename T>
void AddUnique(std::vector<T>& v, const T& x) {
  if (std::find(v.begin(), v.end(), x) == v.end()) v.push_back(x);
}

Data Load(const std::string& store, const std::string& name) {
  Data d;
  d.name = name;
  d.index = registry::ReadExperimentIndex(store, name);
  for (const json& c : d.index["cells"]) {
    CellResult o{c, {}, false, {}, {}};
    const std::string path = (fs::path(store) / name / "cells" / c["path"].get<std::string>() / "result.json").string();
    std::ifstream in(path);
    const json r = in ? json::parse(in, nullptr, false) : json();
    const bool whole = r.is_object() && r.contains("metrics") && r["metrics"].is_object() &&
                       r["metrics"].contains("per_rollout") && r["metrics"]["per_rollout"].is_array();
    // A cell the index counts as done must have its numbers: never report it as finished without.
    if (c["status"] == "done" && !whole)
      G2P_FAIL(path, ": the cell is done in experiment.json but its result is ",
               !in                ? "missing"
               : r.is_discarded() ? "not JSON (truncated?)"
                                  : "without metrics.per_rollout",
               "; `g2p run EXPERIMENT --collect --store ", store, "` rewrites it from the stages");
    if (c["status"] == "done") {
      if (r["metrics"].contains("train_steps") && r["metrics"]["train_steps"].is_number_integer()) {
        const int64_t steps = r["metrics"]["train_steps"].get<int64_t>();
        const auto [it, fresh] = d.fewest_steps.emplace(c["learner"].get<std::string>(), steps);
        if (!fresh) it->second = std::min(it->second, steps);
      }
      for (const json& p : r["metrics"]["per_rollout"]) {
        const bool outcome = p.is_object() && p.contains("outcome");
        if (!p.is_object() || !p.contains("success") || !p["success"].is_boolean() ||
            (outcome && !p["outcome"].is_string()))
          G2P_FAIL(path, ": metrics.per_rollout holds ", p.dump(), ", expected {\"success\": true|false",
                   ", \"outcome\": \"…\" (optional)}");
        o.rollouts.push_back(p["success"].get<bool>() ? 1.0 : 0.0);
        if (outcome) ++o.endings[p["outcome"].get<std::string>()];
        if (const auto close = p.find("first_close"); close != p.end())
          o.closes.push_back(close->is_null() ? std::nullopt
                                              : std::optional(analysis::CloseEventFromJson(*close, path)));
      }
      o.done = true;
    } else {
      d.failures.push_back(c);
    }
    const Key k{c["learner"], c["variant"], c["demos"], c["task"]};
    AddUnique(d.learners, k.learner);
    AddUnique(d.variants, k.variant);
    AddUnique(d.tasks, k.task);
    AddUnique(d.demos, k.demos);
    d.by_seed[k][c["seed"].get<uint64_t>()] = o;
  }
  return d;
}

double Mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return v.empty() ? 0 : s / v.size();
}

double Std(const std::vector<double>& v) {  // sample standard deviation, as the paper's ± over seeds
  if (v.size() < 2) return 0;
  const double m = Mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / (v.size() - 1));
}

// Success (%) per finished seed of an entry.
std::vector<double> SeedRates(const Data& d, const Key& k) {
  std::vector<double> out;
  const auto it = d.by_seed.find(k);
  if (it == d.by_seed.end()) return out;
  for (const auto& [seed, o] : it->second)
    if (o.done) out.push_back(100 * Mean(o.rollouts));
  return out;
}

// The paper's value of an entry, if it reports one: [mean, std] in %.
bool PaperEntry(const std::string& table, const Key& k, double* mean, double* std) {
  const json& p = PaperValues();
  const json* v = nullptr;
  if (table == "3" && p["table3"].contains(k.learner) && p["table3"][k.learner].contains(k.variant) &&
      p["table3"][k.learner][k.variant].contains(std::to_string(k.demos)))
    v = &p["table3"][k.learner][k.variant][std::to_string(k.demos)];
  // Ablations are the paper's Table IV (ACT, 5 demos), whichever table the experiment follows.
  const bool ablation = p["table4"].contains(k.variant) && k.variant != "ours";
  if ((table == "4" || (table == "3" && ablation)) && k.learner == "act" && k.demos == 5 &&
      p["table4"].contains(k.variant))
    v = &p["table4"][k.variant];
  if (table == "2" && k.learner == "act" && p["table2"].contains(k.variant)) {
    const json& t = p["table2"][k.variant];
    if (!t.contains(k.task)) return false;
    *mean = 100.0 * t[k.task][0].get<double>() / t[k.task][1].get<double>();
    *std = -1;  // reported as counts, without a spread
    return true;
  }
  if (!v || v->is_null() || !v->contains(k.task)) return false;
  *mean = (*v)[k.task][0];
  *std = (*v)[k.task][1];
  return true;
}

std::string Fixed(double v, int digits = 1) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

std::string MeanStd(const std::vector<double>& rates) {
  if (rates.empty()) return "–";
  return Fixed(Mean(rates)) + " ± " + Fixed(Std(rates)) + (rates.size() < 2 ? " (1 seed)" : "");
}

// The pooled per-rollout outcomes of an entry over seeds both entries finished, paired.
void Pairs(const Data& d, const Key& a, const Key& b, std::vector<double>* xa, std::vector<double>* xb) {
  const auto ia = d.by_seed.find(a), ib = d.by_seed.find(b);
  if (ia == d.by_seed.end() || ib == d.by_seed.end()) return;
  for (const auto& [seed, oa] : ia->second) {
    const auto ob = ib->second.find(seed);
    if (!oa.done || ob == ib->second.end() || !ob->second.done) continue;
    const size_t n = std::min(oa.rollouts.size(), ob->second.rollouts.size());
    xa->insert(xa->end(), oa.rollouts.begin(), oa.rollouts.begin() + n);
    xb->insert(xb->end(), ob->second.rollouts.begin(), ob->second.rollouts.begin() + n);
  }
}

std::vector<Claim> Claims(const Data& d, const std::string& table) {
  std::vector<std::pair<std::string, std::string>> pairs;
  const auto has = [&](const std::string& v) {
    return std::find(d.variants.begin(), d.variants.end(), v) != d.variants.end();
  };
  if (has("ours") && has("target_only")) pairs.push_back({"ours", "target_only"});
  if (has("ours") && has("scratch")) pairs.push_back({"ours", "scratch"});
  if (has("scratch") && has("target_only")) pairs.push_back({"scratch", "target_only"});
  for (const std::string& v : d.variants)
    if (v != "ours" && v != "scratch" && v != "target_only" && has("ours")) pairs.push_back({v, "ours"});
  std::vector<Claim> out;
  for (const std::string& learner : d.learners)
    for (int n : d.demos)
      for (const auto& [a, b] : pairs) {
        std::vector<std::string> scopes = d.tasks;
        scopes.push_back("all");
        for (const std::string& task : scopes) {
          std::vector<double> xa, xb;
          double pa = 0, pb = 0, sa, sb;
          bool known = true;
          for (const std::string& t : d.tasks) {
            if (task != "all" && t != task) continue;
            Pairs(d, {learner, a, n, t}, {learner, b, n, t}, &xa, &xb);
            double ma, mb;
            if (PaperEntry(table, {learner, a, n, t}, &ma, &sa) && PaperEntry(table, {learner, b, n, t}, &mb, &sb))
              pa += ma, pb += mb;
            else
              known = false;
          }
          const int tasks = task == "all" ? static_cast<int>(d.tasks.size()) : 1;
          Claim c;
          c.learner = learner, c.what = a + " − " + b, c.demos = n, c.task = task;
          c.pairs = static_cast<int>(xa.size());
          c.paper_known = known;
          c.paper = known ? (pa - pb) / tasks : 0;
          if (c.pairs > 0) {
            const Interval i = PairedBootstrap(xa, xb);
            c.ours = 100 * i.mean, c.lo = 100 * i.lo, c.hi = 100 * i.hi;
            c.verdict = known ? Verdict(c.paper, {c.ours, c.lo, c.hi}) : "no paper value";
            // Both arms all failures (or all successes): no rollout can tell them apart.
            const double ma = Mean(xa), mb = Mean(xb);
            if ((ma == 0 && mb == 0) || (ma == 1 && mb == 1))
              c.verdict = Str("inconclusive (both at ", ma == 0 ? 0 : 100, " %)");
          } else {
            c.verdict = "no finished pairs";
          }
          out.push_back(c);
        }
      }
  return out;
}

// What makes the run smaller than the paper's protocol (docs/protocol.md), in words, or "" when
// nothing does: fewer than 3 seeds, fewer rollouts than the table's (20 trials on Table II's robot
// replicas, 50 elsewhere), or a learner trained for fewer steps than its defaults. A run below
// protocol shows that the chain works, not what the methods are worth, and says so.
std::string BelowProtocol(const Data& d, const std::string& table) {
  if (table.empty()) return "";
  std::vector<std::string> short_of;
  size_t seeds = 0;
  for (const auto& [key, per_seed] : d.by_seed) seeds = std::max(seeds, per_seed.size());
  if (seeds < 3) short_of.push_back(Str(seeds, seeds == 1 ? " seed" : " seeds", " of 3"));
  const int rollouts = d.index.value("rollouts", 0), protocol = table == "2" ? 20 : 50;
  if (rollouts < protocol) short_of.push_back(Str(rollouts, " rollouts of ", protocol));
  for (const auto& [learner, steps] : d.fewest_steps) {
    const auto l = learners::MakeLearner(learner);
    for (const auto& k : l->config().keys())
      if (k.name == "steps" && steps < std::stoll(k.get()))
        short_of.push_back(Str(learner, " trained ", steps, " steps of its default ", k.get()));
  }
  std::string out;
  for (const std::string& s : short_of) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string VariantName(const std::string& v) {
  static const std::map<std::string, std::string> names = {{"target_only", "Target-Only"},
                                                           {"scratch", "Scratch"},
                                                           {"ours", "Ours"},
                                                           {"k1", "K = 1 (unimodal)"},
                                                           {"no_contact", "w/o contact point"},
                                                           {"no_subgoal", "w/o sub-goal state"},
                                                           {"no_pretrain", "w/o pre-training"}};
  const auto it = names.find(v);
  return it == names.end() ? v : it->second;
}

struct Tables {
  std::string md, csv, html;
};

Tables MakeTables(const Data& d, const std::string& table) {
  Tables t;
  t.csv = "learner,variant,demos,task,seeds,mean,std,paper_mean,paper_std\n";
  for (const std::string& learner : d.learners)
    for (int n : d.demos) {
      std::string head = "| " + learner + ", " + std::to_string(n) + " demos |", rule = "|---|";
      std::string hhead = "<tr><th>" + learner + ", " + std::to_string(n) + " demos</th>";
      for (const std::string& task : d.tasks)
        head += " " + task + " |", rule += "---|", hhead += "<th>" + task + "</th>";
      head += " avg |";
      rule += "---|";
      hhead += "<th>avg</th></tr>";
      t.md += head + "\n" + rule + "\n";
      t.html += "<table>\n" + hhead + "\n";
      for (const std::string& v : d.variants) {
        std::string row = "| " + VariantName(v) + " |", hrow = "<tr><td>" + VariantName(v) + "</td>";
        std::vector<double> ours_avg, paper_avg;
        for (const std::string& task : d.tasks) {
          const Key k{learner, v, n, task};
          const std::vector<double> rates = SeedRates(d, k);
          double pm = 0, ps = 0;
          const bool paper = PaperEntry(table, k, &pm, &ps);
          const std::string p = paper ? " [paper " + Fixed(pm) + (ps >= 0 ? " ± " + Fixed(ps) : "") + "]" : "";
          row += " " + MeanStd(rates) + p + " |";
          hrow += "<td>" + MeanStd(rates) +
                  (paper ? "<br><small>paper " + Fixed(pm) + (ps >= 0 ? " ± " + Fixed(ps) : "") + "</small>" : "") +
                  "</td>";
          if (!rates.empty()) ours_avg.push_back(Mean(rates));
          if (paper) paper_avg.push_back(pm);
          t.csv += Str(learner, ",", v, ",", n, ",", task, ",", rates.size(), ",",
                       rates.empty() ? "" : Fixed(Mean(rates), 2), ",", rates.empty() ? "" : Fixed(Std(rates), 2), ",",
                       paper ? Fixed(pm, 1) : "", ",", paper && ps >= 0 ? Fixed(ps, 1) : "", "\n");
        }
        const bool full = ours_avg.size() == d.tasks.size(), pfull = paper_avg.size() == d.tasks.size();
        const std::string avg =
            (full ? Fixed(Mean(ours_avg)) : "–") + (pfull ? " [paper " + Fixed(Mean(paper_avg)) + "]" : "");
        t.md += row + " " + avg + " |\n";
        t.html += hrow + "<td>" + avg + "</td></tr>\n";
      }
      t.md += "\n";
      t.html += "</table>\n";
    }
  return t;
}

// How the rollouts ended, pooled over an entry's seeds, in % of its rollouts (tasks/rollout.h's
// outcomes): success, held the task's object without finishing, held another object, grasped
// nothing. It tells a policy that does not find the object from one that cannot place it.
std::string EndingsMarkdown(const Data& d, std::string* html) {
  std::string md, rows_html;
  for (const auto& [k, seeds] : d.by_seed) {
    std::map<std::string, int> sum;
    int total = 0;
    for (const auto& [seed, o] : seeds)
      for (const auto& [ending, n] : o.endings) sum[ending] += n, total += n;
    if (total == 0) continue;
    std::string row = Str("| ", k.learner, " | ", k.demos, " | ", VariantName(k.variant), " | ", k.task, " |");
    std::string hrow = Str("<tr><td>", k.learner, "</td><td>", k.demos, "</td><td>", VariantName(k.variant),
                           "</td><td>", k.task, "</td>");
    for (const tasks::Outcome e : tasks::kOutcomes) {
      const std::string cell = Fixed(100.0 * sum[tasks::OutcomeName(e)] / total);
      row += " " + cell + " |";
      hrow += "<td>" + cell + "</td>";
    }
    md += row + " " + std::to_string(total) + " |\n";
    rows_html += hrow + "<td>" + std::to_string(total) + "</td></tr>\n";
  }
  if (md.empty()) return "";
  *html =
      "<table>\n<tr><th>learner</th><th>demos</th><th>method</th><th>task</th><th>success</th><th>held the "
      "object</th><th>held another</th><th>grasped nothing</th><th>rollouts</th></tr>\n" +
      rows_html + "</table>\n";
  return "| learner | demos | method | task | success | held the object, not placed | held another object | grasped "
         "nothing | rollouts |\n|---|---|---|---|---|---|---|---|---|\n" +
         md;
}

std::string ClaimsMarkdown(const std::vector<Claim>& claims, std::string* html) {
  std::string md =
      "| learner | demos | difference | task | ours (points, 95 % CI) | paper | pairs | verdict |\n"
      "|---|---|---|---|---|---|---|---|\n";
  *html =
      "<table>\n<tr><th>learner</th><th>demos</th><th>difference</th><th>task</th><th>ours (points, 95 % CI)</th>"
      "<th>paper</th><th>pairs</th><th>verdict</th></tr>\n";
  for (const Claim& c : claims) {
    const std::string ours = c.pairs ? Fixed(c.ours) + " [" + Fixed(c.lo) + ", " + Fixed(c.hi) + "]" : "–";
    const std::string paper = c.paper_known ? Fixed(c.paper) : "–";
    md += Str("| ", c.learner, " | ", c.demos, " | ", c.what, " | ", c.task, " | ", ours, " | ", paper, " | ", c.pairs,
              " | ", c.verdict, " |\n");
    *html += Str("<tr><td>", c.learner, "</td><td>", c.demos, "</td><td>", c.what, "</td><td>", c.task, "</td><td>",
                 ours, "</td><td>", paper, "</td><td>", c.pairs, "</td><td class=\"",
                 c.verdict == "reproduced" ? "ok" : "no", "\">", c.verdict, "</td></tr>\n");
  }
  *html += "</table>\n";
  return md;
}

std::string Escape(const std::string& s) {
  std::string out;
  for (char ch : s) out += ch == '<' ? "&lt;" : ch == '>' ? "&gt;" : ch == '&' ? "&amp;" : std::string(1, ch);
  return out;
}

std::vector<Bar> SuccessBars(const Data& d, const std::string& table) {
  std::vector<Bar> bars;
  for (const std::string& learner : d.learners)
    for (int n : d.demos)
      for (const std::string& task : d.tasks)
        for (const std::string& v : d.variants) {
          const std::vector<double> r = SeedRates(d, {learner, v, n, task});
          Bar b{task + (d.demos.size() > 1 ? " n" + std::to_string(n) : ""), VariantName(v), r.empty() ? 0 : Mean(r),
                Std(r), -1};
          double pm, ps;
          if (PaperEntry(table, {learner, v, n, task}, &pm, &ps)) b.paper = pm;
          bars.push_back(b);
        }
  return bars;
}

// Training loss per variant (mean over its cells) against step, from the train stages' logs.
std::vector<Curve> LossCurves(const Data& d, const std::string& store) {
  std::map<std::string, std::map<int64_t, std::pair<double, int>>> sums;
  for (const auto& [k, seeds] : d.by_seed)
    for (const auto& [seed, o] : seeds) {
      if (!o.done) continue;
      std::ifstream in(fs::path(store) / d.name / "cells" / o.cell["path"].get<std::string>() / "train" /
                       "train.jsonl");
      for (std::string line; std::getline(in, line);) {
        const json j = json::parse(line, nullptr, false);
        if (!j.is_object() || !j.contains("step") || !j.contains("loss")) continue;
        auto& [s, c] = sums[VariantName(k.variant)][j["step"].get<int64_t>()];
        s += j["loss"].get<double>();
        ++c;
      }
    }
  std::vector<Curve> curves;
  for (const auto& [name, points] : sums) {
    Curve c{name, {}};
    for (const auto& [step, sc] : points) c.points.push_back({static_cast<double>(step), sc.first / sc.second});
    curves.push_back(c);
  }
  return curves;
}

constexpr const char* kClosesNote =
    "Where the hand is at the first close command against where the task's object stood at the first step, "
    "per horizontal axis: the least-squares slope, Pearson's r with its 95 % bootstrap interval, and the spread "
    "of the difference. A policy that reads the scene closes where the object is (slope ≈ 1, r ≈ 1, as the "
    "scripted demos); one that replays the demos' average path closes at one place (slope ≈ 0). The turn: the "
    "hand's turn about the vertical against the turn the object's yaw asked for (– where the object's yaw "
    "does not vary; a round object, which a gripper takes at any turn, asks for none, and its row reads as "
    "noise).\n\n";

// The demos file a cell trained on, from its train stage's key (one `demos=HASH` line: "" for a
// multitask training, which draws on several).
std::string TrainedOn(const std::string& store, const json& cell) {
  if (!cell.contains("train_stage") || !cell["train_stage"].is_string()) return "";
  const std::string path = registry::StageDir(store, "train", cell["train_stage"].get<std::string>()) + "/result.json";
  std::ifstream in(path);
  const json r = in ? json::parse(in, nullptr, false) : json();
  if (!r.is_object() || !r.contains("key") || !r["key"].is_string()) return "";
  std::string hash;
  for (const std::string& line : Split(r["key"].get<std::string>(), '\n'))
    if (line.rfind("demos=", 0) == 0) {
      if (!hash.empty()) return "";
      hash = line.substr(6);
    }
  const std::string demos = registry::StageDir(store, "demos", hash) + "/demos.h5";
  return !hash.empty() && fs::exists(demos) ? demos : "";
}

// Per entry its rollouts' first closes (seeds pooled), each task and demo count led by the demos
// it trained on.
std::vector<CloseEntry> CloseEntries(const Data& d, const std::string& store) {
  std::map<std::pair<std::string, int>, std::vector<CloseEntry>> by_task;  // (task, demos) → rows
  std::set<std::string> demos_shown;
  for (const auto& [k, seeds] : d.by_seed) {
    CloseEntry e{k.learner, VariantName(k.variant), k.task, k.demos, {}};
    std::string trained_on;
    for (const auto& [seed, o] : seeds) {
      if (!o.done || o.closes.empty()) continue;
      e.events.insert(e.events.end(), o.closes.begin(), o.closes.end());
      if (trained_on.empty()) trained_on = TrainedOn(store, o.cell);
    }
    if (e.events.empty()) continue;
    auto& rows = by_task[{k.task, k.demos}];
    if (!trained_on.empty() && demos_shown.insert(Str(trained_on, "#", k.demos)).second) {
      int object = -1;
      for (const auto& ev : e.events)
        if (ev) object = ev->object_index;
      rows.insert(rows.begin(), CloseEntry{"–", "", k.task, k.demos, DemoCloses(trained_on, k.demos, object)});
    }
    rows.push_back(std::move(e));
  }
  std::vector<CloseEntry> out;
  for (auto& [task, rows] : by_task) out.insert(out.end(), rows.begin(), rows.end());
  return out;
}

// Table V: the analyze stage's numbers beside the paper's, as Markdown and HTML rows.
std::string AnalysisSection(const json& analysis, std::string* html) {
  if (!analysis.is_object() || !analysis.contains("result")) return "";
  const json& r = analysis["result"];
  const json& p = PaperValues()["table5"];
  const auto value = [](const json& v) {
    return v.is_null() ? std::string("–") : v.is_number_float() ? Fixed(v.get<double>(), 3) : v.dump();
  };
  std::string md =
      "## Table V (a): label quality\n\n| metric | our gameplay | paper: ours | paper: human video "
      "|\n|---|---|---|---|\n";
  *html =
      "<h2>Table V (a): label quality</h2>\n<table><tr><th>metric</th><th>our gameplay</th><th>paper: "
      "ours</th><th>paper: human video</th></tr>\n";
  for (const json& row : p["label_quality"]) {
    const std::string ours = value(r["gameplay"].value(row[1].get<std::string>(), json()));
    md += Str("| ", row[0].get<std::string>(), " | ", ours, " | ", value(row[2]), " | ", value(row[3]), " |\n");
    *html += Str("<tr><td>", row[0].get<std::string>(), "</td><td>", ours, "</td><td>", value(row[2]), "</td><td>",
                 value(row[3]), "</td></tr>\n");
  }
  md +=
      "\n## Table V (b): behavioural diversity\n\n| metric | our gameplay | our scripted demos | paper: ours | paper: "
      "LIBERO-Spatial | paper: LIBERO-Goal |\n|---|---|---|---|---|---|\n";
  *html +=
      "</table>\n<h2>Table V (b): behavioural diversity</h2>\n<table><tr><th>metric</th><th>our gameplay</th><th>our "
      "scripted demos</th><th>paper: ours</th><th>paper: LIBERO-Spatial</th><th>paper: LIBERO-Goal</th></tr>\n";
  const auto diversity = [&](const json& d, const std::string& key) {
    if (key == "unimodal_groups") return Str(d.value("unimodal_groups", 0), "/", d.value("groups", 0));
    return value(d.value(key, json()));
  };
  for (const json& row : p["diversity"]) {
    const std::string key = row[1], game = diversity(r["gameplay"]["diversity"], key),
                      demos = diversity(r["demos"]["diversity"], key);
    const auto paper = [&](int i) {
      return row[i].is_string() ? row[i].get<std::string>() : value(row[i]);
    };
    md += Str("| ", row[0].get<std::string>(), " | ", game, " | ", demos, " | ", paper(2), " | ", paper(3), " | ",
              paper(4), " |\n");
    *html += Str("<tr><td>", row[0].get<std::string>(), "</td><td>", game, "</td><td>", demos, "</td><td>", paper(2),
                 "</td><td>", paper(3), "</td><td>", paper(4), "</td></tr>\n");
  }
  *html += "</table>\n";
  return md + "\n";
}

// The prior stage's table (pipeline/prior_stage.h), as Markdown and as HTML.
std::string PriorSection(const json& prior, std::string* html) {
  if (!prior.is_object() || !prior.contains("result")) return "";
  const std::string md = "## The pre-trained prior\n\n" + pipeline::PriorMarkdown(prior["result"]);
  *html = "<h2>The pre-trained prior</h2>\n<pre>" + Escape(md.substr(md.find("\n\n") + 2)) + "</pre>\n";
  return md + "\n";
}

}  // namespace

Interval PairedBootstrap(const std::vector<double>& a, const std::vector<double>& b, int resamples, uint64_t seed) {
  G2P_CHECK(a.size() == b.size() && !a.empty(), a.size(), b.size());
  std::vector<double> d(a.size());
  for (size_t i = 0; i < a.size(); ++i) d[i] = a[i] - b[i];
  const Percentiles p = BootstrapPercentiles(
      static_cast<int64_t>(d.size()),
      [&](const std::vector<int64_t>& rows) -> std::optional<double> {
        double s = 0;
        for (const int64_t i : rows) s += d[i];
        return s / d.size();
      },
      resamples, seed);
  return {Mean(d), p.lo, p.hi};
}

std::string Verdict(double paper, const Interval& i) {
  if (std::abs(paper) < 3) {  // the paper claims no difference
    if (i.lo > 0 || i.hi < 0) return "not reproduced";
    return i.lo >= -10 && i.hi <= 10 ? "reproduced" : "inconclusive";
  }
  const double lo = paper > 0 ? i.lo : -i.hi, hi = paper > 0 ? i.hi : -i.lo;  // as if the claim were positive
  if (lo > 0) return "reproduced";
  if (hi < 0) return "not reproduced";
  // No sign either way, yet the paper's size lies beyond the interval: the claimed effect is
  // excluded, a smaller one is not.
  if (hi < std::abs(paper)) return "inconclusive (the paper's size excluded)";
  return "inconclusive";
}

Written WriteReport(const std::string& store, const std::string& experiment, const std::string& out_dir) {
  const Data d = Load(store, experiment);
  const std::string table = d.index.value("table", "");
  fs::create_directories(out_dir);
  const Tables t = MakeTables(d, table);
  std::string claims_html;
  std::vector<Claim> claims = Claims(d, table);
  const std::string below = BelowProtocol(d, table);
  if (!below.empty())
    for (Claim& c : claims) c.verdict += " (below protocol)";
  const std::string claims_md = claims.empty() ? "" : ClaimsMarkdown(claims, &claims_html);
  int done = 0;
  for (const auto& c : d.index["cells"]) done += c["status"] == "done";
  const std::string scale = below.empty() ? "" : " — below the paper's protocol: " + below;
  std::string title = "# " + experiment + (table.empty() ? "" : " (the paper's Table " + table + ")") + scale + "\n\n";
  // An experiment without a grid (Table V, the prior) has no cells to count.
  std::string meta = Str("config ", d.index.value("config_hash", ""), ", git ", d.index.value("git", ""),
                         d.index["cells"].empty() ? std::string()
                                                  : Str("; ", done, "/", d.index["cells"].size(),
                                                        " cells finished; success (%) mean ± std over seeds, ",
                                                        d.index.value("rollouts", 0), " rollouts per run"),
                         "\n\n");
  std::string failures_md, failures_html;
  for (const json& f : d.failures) {  // a pending cell (collected mid-run) has no error to show
    const std::string error = f.value("error", ""), line = f["path"].get<std::string>() + ": " +
                                                           f["status"].get<std::string>() +
                                                           (error.empty() ? "" : ": " + error);
    failures_md += "- " + line + "\n";
    failures_html += "<li>" + Escape(line) + "</li>\n";
  }
  std::string endings_html, closes_html;
  const std::string endings_md = EndingsMarkdown(d, &endings_html);
  const std::string closes_md = FirstCloseMarkdown(CloseEntries(d, store), &closes_html);
  std::string analysis_html, prior_html;
  const std::string analysis_md = AnalysisSection(d.index.value("analysis", json()), &analysis_html) +
                                  PriorSection(d.index.value("prior", json()), &prior_html);
  analysis_html += prior_html;
  Written w;
  w.markdown =
      title + meta + analysis_md + t.md +
      (claims.empty() ? "" : "## Claimed differences (paired bootstrap over seeds × rollouts)\n\n" + claims_md) +
      (endings_md.empty() ? "" : "\n## How the rollouts ended (% of rollouts, seeds pooled)\n\n" + endings_md) +
      (closes_md.empty()
           ? ""
           : "\n## Where the hand first closes (seeds pooled)\n\n" + std::string(kClosesNote) + closes_md) +
      (failures_md.empty() ? "" : "\n## Failed, skipped or pending cells\n\n" + failures_md);
  const std::string success_png = (fs::path(out_dir) / "success.png").string();
  const std::string curves_png = (fs::path(out_dir) / "curves.png").string();
  DrawBars(SuccessBars(d, table), "success (%) per task and method; markers: the paper", success_png);
  DrawCurves(LossCurves(d, store), "training loss (mean over cells)", curves_png);
  const std::string html =
      "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" + experiment +
      " report</title><style>"
      "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse;margin:1em 0}"
      "td,th{border:1px solid #bbb;padding:4px 8px;text-align:center}.ok{background:#d8f5d8}.no{background:#f8e0e0}"
      "</style></head><body>\n<h1>" +
      Escape(experiment) + (table.empty() ? "" : " (the paper's Table " + table + ")") + Escape(scale) + "</h1>\n<p>" +
      Escape(meta) + "</p>\n" + analysis_html + t.html +
      (claims.empty() ? "" : "<h2>Claimed differences</h2>\n" + claims_html) +
      (endings_html.empty() ? "" : "<h2>How the rollouts ended</h2>\n" + endings_html) +
      (closes_html.empty()
           ? ""
           : "<h2>Where the hand first closes</h2>\n<p>" + std::string(kClosesNote) + "</p>\n" + closes_html) +
      (failures_html.empty() ? "" : "<h2>Failed, skipped or pending cells</h2>\n<ul>\n" + failures_html + "</ul>\n") +
      "<h2>Success</h2>\n<img alt=\"success\" src=\"data:image/png;base64," + Base64File(success_png) + "\">\n" +
      "<h2>Learning curves</h2>\n<img alt=\"curves\" src=\"data:image/png;base64," + Base64File(curves_png) + "\">\n" +
      "</body></html>\n";
  w.html = (fs::path(out_dir) / "report.html").string();
  w.csv = (fs::path(out_dir) / "report.csv").string();
  WriteTextAtomically(w.html, html);
  WriteTextAtomically(w.csv, t.csv);
  WriteTextAtomically((fs::path(out_dir) / "report.md").string(), w.markdown);
  return w;
}

}  // namespace g2p::report
