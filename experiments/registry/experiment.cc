// Experiment files: Boost.Program_options parses them; ConfigSchema types and validates values.
#include "experiments/registry/experiment.h"

#include <algorithm>
#include <boost/program_options.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>

#include "core/util/check.h"
#include "core/util/registry.h"
#include "learners/affordance/pretrain.h"
#include "learners/policy/learner.h"
#include "sim_bullet/tasks/task.h"

#ifndef G2P_SOURCE_DIR
#define G2P_SOURCE_DIR "."
#endif

namespace g2p::registry {
namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

const std::vector<std::string> kMethods = {"target_only", "scratch", "ours"};

// "; did you mean 'x'?" or "".
std::string Suggest(const std::string& word, const std::vector<std::string>& candidates) {
  const std::string guess = DidYouMean(word, candidates);
  return guess.empty() ? "" : "; did you mean '" + guess + "'?";
}

// The heads of method `ours` read the game features' backbone, so every learner observes through
// it: pretrain.backbone becomes the learners' `backbone` unless a section sets it, and a section
// that sets another one is refused.
void UseBackboneEverywhere(Experiment& e, const std::string& where) {
  const std::string& spec = e.play.backbone;
  if (spec == "embedded") return;  // the learners' default too
  for (const auto& [section, keys] : e.learner_keys) {
    const auto it = keys.find("backbone");
    if (it != keys.end() && it->second.value != spec)
      G2P_FAIL(it->second.where, ": ", section, ".backbone = ", it->second.value,
               " differs from pretrain.backbone = ", spec, " (", where,
               "); the pre-trained heads read that backbone's features");
  }
  auto& all = e.learner_keys["learner"];
  if (!all.count("backbone")) all["backbone"] = {spec, where};
}

// The fields of [experiment], [pretrain] and [demos], registered by their INI names.
struct Fields {
  std::string name, tasks = "bottle_on_cabinet, cheese_in_bowl, bowl_on_plate", learners = "act",
                    methods = "target_only, scratch, ours", demos = "5", seeds = "0", ablations, table;
  int rollouts = 50, rollout_batch = 1;
  uint64_t eval_seed = 1000;
  bool analyze = false, multitask = false, labels = false, prior = false;
  PlayFeatureSettings play;
  affordance::PretrainOptions pretrain;
  int demos_num = 0;
  uint64_t demos_seed = 0;
  std::string variation, demos_operator = "consistent";
  GraspConfig grasp;
  std::string grasp_thresholds = "bimodal";
  ProbeSettings probe;
  ConfigSchema schema{"experiment"};
  ConfigSchema pretrain_schema = affordance::PretrainSchema(pretrain);

