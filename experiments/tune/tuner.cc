// The NLopt loop, the registry runs behind each evaluation, and the tune's records and report.
#include "experiments/tune/tuner.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <nlopt.hpp>
#include <set>
#include <sstream>

#include "core/io/atomic_file.h"
#include "core/io/output_lock.h"
#include "core/util/check.h"
#include "core/util/text.h"
#include "experiments/registry/experiment.h"
#include "experiments/registry/plan.h"
#include "experiments/registry/runner.h"
#include "experiments/report/charts.h"

namespace g2p::tune {
namespace {

namespace fs = std::filesystem;

std::string Number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

// ---- The objective: registry runs ----

struct Metric {
  std::string kind, field;
};

Metric ParseObjective(const std::string& objective) {
  if (objective == "success_rate") return {"eval", "success_rate"};
  const size_t dot = objective.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == objective.size())
    G2P_FAIL("--objective '", objective,
             "': expected success_rate or KIND.FIELD, a field of a stage kind's result (e.g. extract.interval_f1)");
  return {objective.substr(0, dot), objective.substr(dot + 1)};
}

// The metric's mean over the plan's stages of its kind, once they are all done.
double ReadMetric(const registry::Plan& plan, const std::string& store, const Metric& m, const std::string& what) {
  double sum = 0;
  int n = 0;
  for (const registry::Stage& s : plan.stages) {
    if (s.kind != m.kind) continue;
    const std::string path = registry::StageDir(store, s) + "/result.json";
    std::ifstream in(path);
    const auto j = nlohmann::json::parse(in, nullptr, false);
    if (!j.is_object() || !j.contains("result") || !j["result"].contains(m.field) || !j["result"][m.field].is_number())
      G2P_FAIL(path, ": no number '", m.field, "' in its result (", what,
               "; a stage made by an older g2p may lack a newer field: delete the stage to remake it)");
    sum += j["result"][m.field].get<double>();
    ++n;
  }
  if (n == 0) G2P_FAIL(what, ": the experiment has no ", m.kind, " stage, so no ", m.kind, ".", m.field);
  return sum / n;
}

// One evaluation: the experiment once per seed's settings, all in one registry run (so --jobs
// runs the seeds side by side); the metric per seed, in the order given.
std::vector<double> RunSeeds(const Base& base, const std::vector<std::vector<std::string>>& per_seed_sets,
                             const std::string& store, const Metric& m, int jobs) {
  std::vector<registry::Plan> plans;
  for (const std::vector<std::string>& sets : per_seed_sets)
    plans.push_back(registry::BuildPlan(registry::LoadExperiment(base.file, base.overlays, sets)));
  registry::RunOptions o;
  o.jobs = jobs;
  std::ostringstream quiet;  // the per-stage progress line of every evaluation would drown the tune's
  const registry::RunReport r = registry::RunPlan(registry::MergePlans(plans), store, o, quiet);
  if (r.failed > 0 || r.skipped > 0) {
    std::string error;
    for (const std::string& x : r.errors)
      if (!x.empty()) error = x;
    G2P_FAIL("an evaluation's registry run failed (", r.failed, " failed, ", r.skipped, " skipped): ", error);
  }
  std::vector<double> values;
  for (size_t i = 0; i < plans.size(); ++i) {
    std::string what;
    for (const std::string& s : per_seed_sets[i]) what += (what.empty() ? "" : " ") + s;
    values.push_back(ReadMetric(plans[i], store, m, what));
  }
  return values;
}

// ---- The tune's records ----

nlohmann::json Identity(const Base& base, const registry::Experiment& e, const TuneOptions& o) {
  nlohmann::json params = nlohmann::json::array();
  for (const Param& p : o.params)
    params.push_back({{"key", p.key},
                      {"scale", p.scale == Param::Scale::kLog       ? "log"
                                : p.scale == Param::Scale::kInteger ? "int"
                                                                    : "lin"},
                      {"lo", p.lo},
                      {"hi", p.hi}});
  // The experiment as declared (not its fully resolved text), so a key a newer g2p adds at its
  // default does not make it refuse to resume this tune; how it was declared (file, overlays,
  // --set) does not matter either, only the values that result.
  return {{"experiment", fs::absolute(base.file).string()},
          {"declared", e.declared},
          {"params", params},
          {"objective", o.objective},
          {"maximize", o.maximize},
          {"algorithm", o.algorithm},
          {"seeds", o.seeds},
          {"seed_key", o.seed_key}};
}

// Field by field, what differs between the identity a tune folder holds and this one's, for the
// refusal to name: "maximize: true there, false here"; declared keys by the lines one side lacks.
std::string IdentityDifferences(const nlohmann::json& there, const nlohmann::json& here) {
  std::vector<std::string> out;
  const auto shown = [](const nlohmann::json& j) {
    return j.is_null() ? std::string("(none)") : j.dump();
  };
  std::set<std::string> keys;
  for (const auto& [k, v] : there.items()) keys.insert(k);
  for (const auto& [k, v] : here.items()) keys.insert(k);
  for (const std::string& k : keys) {
    const nlohmann::json a = there.value(k, nlohmann::json()), b = here.value(k, nlohmann::json());
    if (a == b) continue;
    if (k == "declared" && a.is_array() && b.is_array()) {
      for (const auto& line : a)
        if (std::find(b.begin(), b.end(), line) == b.end()) out.push_back(line.get<std::string>() + " there only");
      for (const auto& line : b)
        if (std::find(a.begin(), a.end(), line) == a.end()) out.push_back(line.get<std::string>() + " here only");
    } else {
      out.push_back(k + ": " + shown(a) + " there, " + shown(b) + " here");
    }
  }
  std::string joined;
  for (const std::string& x : out) joined += (joined.empty() ? "" : "; ") + x;
  return joined;
}

std::string CacheKey(const std::vector<std::string>& values) {
  std::string k;
  for (const std::string& v : values) k += v + "\n";
  return k;
}

std::string FileText(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// A tune's evaluations (the text of its evaluations.jsonl) in the order they were made; a
// malformed line is an error naming it, but a last line without its newline (cut by a kill) is
// left out.
std::vector<Evaluation> ParseEvaluations(const std::string& text, const fs::path& file, size_t params) {
  std::vector<std::string> lines = Split(text, '\n');
  if (!text.empty() && text.back() != '\n') lines.pop_back();
  std::vector<Evaluation> out;
  for (size_t n = 0; n < lines.size(); ++n) {
    const auto j = nlohmann::json::parse(lines[n], nullptr, false);
    if (!j.is_object() || !j.contains("values") || !j["values"].is_array() || j["values"].size() != params ||
        !j.contains("per_seed") || !j["per_seed"].is_array() || !j.contains("objective") || !j["objective"].is_number())
      G2P_FAIL(file.string(), ":", n + 1, ": not an evaluation (expected {\"values\": [", params,
               " strings], \"per_seed\": [...], \"objective\": number})");
    Evaluation e;
    for (const auto& v : j["values"]) e.values.push_back(v.get<std::string>());
    for (const auto& v : j["per_seed"]) e.per_seed.push_back(v.get<double>());
    e.objective = j["objective"].get<double>();
    e.cached = true;
    out.push_back(e);
  }
  return out;
}

// The recorded evaluations by point, for the replay. A cut last line is dropped from the file
// first, so the next append starts a line of its own (that evaluation runs again).
std::map<std::string, Evaluation> LoadEvaluations(const fs::path& file, size_t params) {
  const std::string text = FileText(file);
  std::map<std::string, Evaluation> cache;
  for (const Evaluation& e : ParseEvaluations(text, file, params)) cache[CacheKey(e.values)] = e;
  if (!text.empty() && text.back() != '\n')
    WriteTextAtomically(file.string(), text.substr(0, text.find_last_of('\n') + 1));  // npos + 1 = 0
  return cache;
}

// Whether `a` beats `b` in the tune's direction.
bool Better(double a, double b, bool maximize) {
  return maximize ? a > b : a < b;
}

nlohmann::ordered_json EvaluationJson(const Evaluation& e) {
  return {{"values", e.values}, {"per_seed", e.per_seed}, {"objective", e.objective}};
}

// ---- The report ----

struct Spread {
  double mean = 0, sd = 0, lo = 0, hi = 0;  // lo, hi: Student's t 95 % interval of the mean
};

// Student's t quantile 0.975 for `df` degrees of freedom (a normal 1.96 beyond 30).
double T975(size_t df) {
  static const double t[] = {12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
                             2.201,  2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
                             2.080,  2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042};
  return df >= 1 && df <= 30 ? t[df - 1] : 1.96;
}

Spread SpreadOf(const std::vector<double>& v) {
  Spread s;
  for (double x : v) s.mean += x / v.size();
  for (double x : v) s.sd += v.size() > 1 ? (x - s.mean) * (x - s.mean) / (v.size() - 1) : 0;
  s.sd = std::sqrt(s.sd);
  const double half = v.size() > 1 ? T975(v.size() - 1) * s.sd / std::sqrt(static_cast<double>(v.size())) : 0;
  s.lo = s.mean - half;
  s.hi = s.mean + half;
  return s;
}

// best.ini: each key in its section, as an overlay.
std::string OverlayIni(const nlohmann::json& params, const std::vector<std::string>& values) {
  std::map<std::string, std::vector<std::string>> sections;
  for (size_t i = 0; i < values.size(); ++i) {
    const std::string key = params[i]["key"].get<std::string>();
    const size_t dot = key.find('.');
    sections[key.substr(0, dot)].push_back(key.substr(dot + 1) + " = " + values[i]);
  }
  std::string ini = "# The best point of a g2p tune: use it with g2p run EXPERIMENT.ini --overlay best.ini\n";
  for (const auto& [section, lines] : sections) {
    ini += "[" + section + "]\n";
    for (const std::string& l : lines) ini += l + "\n";
  }
  return ini;
}

}  // namespace

std::string Param::ValueAt(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  switch (scale) {
    case Scale::kLog:
      return Number(std::exp(std::log(lo) + u * (std::log(hi) - std::log(lo))));
    case Scale::kInteger:
      return Str(static_cast<long long>(std::llround(lo + u * (hi - lo))));
    case Scale::kLinear:
      break;
  }
  return Number(lo + u * (hi - lo));
}

Param ParseParam(const std::string& spec) {
  const size_t eq = spec.find('='), open = spec.find('['), comma = spec.find(',', open), close = spec.find(']');
  const auto fail = [&](const std::string& why) {
    G2P_FAIL("--param '", spec, "': ", why, " (expected KEY=lin[LO,HI], KEY=log[LO,HI] or KEY=int[LO,HI])");
  };
  if (eq == std::string::npos || eq == 0 || open == std::string::npos || comma == std::string::npos ||
      close == std::string::npos || close != spec.size() - 1 || !(eq < open && open < comma && comma < close))
    fail("malformed");
  Param p;
  p.key = spec.substr(0, eq);
  const std::string scale = spec.substr(eq + 1, open - eq - 1);
  if (scale == "lin")
    p.scale = Param::Scale::kLinear;
  else if (scale == "log")
    p.scale = Param::Scale::kLog;
  else if (scale == "int")
    p.scale = Param::Scale::kInteger;
  else
    fail("unknown scale '" + scale + "'");
  try {
    size_t used = 0;
    const std::string lo = spec.substr(open + 1, comma - open - 1), hi = spec.substr(comma + 1, close - comma - 1);
    p.lo = std::stod(lo, &used);
    if (used != lo.size()) fail("LO is not a number");
    p.hi = std::stod(hi, &used);
    if (used != hi.size()) fail("HI is not a number");
  } catch (const std::logic_error&) {
    fail("LO and HI must be numbers");
  }
  if (!(p.lo < p.hi)) fail("LO must be below HI");
  if (p.scale == Param::Scale::kLog && !(p.lo > 0)) fail("a log scale needs LO > 0");
  if (p.key.find('.') == std::string::npos) fail("KEY must be SECTION.NAME, as --set takes it");
  return p;
}

namespace {

// Each --param key is one the experiment takes, checked before anything runs: a bad key is the
// --param's, not a --set the user never wrote.
void CheckParamKeys(const Base& base, const std::vector<Param>& params) {
  for (const Param& p : params) {
    std::vector<std::string> sets = base.sets;
    sets.push_back(p.key + "=" + p.ValueAt(0));
    try {
      registry::LoadExperiment(base.file, base.overlays, sets);
    } catch (const Error& e) {
      std::string what = e.what();
      const std::string prefix = "--set " + sets.back() + ": ";
      if (what.rfind(prefix, 0) == 0) what = what.substr(prefix.size());
      G2P_FAIL("--param ", p.key, ": ", what);
    }
  }
}

nlopt::opt MakeOptimizer(const TuneOptions& o) {
  try {
    return nlopt::opt(o.algorithm.c_str(), static_cast<unsigned>(o.params.size()));
  } catch (const std::exception&) {
    G2P_FAIL("--algo '", o.algorithm, "': not an NLopt algorithm (e.g. LN_BOBYQA, LN_COBYLA, LN_NELDERMEAD, ",
             "GN_DIRECT_L, GN_CRS2_LM)");
  }
}

// The tune's folder holds this tune or none: its identity is written once, and a folder holding
// another tune's evaluations is refused (one that evaluated nothing, a typo'd objective, is replaced).
void ClaimTuneFolder(const fs::path& dir, const nlohmann::json& identity) {
  const fs::path id_file = dir / "tune.json";
  const bool evaluated = fs::exists(dir / "evaluations.jsonl") && fs::file_size(dir / "evaluations.jsonl") > 0;
  if (fs::exists(id_file) && evaluated) {
    std::ifstream in(id_file);
    const auto old = nlohmann::json::parse(in, nullptr, false);
    if (old != identity)
      G2P_FAIL(id_file.string(), ": holds another tune (", IdentityDifferences(old, identity),
               "); name this one with --name or remove ", dir.string());
  } else {
    WriteTextAtomically(id_file.string(), identity.dump(2) + "\n");
  }
}

// The --set lists of one point's runs, a seed each.
std::vector<std::vector<std::string>> SeedSets(const Base& base, const TuneOptions& o,
                                               const std::vector<std::string>& values) {
  std::vector<std::vector<std::string>> per_seed_sets;
  for (const std::string& seed : o.seeds) {
    std::vector<std::string> sets = base.sets;
    for (size_t i = 0; i < o.params.size(); ++i) sets.push_back(o.params[i].key + "=" + values[i]);
    sets.push_back(o.seed_key + "=" + seed);
    per_seed_sets.push_back(std::move(sets));
  }
  return per_seed_sets;
}

// NLopt over the unit cube from its centre, budget and tolerance from the options; an objective's
// exception comes out as itself (NLopt swallows it for a message-less one of its own).
nlopt::result Optimise(nlopt::opt& opt, const std::function<double(const std::vector<double>&)>& objective,
                       const TuneOptions& o) {
  const size_t d = o.params.size();
  opt.set_lower_bounds(std::vector<double>(d, 0.0));
  opt.set_upper_bounds(std::vector<double>(d, 1.0));
  opt.set_maxeval(o.budget);
  opt.set_xtol_abs(o.xtol);
  nlopt::srand(0);  // the stochastic algorithms too replay the same points
  struct Call {
    const std::function<double(const std::vector<double>&)>* f;
    std::exception_ptr failure;
  } call{&objective, nullptr};
  const auto trampoline = [](unsigned n, const double* x, double*, void* data) {
    auto& c = *static_cast<Call*>(data);
    try {
      return (*c.f)(std::vector<double>(x, x + n));
    } catch (...) {
      c.failure = std::current_exception();
      throw nlopt::forced_stop();
    }
  };
  void* data = &call;
  if (o.maximize)
    opt.set_max_objective(trampoline, data);
  else
    opt.set_min_objective(trampoline, data);
  opt.set_initial_step(std::vector<double>(d, 0.25));  // local algorithms' first moves; global ones ignore it
  std::vector<double> x(d, 0.5);
  double best = 0;
  try {
    return opt.optimize(x, best);
  } catch (const nlopt::roundoff_limited&) {
    return nlopt::ROUNDOFF_LIMITED;
  } catch (...) {
    if (call.failure) std::rethrow_exception(call.failure);
    throw;
  }
}

std::string StoppedBy(nlopt::result r) {
  return r == nlopt::MAXEVAL_REACHED    ? "the budget"
         : r == nlopt::XTOL_REACHED     ? "NLopt's x tolerance"
         : r == nlopt::FTOL_REACHED     ? "NLopt's f tolerance"
         : r == nlopt::ROUNDOFF_LIMITED ? "round-off"
                                        : Str("NLopt result ", static_cast<int>(r));
}

}  // namespace

TuneResult Tune(const Base& base, const std::string& store, const TuneOptions& o, std::ostream& progress) {
  if (o.params.empty()) G2P_FAIL("g2p tune: no --param to tune");
  if (o.seeds.empty()) G2P_FAIL("g2p tune: no --seeds");
  if (o.budget < 1) G2P_FAIL("g2p tune: --budget must be at least 1");
  const Metric metric = ParseObjective(o.objective);
  nlopt::opt opt = MakeOptimizer(o);
  const registry::Experiment e0 = registry::LoadExperiment(base.file, base.overlays, base.sets);
  CheckParamKeys(base, o.params);
  TuneResult result;
  const fs::path dir = fs::path(store) / "tunes" / (o.name.empty() ? e0.name : o.name);
  result.dir = dir.string();
  fs::create_directories(dir);
  const OutputLock lock = OutputLock::Folder(dir.string());
  ClaimTuneFolder(dir, Identity(base, e0, o));
  // Each new evaluation is appended once done; a resumed tune replays NLopt through them.
  std::map<std::string, Evaluation> cache = LoadEvaluations(dir / "evaluations.jsonl", o.params.size());
  std::ofstream journal(dir / "evaluations.jsonl", std::ios::app);

  const std::function<double(const std::vector<double>&)> objective = [&](const std::vector<double>& u) -> double {
    Evaluation ev;
    for (size_t i = 0; i < o.params.size(); ++i) ev.values.push_back(o.params[i].ValueAt(u[i]));
    const auto hit = cache.find(CacheKey(ev.values));
    if (hit != cache.end()) {
      ev = hit->second;
    } else {
      ev.per_seed = RunSeeds(base, SeedSets(base, o, ev.values), store, metric, o.jobs);
      ev.objective = SpreadOf(ev.per_seed).mean;
      journal << EvaluationJson(ev).dump() << "\n" << std::flush;
      Evaluation& again = cache[CacheKey(ev.values)] = ev;
      again.cached = true;  // what a repeat within this tune finds
    }
    result.evaluations.push_back(ev);
    const int i = static_cast<int>(result.evaluations.size()) - 1;
    if (result.best < 0 || Better(ev.objective, result.evaluations[result.best].objective, o.maximize)) result.best = i;
    std::string point;
    for (size_t k = 0; k < o.params.size(); ++k) point += " " + o.params[k].key + "=" + ev.values[k];
    progress << "tune: " << i + 1 << "/" << o.budget << point << "  " << o.objective << " " << Number(ev.objective)
             << (ev.cached ? " (cached)" : "") << "  best " << Number(result.evaluations[result.best].objective) << "\n"
             << std::flush;
    return ev.objective;
  };
  const nlopt::result r = Optimise(opt, objective, o);
  journal.close();
  result.stopped = StoppedBy(r);
  nlohmann::json status = {{"evaluations", result.evaluations.size()}, {"stopped", result.stopped}};
  WriteTextAtomically((dir / "status.json").string(), status.dump(2) + "\n");
  WriteTuneReport(dir.string());
  return result;
}

std::string WriteTuneReport(const std::string& dir_text) {
  const fs::path dir(dir_text);
  std::ifstream id_in(dir / "tune.json");
  const auto id = nlohmann::json::parse(id_in, nullptr, false);
  if (!id.is_object() || !id.contains("params") || !id["params"].is_array())
    G2P_FAIL((dir / "tune.json").string(), ": not a tune record (expected {params: [...], objective, ...})");
  const size_t d = id["params"].size();
  const std::vector<Evaluation> evs =
      ParseEvaluations(FileText(dir / "evaluations.jsonl"), dir / "evaluations.jsonl", d);
  const bool maximize = id.value("maximize", false);
  const std::string objective = id.value("objective", "objective");
  std::ostringstream md;
  md << "# tune " << dir.filename().string() << "\n\n"
     << (maximize ? "maximise " : "minimise ") << objective << " of " << id.value("experiment", "") << " with "
     << id.value("algorithm", "") << ", mean over seeds " << id["seeds"].dump() << " (" << id.value("seed_key", "")
     << ")\n\n| # |";
  for (const auto& p : id["params"]) md << " " << p["key"].get<std::string>() << " |";
  md << " " << objective << " (mean ± sd over seeds) | per seed | best so far |\n|---|";
  for (size_t i = 0; i < d; ++i) md << "---|";
  md << "---|---|---|\n";
  int best = -1;
  report::Curve each{"each evaluation", {}}, so_far{"best so far", {}};
  for (size_t i = 0; i < evs.size(); ++i) {
    if (best < 0 || Better(evs[i].objective, evs[best].objective, maximize)) best = static_cast<int>(i);
    const Spread s = SpreadOf(evs[i].per_seed);
    md << "| " << i + 1 << " |";
    for (const std::string& v : evs[i].values) md << " " << v << " |";
    md << " " << Number(s.mean) << " ± " << Number(s.sd) << " |";
    for (size_t k = 0; k < evs[i].per_seed.size(); ++k) md << (k ? ", " : " ") << Number(evs[i].per_seed[k]);
    md << " | " << Number(evs[best].objective) << " |\n";
    each.points.push_back({static_cast<double>(i + 1), evs[i].objective});
    so_far.points.push_back({static_cast<double>(i + 1), evs[best].objective});
  }
  const auto point = [&](const char* what, size_t e) {
    const Spread s = SpreadOf(evs[e].per_seed);
    md << what << ": evaluation " << e + 1 << ",";
    for (size_t i = 0; i < d; ++i) md << " " << id["params"][i]["key"].get<std::string>() << " = " << evs[e].values[i];
    md << "; " << objective << " " << Number(s.mean) << " [" << Number(s.lo) << ", " << Number(s.hi)
       << "] (Student's t 95 % interval of the mean over " << evs[e].per_seed.size() << " seeds)\n";
  };
  if (best >= 0) {
    md << "\n";
    point("best", best);
    if (best > 0) {  // against where NLopt started (the box's centre), paired by seed
      point("start", 0);
      std::vector<double> diff;
      for (size_t k = 0; k < evs[best].per_seed.size() && k < evs[0].per_seed.size(); ++k)
        diff.push_back(evs[best].per_seed[k] - evs[0].per_seed[k]);
      const Spread s = SpreadOf(diff);
      md << "best − start, paired by seed: " << Number(s.mean) << " [" << Number(s.lo) << ", " << Number(s.hi) << "]\n";
    }
    md << "overlay: " << (dir / "best.ini").string() << "\n";
    WriteTextAtomically((dir / "best.ini").string(), OverlayIni(id["params"], evs[best].values));
    report::DrawCurves({each, so_far}, objective + " per evaluation", (dir / "trajectory.png").string());
  }
  WriteTextAtomically((dir / "report.md").string(), md.str());
  return md.str();
}

}  // namespace g2p::tune
