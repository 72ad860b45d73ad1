// The stage graph of an experiment, and what each stage runs.
#include "experiments/registry/plan.h"

#include <cmath>
#include <filesystem>
#include <map>

#include "core/data/backbone/backbone.h"
#include "core/data/gameplay/affordance_labels.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "experiments/affordance/features_builder.h"
#include "experiments/pipeline/analysis_stage.h"
#include "experiments/pipeline/policy_stages.h"
#include "experiments/pipeline/prior_stage.h"
#include "experiments/pipeline/stages.h"
#include "experiments/registry/stage_kinds.h"
#include "learners/affordance/feature_cache.h"
#include "learners/affordance/pretrain.h"
#include "learners/policy/optimiser_config.h"

namespace g2p::registry {
namespace {

// What a backbone spec names, as the features stage's key holds it: its name() carries the
// weights' hash (learned), so new weights make new features.
std::string BackboneIdentity(const std::string& spec) {
  return MakeBackbone(spec)->name();
}

namespace fs = std::filesystem;

// The pre-training's options from the experiment's canonical [pretrain] text.
affordance::PretrainOptions PretrainOptionsOf(const std::string& canonical) {
  affordance::PretrainOptions o;
  ConfigSchema s = affordance::PretrainSchema(o);
  s.SetCanonical(canonical, "pretrain");
  return o;
}

// A cell's learner as its stage keys see it: the canonical text of the configuration training
// learns from (so an ablation equal to a method — no pre-training is method scratch — shares that
// method's runs), the inference-time keys its evaluation sets on the trained policy (cells that
// differ only in a sampler share one training), the samples it trains on (for estimates), or the
// error its keys raise: a key the learner refuses fails that cell's stage when it runs, not the
// experiment.
struct LearnerIdentity {
  std::string canonical, inference, error;
  std::vector<Setting> train_keys, inference_keys;
  double samples = 0;
};

LearnerIdentity Identify(const std::string& learner, const LearnerKeys& keys, const std::string& pretrain_hash) {
  LearnerIdentity id;
  try {
    auto l = learners::MakeLearner(learner);
    for (const auto& [k, s] : keys) {
      l->config().Set(k, s.value, s.where);
      (l->config().IsInference(k) ? id.inference_keys : id.train_keys).push_back({k, s.value, s.where});
    }
    if (!pretrain_hash.empty()) l->config().Set("affordance.checkpoint", "pretrain:" + pretrain_hash);
    id.canonical = l->config().Canonical(ConfigSchema::Part::kTraining);
    id.inference = l->config().Canonical(ConfigSchema::Part::kInference);
    if (const learners::OptimiserConfig* opt = l->optimiser())
      id.samples = static_cast<double>(opt->steps) * static_cast<double>(opt->batch);
  } catch (const Error& err) {
    id.error = err.what();
    id.train_keys.clear();
    id.inference_keys.clear();
    for (const auto& [k, s] : keys) id.canonical += k + "=" + s.value + "\n";
  }
  return id;
}

class Builder {
 public:
  explicit Builder(const Experiment& e) : e_(e) {}

  Plan Build() {
    if (e_.analyze) plan_.analysis = Analysis();
    if (e_.prior) plan_.prior = Prior();
    if (!e_.probe.function.empty()) Probe();
    if (e_.labels) ExtractStage();
    for (const std::string& task : e_.tasks)
      for (const std::string& learner : e_.learners)
        for (const Variant& v : e_.variants)
          for (int n : e_.demos)
            for (uint64_t seed : e_.seeds) AddCell(task, learner, v, n, seed);
    return std::move(plan_);
  }

 private:
  // Adds a stage unless one with the same key exists; returns its index.
  int Add(Stage s) {
    StageKinds().Get(s.kind);  // every kind is an entry of the one registry (stage_kinds.h)
    s.hash = HashHex(s.key);
    const auto it = by_hash_.find(s.hash);
    if (it != by_hash_.end()) return it->second;
    plan_.stages.push_back(std::move(s));
    return by_hash_[plan_.stages.back().hash] = static_cast<int>(plan_.stages.size()) - 1;
  }
  const std::string& HashOf(int i) const { return plan_.stages[i].hash; }

  int PlayStage() {
    const PlayFeatureSettings p = e_.play;
    const std::string play_key =
        Str("play\nplayers=", p.players, "\nminutes=", CanonicalDouble(p.minutes), "\nseed=", p.seed);
    return Add({"play",
                Str("play ", p.players, " players × ", p.minutes, " min"),
                play_key,
                "",
                {},
                p.players * p.minutes,
                false,
                [p](const StageContext& c) {
                  const auto files = pipeline::Play({p.players, p.minutes, p.seed, c.dir, "", ""});
                  return nlohmann::json{{"recordings", files.size()}};
                }});
  }