  Fields() {
    pretrain.steps = 500;
    pretrain.batch = 32;
    pretrain_schema = affordance::PretrainSchema(pretrain);
    ConfigSchema& s = schema;
    s.Add("experiment.name", &name, "the experiment's name (default: the file's stem); runs/NAME holds its results");
    s.Add("experiment.tasks", &tasks, "task replicas, comma-separated (g2p eval --help lists them)");
    s.Add("experiment.learners", &learners, "registered learners, comma-separated (g2p learners)");
    s.Add("experiment.methods", &methods, "target_only, scratch, ours (comma-separated)");
    s.Add("experiment.demos", &demos, "numbers of demos, comma-separated (the first N of one demos file per task)");
    s.Add("experiment.seeds", &seeds, "training seeds, comma-separated");
    s.Add("experiment.rollouts", &rollouts, "evaluation rollouts per run");
    s.Add("experiment.rollout_batch", &rollout_batch,
          "a learned policy's rollouts in lockstep, this many worlds at a time, acting in one batched model call "
          "(Diffusion Policy samples the due sequences together; results within rounding of 1, one at a time)");
    s.Add("experiment.eval_seed", &eval_seed,
          "rollout i runs task-instance seed eval_seed + i (the same for every run)");
    s.Add("experiment.ablations", &ablations, "ablation overlays (ablations/NAME.ini) laid over method ours");
    s.Add("experiment.table", &table, "the paper's table the report compares with: 2, 3, 4, 5 (empty: none)");
    s.Add("experiment.multitask", &multitask,
          "train one model per learner, method, demos count and seed on every task's demos at once (each demo "
          "with its task's instruction) and evaluate it on each task");
    s.Add("experiment.labels", &labels,
          "extract the play's grasp labels and score them against the recordings' truth (the extract stage "
          "alone: its interval precision, recall and F1; a tune's objective, extract.interval_f1)");
    s.Add("experiment.analyze", &analyze,
          "run the data-level analysis (Table V) on the play recordings and each task's demos");
    s.Add("experiment.prior", &prior,
          "evaluate the pre-trained prior: heads pre-trained with and without domain randomisation beside random "
          "initialisation, the image centre and the object centroid, on held-out game episodes and each task's "
          "demo frames (contact PCK, sub-goal error, overlay pictures)");
    s.Add("pretrain.players", &play.players, "simulated players (one recording each)");
    s.Add("pretrain.minutes", &play.minutes, "minutes of play per player");
    s.Add("pretrain.stride", &play.stride, "every stride-th labelled frame becomes a training sample");
    s.Add("pretrain.dr", &play.dr, "domain-randomised copies per frame, besides the plain one");
    s.Add("pretrain.dr_hide_hands", &play.dr_hide_hands,
          "fraction of the domain-randomised copies rendered without the hands (an embodiment augmentation "
          "beyond the paper; 0: off)");
    s.Add("pretrain.backbone", &play.backbone,
          "frozen backbone of the game features (embedded, learned, learned:FILE, onnx:…); the learners' "
          "observations use the same one, since the pre-trained heads read its features");
    for (const auto& k : pretrain_schema.keys()) {
      ConfigSchema::Key copy = k;
      copy.name = "pretrain." + k.name;
      keys_from_pretrain.push_back(copy);
    }
    s.Add("demos.num", &demos_num, "scripted demos per task file (0: the largest of experiment.demos)");
    s.Add("demos.seed", &demos_seed, "first task-instance seed of the scripted demos");
    s.Add("demos.operator", &demos_operator,
          "the scripted demonstrator: consistent (one operator's habits) or diverse (every free choice drawn anew)");
    s.Add("experiment.variation", &variation,
          "scene profile of the demos and evaluations: libero, wide, lab or lab_narrow (docs/tasks.md; empty: "
          "each task's default, libero for the LIBERO-Goal replicas, lab for the primitives)");
    s.Add("extract.thresholds", &grasp_thresholds,
          "curl thresholds: bimodal (fractions of the way between the open and closed modes) or percentile (of "
          "the recording's curl, the paper's literal rule)");
    s.Add("extract.low_percentile", &grasp.low_percentile, "release threshold, in percent (see extract.thresholds)");
    s.Add("extract.high_percentile", &grasp.high_percentile, "closure threshold, in percent (see extract.thresholds)");
    s.Add("extract.min_frames", &grasp.min_frames, "closures shorter than this many frames are jitter");
    s.Add("extract.require_game_grasp", &grasp.require_game_grasp,
          "keep a closure only when the game logged a grasp by that hand during it");
    s.Add("probe.function", &probe.function,
          "a closed-form objective instead of a grid, for checking sweeps and tunes end to end: quadratic "
          "(value = (x − 0.3)² + (log10 y + 2)², least at x = 0.3, y = 0.01); empty: none");
    s.Add("probe.x", &probe.x, "the probe's first argument");
    s.Add("probe.y", &probe.y, "the probe's second argument (positive)");
  }
  std::vector<ConfigSchema::Key> keys_from_pretrain;
};

// Every learner key once, with the learners that have it, for [learner] and [NAME] sections.
std::map<std::string, ConfigSchema::Key> LearnerKeyTable(std::map<std::string, std::set<std::string>>* owners) {
  std::map<std::string, ConfigSchema::Key> all;
  for (const std::string& name : learners::Learners().Names()) {
    const auto learner = learners::MakeLearner(name);
    for (const auto& k : learner->config().keys()) {
      all.emplace(k.name, k);
      (*owners)[k.name].insert(name);
    }
  }
  return all;
}

struct KeyTable {
  Fields fields;
  std::map<std::string, std::set<std::string>> owners;  // learner key → learners having it
  std::map<std::string, ConfigSchema::Key> learner_keys = LearnerKeyTable(&owners);
  po::options_description desc{"experiment keys"};
  std::vector<std::string> names;