  // The closed-form objective (experiment.h): a stage like any other, so a sweep or tune over it
  // exercises the store, its caching and its resumption in a fraction of a second.
  int Probe() {
    const ProbeSettings p = e_.probe;
    return Add({"probe",
                Str("probe ", p.function, " x=", p.x, " y=", p.y),
                Str("probe\nfunction=", p.function, "\nx=", CanonicalDouble(p.x), "\ny=", CanonicalDouble(p.y)),
                "",
                {},
                1,
                false,
                [p](const StageContext&) {
                  const double a = p.x - 0.3, b = std::log10(p.y) + 2;
                  return nlohmann::json{{"value", a * a + b * b}};
                }});
  }

  // Table V: the recordings' label quality, and their diversity beside the tasks' demos.
  int Analysis() {
    std::vector<int> deps = {PlayStage()};
    std::string key = "analyze\nplay=" + HashOf(deps[0]);
    for (const std::string& task : e_.tasks) {
      deps.push_back(Demos(task));
      key += "\ndemos=" + HashOf(deps.back());
    }
    return Add({"analyze", "analyze (Table V)", key, "", deps, e_.play.players * e_.play.minutes, false,
                [](const StageContext& c) {
                  std::vector<std::string> recordings, demos;
                  for (const auto& f : fs::directory_iterator(c.inputs[0]))
                    if (f.path().extension() == ".h5") recordings.push_back(f.path().string());
                  std::sort(recordings.begin(), recordings.end());
                  for (size_t i = 1; i < c.inputs.size(); ++i) demos.push_back(c.inputs[i] + "/demos.h5");
                  return pipeline::AnalyzeData(recordings, demos);
                }});
  }

  // The play's labels, scored against the recordings' truth.
  int ExtractStage() {
    const PlayFeatureSettings p = e_.play;
    const int play = PlayStage();
    return Add({"extract",
                "extract labels",
                "extract\nplay=" + HashOf(play) + "\npalms=refined" + e_.extract_canonical,
                "",
                {play},
                p.players * p.minutes,
                false,
                [grasp = e_.grasp](const StageContext& c) {
                  std::vector<std::string> files;
                  for (const auto& f : fs::directory_iterator(c.inputs[0]))
                    if (f.path().extension() == ".h5") files.push_back(f.path().string());
                  std::sort(files.begin(), files.end());
                  const auto x = pipeline::Extract(files, grasp, true);
                  WriteLabels(c.dir + "/labels.h5", x.labels);
                  const double n = std::max(1, x.subgoals.grasps);  // errors are summed
                  const double r = x.intervals.recall(), pr = x.intervals.precision();
                  return nlohmann::json{{"grasps", x.counts.kept},
                                        {"interval_recall", r},
                                        {"interval_precision", pr},
                                        {"interval_f1", r + pr > 0 ? 2 * r * pr / (r + pr) : 0.0},
                                        {"contact_pck2", x.contacts.pck()},
                                        {"subgoal_position_error_mm", 1000 * x.subgoals.position / n},
                                        {"subgoal_rotation_error_deg", x.subgoals.rotation / n * 57.2958},
                                        {"raw_subgoal_position_error_mm", 1000 * x.subgoals.raw_position / n},
                                        {"raw_subgoal_rotation_error_deg", x.subgoals.raw_rotation / n * 57.2958}};
                }});
  }

  // The gameplay feature cache with `dr` domain-randomised copies per frame.
  int Features(int dr) {
    const PlayFeatureSettings p = e_.play;
    const int play = PlayStage();
    const int extract = ExtractStage();
    return Add(
        {"features",
         Str("features stride ", p.stride, " dr ", dr),
         Str("features\nextract=", HashOf(extract), "\nstride=", p.stride, "\ndr=", dr, "\nseed=", p.seed,
             p.dr_hide_hands > 0 ? Str("\ndr_hide_hands=", p.dr_hide_hands) : std::string(),  // off: hashes as before
             p.backbone != "embedded" ? Str("\nbackbone=", BackboneIdentity(p.backbone)) : std::string()),
         "",
         {extract, play},
         p.players * p.minutes * (1 + dr) / p.stride,
         false,
         [p, dr](const StageContext& c) {
           affordance::GameFeatureOptions o;
           o.labels = c.inputs[0] + "/labels.h5";
           o.recordings_dir = c.inputs[1];
           o.out = c.dir + "/cache";
           o.stride = p.stride;
           o.variants = dr;
           o.dr_hide_hands = p.dr_hide_hands;
           o.seed = p.seed;
           return nlohmann::json{{"samples", affordance::BuildGameFeatures(*MakeBackbone(p.backbone), o)}};
         }});
  }