  KeyTable() {
    auto add = [&](const std::string& name, const std::string& help) {
      desc.add_options()(name.c_str(), po::value<std::string>(), help.c_str());
      names.push_back(name);
    };
    for (const auto& k : fields.schema.keys()) add(k.name, k.help);
    for (const auto& k : fields.keys_from_pretrain) add(k.name, k.help);
    for (const auto& [name, k] : learner_keys) {
      add("learner." + name, k.help);
      for (const std::string& l : owners[name]) add(l + "." + name, k.help);
    }
  }
};

// The line of "key =" in its [section] (1-based; 0 if not found), for errors.
int KeyLine(const std::string& file, const std::string& dotted) {
  std::ifstream in(file);
  std::string line, section;
  for (int n = 1; std::getline(in, line); ++n) {
    const size_t a = line.find_first_not_of(" \t");
    if (a == std::string::npos || line[a] == '#' || line[a] == ';') continue;
    if (line[a] == '[') {
      section = line.substr(a + 1, line.find(']') - a - 1);
      continue;
    }
    std::string key = line.substr(a, line.find('=') - a);
    key.erase(key.find_last_not_of(" \t") + 1);
    if ((section.empty() ? key : section + "." + key) == dotted) return n;
  }
  return 0;
}

std::string Where(const std::string& file, const std::string& key) {
  const int line = KeyLine(file, key);
  return line > 0 ? file + ":" + std::to_string(line) : file;
}

struct Parsed {
  std::string key;
  SourcedValue setting;
};

// ":N" for the line Boost's "invalid line 'TEXT'" quotes (Boost names the text, not its line).
std::string LineOfBoostError(const std::string& text, const std::string& what) {
  const std::string quote = "invalid line '";
  const size_t at = what.find(quote);
  if (at == std::string::npos || what.back() != '\'') return "";
  const std::string bad = what.substr(at + quote.size(), what.size() - at - quote.size() - 1);
  std::istringstream lines(text);
  int n = 0;
  for (std::string line; std::getline(lines, line);) {
    ++n;
    // Boost quotes the line without its comment, trimmed.
    line = line.substr(0, line.find('#'));
    const size_t first = line.find_first_not_of(" \t\r"), last = line.find_last_not_of(" \t\r");
    if (first != std::string::npos && line.substr(first, last - first + 1) == bad) return ":" + std::to_string(n);
  }
  return "";
}

std::vector<Parsed> ParseFile(const std::string& file, const KeyTable& table) {
  if (std::filesystem::is_directory(file))
    G2P_FAIL(file, ": is a folder, expected an experiment or overlay INI file (experiments/configs/*.ini)");
  std::ifstream file_in(file);
  if (!file_in) G2P_FAIL(file, ": cannot open (expected an experiment or overlay INI file)");
  std::string text((std::istreambuf_iterator<char>(file_in)), std::istreambuf_iterator<char>());
  if (text.rfind("\xEF\xBB\xBF", 0) == 0) text.erase(0, 3);  // a UTF-8 byte-order mark, as some editors write
  std::istringstream in(text);
  po::parsed_options parsed(&table.desc);
  try {
    parsed = po::parse_config_file(in, table.desc, /*allow_unregistered=*/false);
  } catch (const po::unknown_option& e) {
    const std::string key = e.get_option_name();
    const size_t dot = key.find('.');
    const std::string section = dot == std::string::npos ? "" : key.substr(0, dot);
    G2P_FAIL(Where(file, key), ": unknown key '", dot == std::string::npos ? key : key.substr(dot + 1), "'",
             section.empty() ? " outside any [section]" : " in [" + section + "]", Suggest(key, table.names),
             " (g2p run --keys lists every key)");
  } catch (const po::error& e) {
    G2P_FAIL(file, LineOfBoostError(text, e.what()), ": ", e.what(),
             " (expected 'key = value' lines under [experiment], [pretrain], [demos], "
             "[learner] or [LEARNER] sections)");
  }
  std::vector<Parsed> out;
  std::set<std::string> seen;
  for (const auto& o : parsed.options) {
    if (o.value.size() != 1) G2P_FAIL(Where(file, o.string_key), ": key '", o.string_key, "' expects one value");
    // Boost keeps both lines of a key given twice and the last would win unseen: say so instead.
    if (!seen.insert(o.string_key).second)
      G2P_FAIL(file, ": key '", o.string_key, "' is set twice (first at ", Where(file, o.string_key), "); set it once");
    out.push_back({o.string_key, {o.value[0], Where(file, o.string_key)}});
  }
  return out;
}

std::vector<std::string> SplitList(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string item; std::getline(ss, item, ',');) {
    item.erase(0, item.find_first_not_of(" \t"));
    item.erase(item.find_last_not_of(" \t") + 1);
    if (!item.empty()) out.push_back(item);
  }
  return out;
}

// A list key's items: none empty ("0,,1"), none twice ("seeds = 0, 0" would give one run and
// count two cells).
std::vector<std::string> ListOf(const std::string& key, const SourcedValue& s) {
  const std::vector<std::string> items = SplitList(s.value);
  const size_t commas = static_cast<size_t>(std::count(s.value.begin(), s.value.end(), ','));
  if (!items.empty() && commas + 1 != items.size())
    G2P_FAIL(s.where, ": key '", key, "' has an empty item in '", s.value, "' (expected values separated by commas)");
  for (size_t i = 0; i < items.size(); ++i)
    for (size_t j = 0; j < i; ++j)
      if (items[i] == items[j])
        G2P_FAIL(s.where, ": key '", key, "' names '", items[i], "' twice (each value makes its own runs)");
  return items;
}

template <typename T>
std::vector<T> NumberList(const std::string& key, const SourcedValue& s, T minimum) {
  std::vector<T> out;
  for (const std::string& item : ListOf(key, s)) {
    size_t used = 0;
    long long v = 0;
    try {
      v = std::stoll(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || v < static_cast<long long>(minimum))
      G2P_FAIL(s.where, ": key '", key, "' expects integers ≥ ", minimum, " separated by commas, got '", item, "'");
    if (std::find(out.begin(), out.end(), static_cast<T>(v)) != out.end())
      G2P_FAIL(s.where, ": key '", key, "' names ", v, " twice (each value makes its own runs)");
    out.push_back(static_cast<T>(v));
  }
  if (out.empty()) G2P_FAIL(s.where, ": key '", key, "' is empty (expected at least one value)");
  return out;
}

// The final setting of `key`: the last file or --set that named it, else its default.
SourcedValue Final(const std::map<std::string, SourcedValue>& settings, const std::string& key,
                   const std::string& fallback) {
  const auto it = settings.find(key);
  return it != settings.end() ? it->second : SourcedValue{fallback, "the default"};
}

void CheckNames(const std::string& key, const SourcedValue& s, const std::vector<std::string>& names,
                const std::vector<std::string>& known, const std::string& what) {
  if (names.empty()) G2P_FAIL(s.where, ": key '", key, "' is empty (expected at least one ", what, ")");
  for (const std::string& n : names)
    if (std::find(known.begin(), known.end(), n) == known.end())
      G2P_FAIL(s.where, ": key '", key, "': unknown ", what, " '", n, "'", Suggest(n, known),
               " Available: ", JoinNames(known));
}

// A list key's names (ListOf), each one of `known`; empty only where `may_be_empty`.
std::vector<std::string> NamesOf(const std::string& key, const std::map<std::string, SourcedValue>& settings,
                                 const std::string& value, const std::vector<std::string>& known,
                                 const std::string& what, bool may_be_empty = false) {
  const SourcedValue s = Final(settings, key, value);
  const std::vector<std::string> names = ListOf(key, s);
  if (!(may_be_empty && names.empty())) CheckNames(key, s, names, known, what);
  return names;
}

// An ablation file: learner keys only, laid over method ours.
Variant LoadAblation(const std::string& dir, const std::string& name, const KeyTable& table, const std::string& where) {
  const std::string file = (fs::path(dir) / (name + ".ini")).string();
  if (!fs::exists(file)) {
    std::vector<std::string> known;
    if (fs::is_directory(dir))
      for (const auto& e : fs::directory_iterator(dir))
        if (e.path().extension() == ".ini") known.push_back(e.path().stem().string());
    std::sort(known.begin(), known.end());
    G2P_FAIL(where, ": ablation '", name, "': no ", file, Suggest(name, known), " Available: ", JoinNames(known));
  }
  Variant v{name, name, {{"method", {"ours", "ablation " + name}}}};
  for (const Parsed& p : ParseFile(file, table)) {
    if (p.key.rfind("learner.", 0) != 0)
      G2P_FAIL(p.setting.where, ": an ablation sets learner keys only, under [learner]; got '", p.key, "'");
    v.keys[p.key.substr(8)] = p.setting;
  }
  return v;
}

std::string ResolvedIni(const Fields& f, const std::map<std::string, SourcedValue>& settings,
                        const std::map<std::string, LearnerKeys>& learner_keys) {
  std::string ini = "# the fully resolved experiment: every key and where its value came from\n";
  std::string section;
  auto line = [&](const std::string& dotted, const std::string& value) {
    const std::string s = dotted.substr(0, dotted.find('.')), k = dotted.substr(dotted.find('.') + 1);
    if (s != section) ini += "\n[" + (section = s) + "]\n";
    const auto it = settings.find(dotted);
    ini += k + " = " + value + "  # " + (it == settings.end() ? "default" : it->second.where) + "\n";
  };
  for (const auto& k : f.schema.keys()) line(k.name, k.get());
  for (const auto& k : f.pretrain_schema.keys()) line("pretrain." + k.name, k.get());
  for (const auto& [learner, keys] : learner_keys)
    for (const auto& [k, s] : keys) line(learner + "." + k, s.value);
  return ini;
}

// The keys whose final value differs from their default, one "section.key = value" line each, and
// every learner key as set: what the experiment declares. A key a newer g2p adds at its default
// leaves this text as it was, where the resolved INI gains a line.
std::vector<std::string> DeclaredSettings(const Fields& f, const std::map<std::string, LearnerKeys>& learner_keys) {
  std::vector<std::string> lines;
  for (const auto& k : f.schema.keys())
    if (k.get() != k.default_value) lines.push_back(k.name + " = " + k.get());
  for (const auto& k : f.pretrain_schema.keys())
    if (k.get() != k.default_value) lines.push_back("pretrain." + k.name + " = " + k.get());
  for (const auto& [learner, keys] : learner_keys)
    for (const auto& [k, s] : keys) lines.push_back(learner + "." + k + " = " + s.value);
  std::sort(lines.begin(), lines.end());
  return lines;
}

// Learner keys parse as their types now, naming the file and line; a value a learner refuses
// only when it trains (a range its Validate checks) fails that cell's stage instead.
void CheckLearnerValues(const std::string& section, const LearnerKeys& keys,
                        const std::map<std::string, std::set<std::string>>& owners) {
  for (const auto& [k, s] : keys) {
    const auto it = owners.find(k);
    if (it == owners.end()) continue;  // refused by the parser already
    for (const std::string& learner : it->second)
      if (section == "learner" || section == learner) learners::MakeLearner(learner)->config().Set(k, s.value, s.where);
  }
}

}  // namespace