  // The heads pre-trained on the features with `dr` copies (the experiment's pretrain.dr for
  // method ours; none for the prior's comparison).
  int Pretrain(int dr) {
    const int features = Features(dr);
    const std::string canonical = e_.pretrain_canonical;
    const affordance::PretrainOptions probe = PretrainOptionsOf(canonical);
    return Add({"pretrain",
                Str("pretrain ", probe.steps, " steps", dr == e_.play.dr ? "" : Str(" (dr ", dr, ")")),
                "pretrain\nfeatures=" + HashOf(features) + "\n" + canonical,
                "",
                {features},
                static_cast<double>(probe.steps * probe.batch),
                true,
                [canonical](const StageContext& c) {
                  affordance::PretrainOptions o = PretrainOptionsOf(canonical);
                  o.out = c.dir + "/heads.safetensors";
                  const auto r = affordance::Pretrain(affordance::LoadCache(c.inputs[0] + "/cache"), o);
                  return nlohmann::json{{"val_pck2", r.best.pck2},
                                        {"val_pck8", r.best.pck8},
                                        {"best_step", r.best_step},
                                        {"samples_per_s", r.samples_per_s}};
                }});
  }

  // The prior's own evaluation: the heads pre-trained with and without domain randomisation on
  // held-out game episodes and on each task's demo frames (pipeline/prior_stage.h).
  int Prior() {
    std::vector<int> deps = {Pretrain(e_.play.dr), Pretrain(0), Features(0)};
    std::string key =
        Str("prior\npretrain=", HashOf(deps[0]), "\nplain_pretrain=", HashOf(deps[1]), "\nfeatures=", HashOf(deps[2]));
    for (const std::string& task : e_.tasks) {
      deps.push_back(Demos(task));
      key += "\ndemos=" + HashOf(deps.back());
    }
    const affordance::PretrainOptions o = PretrainOptionsOf(e_.pretrain_canonical);
    const std::string backbone = e_.play.backbone;
    return Add({"prior", "prior: pre-trained heads against baselines", key, "", deps,
                static_cast<double>(e_.tasks.size()), false, [o, backbone](const StageContext& c) {
                  pipeline::PriorInputs in;
                  in.heads_dr = c.inputs[0] + "/heads.safetensors";
                  in.heads_plain = c.inputs[1] + "/heads.safetensors";
                  in.game_cache = c.inputs[2] + "/cache";
                  for (size_t i = 3; i < c.inputs.size(); ++i) in.task_demos.push_back(c.inputs[i] + "/demos.h5");
                  in.out = c.dir;
                  in.val_fraction = o.val_fraction;
                  in.seed = o.seed;
                  return pipeline::EvaluatePrior(*MakeBackbone(backbone), in);
                }});
  }

  int Demos(const std::string& task) {
    const int n = e_.demos_num;
    const uint64_t seed = e_.demos_seed;
    const tasks::TaskSetting setting = e_.setting;
    const std::string key =
        Str("demos\ntask=", task, "\nnum=", n, "\nseed=", seed, "\nafter_success=", pipeline::kDemoStepsAfterSuccess,
            "\n", tasks::FindTask(task, setting).SettingKey());
    return Add({"demos",
                Str("demos ", task, " ×", n),
                key,
                "",
                {},
                static_cast<double>(n),
                false,
                [task, n, seed, setting](const StageContext& c) {
                  const auto r = pipeline::ScriptedDemos(tasks::FindTask(task, setting), n, seed, c.dir + "/demos.h5");
                  return nlohmann::json{{"demos", r.demos}, {"attempts", r.attempts}, {"steps", r.steps}};
                }});
  }

  int Eval(const std::string& task, int train, const LearnerIdentity& id, const std::string& label) {
    const int rollouts = e_.rollouts, batch = e_.rollout_batch;
    const uint64_t eval_seed = e_.eval_seed;
    const std::vector<Setting> inference = id.inference_keys;
    const tasks::TaskSetting setting = {e_.setting.variation, "consistent"};  // a learned policy has no operator
    return Add({"eval",
                "eval " + label,
                // The batch only when set: batched products round differently (one at a time keeps its hashes).
                Str("eval\ntrain=", HashOf(train), "\ntask=", task,
                    "\nvariation=", tasks::FindTask(task, setting).variation(), "\nrollouts=", rollouts,
                    "\nseed=", eval_seed, "\n", batch > 1 ? Str("batch=", batch, "\n") : std::string(), id.inference),
                "",
                {train},
                static_cast<double>(rollouts),
                false,
                [=](const StageContext& c) {
                  const auto& spec = tasks::FindTask(task, setting);
                  const auto r = pipeline::RunRolloutsTogether(
                      spec, pipeline::MakePolicySource(c.inputs[0], spec, inference), rollouts, eval_seed, batch);
                  return nlohmann::json{{"successes", r.successes()},
                                        {"rollouts", rollouts},
                                        {"success_rate", static_cast<double>(r.successes()) / rollouts},
                                        {"outcomes", r.OutcomeCounts()},
                                        {"per_rollout", r.PerRollout()}};
                }});
  }