std::string AblationsDir(const std::string& experiment_file) {
  for (fs::path p = fs::absolute(experiment_file).parent_path(); !p.empty(); p = p.parent_path()) {
    if (fs::is_directory(p / "ablations")) return (p / "ablations").string();
    if (p == p.root_path()) break;
  }
  return (fs::path(G2P_SOURCE_DIR) / "ablations").string();
}

LearnerKeys Experiment::CellKeys(const std::string& learner, const Variant& v) const {
  LearnerKeys keys;
  const auto owned = learners::MakeLearner(learner);
  for (const std::string& section : {std::string("learner"), learner}) {
    const auto it = learner_keys.find(section);
    if (it == learner_keys.end()) continue;
    for (const auto& [k, s] : it->second)
      if (owned->config().Has(k)) keys[k] = s;
  }
  if (v.ablation.empty()) keys["method"] = {v.name, "experiment.methods"};
  for (const auto& [k, s] : v.keys)
    if (owned->config().Has(k)) keys[k] = s;
  return keys;
}

// The extraction's settings, and the canonical text of those differing from the defaults (so an
// experiment setting none keeps its extract stage's hash).
GraspConfig GraspSettings(const Fields& f, const std::map<std::string, SourcedValue>& settings,
                          std::string* canonical) {
  GraspConfig g = f.grasp;
  if (f.grasp_thresholds == "percentile")
    g.thresholds = GraspConfig::Thresholds::kPercentile;
  else if (f.grasp_thresholds != "bimodal")
    G2P_FAIL(Final(settings, "extract.thresholds", "").where,
             ": extract.thresholds must be bimodal or percentile, got '", f.grasp_thresholds, "'");
  if (!(g.low_percentile > 0 && g.low_percentile < g.high_percentile && g.high_percentile < 100))
    G2P_FAIL(Final(settings, "extract.high_percentile", "").where,
             ": the extraction's thresholds must satisfy 0 < low_percentile < high_percentile < 100, got ",
             g.low_percentile, " and ", g.high_percentile);
  if (g.min_frames < 1) G2P_FAIL(Final(settings, "extract.min_frames", "").where, ": extract.min_frames must be ≥ 1");
  const GraspConfig d;
  canonical->clear();
  if (g.thresholds != d.thresholds) *canonical += "\nthresholds=" + f.grasp_thresholds;
  if (g.low_percentile != d.low_percentile) *canonical += "\nlow_percentile=" + CanonicalDouble(g.low_percentile);
  if (g.high_percentile != d.high_percentile) *canonical += "\nhigh_percentile=" + CanonicalDouble(g.high_percentile);
  if (g.min_frames != d.min_frames) *canonical += Str("\nmin_frames=", g.min_frames);
  if (g.require_game_grasp != d.require_game_grasp)
    *canonical += Str("\nrequire_game_grasp=", g.require_game_grasp ? "true" : "false");
  return g;
}

void CheckProbe(const ProbeSettings& probe, const std::map<std::string, SourcedValue>& settings) {
  if (!probe.function.empty() && probe.function != "quadratic")
    G2P_FAIL(Final(settings, "probe.function", "").where, ": unknown probe.function '", probe.function,
             "' (expected quadratic, or empty)");
  if (!probe.function.empty() && !(probe.y > 0))
    G2P_FAIL(Final(settings, "probe.y", "").where, ": probe.y must be positive (its logarithm is taken)");
}

// experiment.variation and demos.operator, checked against every task of the experiment.
tasks::TaskSetting TaskSettingOf(const Fields& f, const std::map<std::string, SourcedValue>& settings,
                                 const std::vector<std::string>& task_names) {
  const tasks::TaskSetting setting{f.variation, f.demos_operator};
  for (const std::string& t : task_names) {
    try {
      tasks::FindTask(t, setting);
    } catch (const std::exception& x) {
      G2P_FAIL(Final(settings, f.variation.empty() ? "demos.operator" : "experiment.variation", "").where, ": ",
               x.what());
    }
  }
  return setting;
}

Experiment LoadExperiment(const std::string& file, const std::vector<std::string>& overlays,
                          const std::vector<std::string>& sets) {
  KeyTable table;
  std::map<std::string, SourcedValue> settings;
  for (const Parsed& p : ParseFile(file, table)) settings[p.key] = p.setting;
  if (std::none_of(settings.begin(), settings.end(),
                   [](const auto& kv) { return kv.first.rfind("experiment.", 0) == 0; }))
    G2P_FAIL(file,
             ": no [experiment] section (an experiment declares its grid there: tasks, learners, methods, "
             "demos, seeds, rollouts)");
  for (const std::string& o : overlays)
    for (const Parsed& p : ParseFile(o, table)) settings[p.key] = p.setting;
  for (const std::string& kv : sets) {
    auto [key, value] = SplitAssignment(kv, "--set");
    if (key.find('.') == std::string::npos) key = "experiment." + key;  // --set seeds=0,1,2
    if (std::find(table.names.begin(), table.names.end(), key) == table.names.end())
      G2P_FAIL("--set ", kv, ": unknown key '", key, "'", Suggest(key, table.names));
    settings[key] = {value, "--set"};
  }
  Fields& f = table.fields;
  Experiment e;
  for (const auto& [key, s] : settings) {
    if (f.schema.Has(key)) {
      f.schema.Set(key, s.value, s.where);
    } else if (key.rfind("pretrain.", 0) == 0) {
      f.pretrain_schema.Set(key.substr(9), s.value, s.where);
    } else {  // a learner key: [learner] or [NAME]
      const size_t dot = key.find('.');
      e.learner_keys[key.substr(0, dot)][key.substr(dot + 1)] = s;
    }
  }
  for (const auto& [section, keys] : e.learner_keys) CheckLearnerValues(section, keys, table.owners);
  e.file = file;
  e.name = f.name.empty() ? fs::path(file).stem().string() : f.name;
  e.tasks = NamesOf("experiment.tasks", settings, f.tasks, tasks::TaskNames(), "task");
  e.learners = NamesOf("experiment.learners", settings, f.learners, learners::Learners().Names(), "learner");
  const std::vector<std::string> methods = NamesOf("experiment.methods", settings, f.methods, kMethods, "method", true);
  for (const std::string& m : methods) e.variants.push_back({m, "", {}});
  for (const std::string& a : ListOf("experiment.ablations", Final(settings, "experiment.ablations", f.ablations))) {
    e.variants.push_back(LoadAblation(AblationsDir(file), a, table, Final(settings, "experiment.ablations", "").where));
    CheckLearnerValues("learner", e.variants.back().keys, table.owners);
  }
  e.analyze = f.analyze;
  e.prior = f.prior;
  e.multitask = f.multitask;
  e.probe = f.probe;
  e.labels = f.labels;
  CheckProbe(e.probe, settings);
  if (e.variants.empty() && !e.analyze && !e.labels && !e.prior && e.probe.function.empty())
    G2P_FAIL(file, ": no methods, no ablations, no analysis, no prior, no labels and no probe: nothing to run");
  e.grasp = GraspSettings(f, settings, &e.extract_canonical);
  e.demos = NumberList<int>("experiment.demos", Final(settings, "experiment.demos", f.demos), 1);
  e.seeds = NumberList<uint64_t>("experiment.seeds", Final(settings, "experiment.seeds", f.seeds), 0);
  if (f.rollouts <= 0) G2P_FAIL(Final(settings, "experiment.rollouts", "").where, ": rollouts must be positive");
  e.rollouts = f.rollouts;
  if (f.rollout_batch <= 0)
    G2P_FAIL(Final(settings, "experiment.rollout_batch", "").where, ": rollout_batch must be positive");
  e.rollout_batch = f.rollout_batch;
  e.eval_seed = f.eval_seed;
  e.table = f.table;
  e.play = f.play;
  if (!(f.play.dr_hide_hands >= 0 && f.play.dr_hide_hands <= 1))
    G2P_FAIL(Final(settings, "pretrain.dr_hide_hands", "").where,
             ": pretrain.dr_hide_hands must be a fraction in [0, 1]");
  e.play.seed = f.pretrain.seed;
  UseBackboneEverywhere(e, Final(settings, "pretrain.backbone", "").where);
  e.pretrain_canonical = f.pretrain_schema.Canonical();
  e.demos_num = f.demos_num > 0 ? f.demos_num : *std::max_element(e.demos.begin(), e.demos.end());
  if (!e.variants.empty() && e.demos_num < *std::max_element(e.demos.begin(), e.demos.end()))
    G2P_FAIL(Final(settings, "demos.num", "").where, ": demos.num (", e.demos_num,
             ") is below the largest of experiment.demos");
  e.demos_seed = f.demos_seed;
  e.setting = TaskSettingOf(f, settings, e.tasks);
  e.resolved_ini = ResolvedIni(f, settings, e.learner_keys);
  e.declared = DeclaredSettings(f, e.learner_keys);
  return e;
}

std::vector<ConfigSchema::Key> ExperimentKeyTable() {
  KeyTable t;
  std::vector<ConfigSchema::Key> out = t.fields.schema.keys();
  out.insert(out.end(), t.fields.keys_from_pretrain.begin(), t.fields.keys_from_pretrain.end());
  for (const auto& [name, k] : t.learner_keys) {
    ConfigSchema::Key copy = k;
    copy.name = "learner." + name;
    copy.help +=
        " (learners: " + JoinNames(std::vector<std::string>(t.owners[name].begin(), t.owners[name].end())) + ")";
    out.push_back(copy);
  }
  return out;
}

}  // namespace g2p::registry