  void AddCell(const std::string& task, const std::string& learner, const Variant& v, int n, uint64_t seed) {
    Cell cell{task, learner, v.name, "", v.ablation, n, seed};
    const LearnerKeys keys = e_.CellKeys(learner, v);
    cell.method = keys.count("method") ? keys.at("method").value : "target_only";
    // The demos trained on: the cell's task's, or (multitask) every task's, so the cells of one
    // learner, variant, demos count and seed share one training and evaluate it per task.
    std::vector<int> deps;
    std::string demos_key;
    for (const std::string& t : e_.multitask ? e_.tasks : std::vector<std::string>{task}) {
      deps.push_back(Demos(t));
      demos_key += "\ndemos=" + HashOf(deps.back());
    }
    const size_t n_demos = deps.size();
    if (cell.method == "ours") deps.push_back(Pretrain(e_.play.dr));
    const LearnerIdentity id = Identify(learner, keys, cell.method == "ours" ? HashOf(deps.back()) : "");
    const std::string train_key =
        Str("train\nlearner=", learner, demos_key, "\nnum_demos=", n, "\nseed=", seed, "\n", id.canonical);
    const std::string trained_on = e_.multitask ? "multitask" : task;
    const std::string label = Str(learner, " ", task, " ", v.name, " n", n, " s", seed);
    const std::string train_label = Str(learner, " ", trained_on, " ", v.name, " n", n, " s", seed);
    const std::vector<Setting> request_keys = id.train_keys;
    const bool ours = cell.method == "ours";
    const std::string bad = id.error;
    cell.train =
        Add({"train", "train " + train_label, train_key, "", deps, id.samples, true, [=](const StageContext& c) {
               if (!bad.empty()) throw Error(bad);
               std::vector<std::string> demos;
               for (size_t i = 0; i < n_demos; ++i) demos.push_back(c.inputs[i] + "/demos.h5");
               pipeline::TrainRequest r{learner, demos, c.dir, n, seed, request_keys};
               if (ours)
                 r.keys.push_back({"affordance.checkpoint", c.inputs.back() + "/heads.safetensors", "pretrain stage"});
               const auto s = pipeline::TrainPolicy(r, [&](const learners::TrainProgress& p) {
                 if (p.step % 50 == 0 || p.step == p.steps)
                   *c.log << "step " << p.step << "/" << p.steps << " loss " << p.loss << " " << p.samples_per_s
                          << " samples/s\n"
                          << std::flush;
               });
               return nlohmann::json{
                   {"seconds", s.seconds}, {"samples_per_s", s.samples_per_s},    {"final_loss", s.final_loss},
                   {"steps", s.steps},     {"policy_config_hash", s.config_hash}, {"trained_by", s.trained_by}};
             }});
    cell.eval = Eval(task, cell.train, id, label);
    plan_.stages[cell.train].rate_key = "train/" + learner;
    plan_.stages[cell.eval].rate_key = "eval/" + learner;
    plan_.cells.push_back(cell);
  }

  const Experiment& e_;
  Plan plan_;
  std::map<std::string, int> by_hash_;
};

}  // namespace

std::string Cell::Path() const {
  return Str(task, "/", learner, "/", variant, "/n", demos, "/seed", seed);
}

Plan BuildPlan(const Experiment& e) {
  return Builder(e).Build();
}

Plan MergePlans(const std::vector<Plan>& plans) {
  Plan merged;
  std::map<std::string, int> index;  // kind/hash → stage in the union
  for (const Plan& plan : plans) {
    std::vector<int> to(plan.stages.size());
    for (size_t i = 0; i < plan.stages.size(); ++i) {
      const Stage& s = plan.stages[i];
      const auto [at, added] = index.try_emplace(s.kind + "/" + s.hash, static_cast<int>(merged.stages.size()));
      to[i] = at->second;
      if (!added) continue;
      Stage copy = s;
      for (int& d : copy.deps) {
        G2P_CHECK(d >= 0 && static_cast<size_t>(d) < i, "a plan's stage depends on a later one", s.label);
        d = to[d];  // deps come before the stage, so they are mapped already
      }
      merged.stages.push_back(std::move(copy));
    }
    for (Cell c : plan.cells) {
      c.train = c.train < 0 ? -1 : to[c.train];
      c.eval = c.eval < 0 ? -1 : to[c.eval];
      merged.cells.push_back(c);
    }
  }
  return merged;
}

std::string StageDir(const std::string& store, const std::string& kind, const std::string& hash) {
  return (fs::path(store) / "stages" / kind / hash).string();
}

std::string StageDir(const std::string& store, const Stage& s) {
  return StageDir(store, s.kind, s.hash);
}

}  // namespace g2p::registry
