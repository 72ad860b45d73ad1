// The affordance model's commands: `g2p features` (feature caches from gameplay labels or robot
// demos), `g2p pretrain` (the heads on a gameplay cache) and `g2p affordance eval|predict`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <optional>
#include <set>
#include <sstream>

#include "core/autodiff/ops.h"
#include "core/data/backbone/backbone.h"
#include "core/io/atomic_file.h"
#include "core/io/npy.h"
#include "core/io/output_lock.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "experiments/affordance/cache_frames.h"
#include "experiments/affordance/features_builder.h"
#include "experiments/affordance/overlays.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "learners/affordance/pretrain.h"

namespace g2p::cli {
namespace {

namespace fs = std::filesystem;

struct FeaturesArgs {
  std::string backbone = "embedded", out;
  std::optional<std::string> labels, recordings;
  std::optional<std::vector<std::string>> demos;
  int dr = 0, stride = 2, lookback = 30;
  uint64_t seed = 0;
  std::string hands = "drawn";
  double dr_hide_hands = 0.0;
  std::string storage = "auto";
  bool fp16 = false;
  int onnx_size = 224;
  std::vector<double> onnx_mean = {123.675, 116.28, 103.53}, onnx_std = {58.395, 57.12, 57.375};  // ImageNet's
  std::string onnx_layout = "tokens";
};

void DeclareFeatures(OptionBinder& o, FeaturesArgs& a) {
  o.Add("backbone", &a.backbone, "image backbone: embedded, learned[:WEIGHTS], npy:F.npy, onnx:M.onnx")
      .Maybe("labels", &a.labels, "g2p.labels/1 file (recordings beside it, or --recordings)")
      .Maybe("recordings", &a.recordings, "folder of the labels' recordings")
      .Maybe("demos", &a.demos, "robomimic-layout demos files")
      .Required("out", &a.out, "cache folder (resumed if it exists)")
      .Add("dr", &a.dr, "domain-randomised variants per frame")
      .Add("stride", &a.stride, "every stride-th labelled frame")
      .Add("lookback", &a.lookback,
           "demos: the steps before each grasp whose frames are cached (30: Eq. 1's 1.5 s at 20 Hz)")
      .Add("seed", &a.seed, "domain-randomisation seed")
      .Add("hands", &a.hands,
           "gameplay: drawn or hidden in the plain frames (hidden measures how much the heads rely on them)")
      .Add("dr-hide-hands", &a.dr_hide_hands,
           "gameplay: fraction of the DR variants rendered without the hands (embodiment augmentation)")
      .Add("storage", &a.storage, "features as f32, f16, or auto (gameplay: f16 beyond 2 GiB of f32)")
      .Flag("fp16", &a.fp16, "store features as float16 (= --storage f16)")
      .Add("onnx-size", &a.onnx_size, "onnx: square input side")
      .Add("onnx-mean", &a.onnx_mean, "onnx: per-channel mean on 0-255 RGB (ImageNet's)")
      .Add("onnx-std", &a.onnx_std, "onnx: per-channel std on 0-255 RGB (ImageNet's)")
      .Add("onnx-layout", &a.onnx_layout, "onnx: nchw or tokens");
}

// --backbone SPEC, with the --onnx-* options handed to the onnx kind only.
std::unique_ptr<Backbone> BackboneOption(const FeaturesArgs& a) {
  const std::string& spec = a.backbone;
  BackboneOptions options;
  if (spec.rfind("onnx:", 0) == 0) {
    const auto &mean = a.onnx_mean, &std = a.onnx_std;
    if (mean.size() != 3 || std.size() != 3) throw UsageError("--onnx-mean and --onnx-std take three values (R G B)");
    const auto text = [](const std::vector<double>& v) {
      std::ostringstream os;
      os.precision(17);
      os << v[0] << " " << v[1] << " " << v[2];
      return os.str();
    };
    options = {
        {"size", std::to_string(a.onnx_size)}, {"layout", a.onnx_layout}, {"mean", text(mean)}, {"std", text(std)}};
  }
  return MakeBackbone(spec, options);
}

int RunFeatures(const FeaturesArgs& a, const GivenOptions& given) {
  const auto backbone = BackboneOption(a);
  const std::string storage_name = a.fp16 ? "f16" : a.storage;
  if (storage_name != "auto" && storage_name != "f32" && storage_name != "f16")
    throw UsageError("--storage must be auto, f32 or f16, got '" + storage_name + "'");
  if (a.fp16 && a.storage != "auto") throw UsageError("--fp16 is --storage f16: give one of them");
  std::optional<StorageType> storage;  // auto: the builder decides from the cache's size
  if (storage_name != "auto") storage = storage_name == "f16" ? StorageType::kF16 : StorageType::kF32;
  const std::string& out = a.out;
  int64_t n = 0;
  {  // the cache's folder must not hold what it is built from (its shards would land beside them)
    std::vector<std::string> inputs = a.demos.value_or(std::vector<std::string>{});
    if (a.labels) inputs.push_back(*a.labels);
    std::error_code ec;
    for (const std::string& in : inputs)
      if (fs::exists(out, ec) && fs::exists(in, ec) && fs::equivalent(fs::absolute(in).parent_path(), out, ec))
        throw UsageError("--out " + out + " holds the input " + in + ": a feature cache goes in a folder of its own");
  }
  if (a.demos && (a.labels || a.recordings))
    throw UsageError("--demos (task replicas) and --labels/--recordings (gameplay) make different caches: give one");
  // An option of the other kind of cache would be ignored without a word: refused instead.
  const auto refuse = [&](const std::vector<std::string>& names, const std::string& why) {
    for (const std::string& name : names)
      if (given(name)) throw UsageError("--" + name + " is " + why);
  };
  if (a.demos)
    refuse({"dr", "stride", "seed", "hands", "dr-hide-hands"},
           "for gameplay caches (--labels): a demos cache's frames are its demos' steps before each grasp "
           "(--lookback), not randomised");
  else
    refuse({"lookback"}, "for --demos: a gameplay cache takes the labels' lookback frames");
  const OutputLock lock = OutputLock::Folder(out);
  if (a.demos) {
    affordance::DemoFeatureOptions o;
    o.demos = *a.demos;
    RefuseRepeatedInputs(o.demos);
    o.out = out;
    o.storage = storage.value_or(StorageType::kF32);  // task-replica caches are small
    o.lookback_steps = a.lookback;
    if (o.lookback_steps < 0) throw UsageError("--lookback must be ≥ 0 steps");
    n = affordance::BuildDemoFeatures(*backbone, o);
  } else if (a.labels) {
    affordance::GameFeatureOptions o;
    o.labels = *a.labels;
    o.recordings_dir = a.recordings.value_or("");
    o.out = out;
    o.variants = a.dr;
    o.stride = a.stride;
    o.seed = a.seed;
    o.storage = storage;
    if (a.hands != "drawn" && a.hands != "hidden")
      throw UsageError("--hands must be drawn or hidden, got '" + a.hands + "'");
    o.plain_hands = a.hands == "drawn";
    o.dr_hide_hands = a.dr_hide_hands;
    if (o.variants < 0 || o.stride < 1) throw UsageError("--dr must be ≥ 0 and --stride ≥ 1");
    if (!(o.dr_hide_hands >= 0 && o.dr_hide_hands <= 1))
      throw UsageError("--dr-hide-hands must be a fraction in [0, 1], got " + std::to_string(o.dr_hide_hands));
    n = affordance::BuildGameFeatures(*backbone, o, [](int done, int total) {
      ShowProgress(Str("features: ", done, "/", total, " recording × variant shards"));
    });
    EndProgress();
  } else {
    throw UsageError("features needs --labels LABELS.h5 (gameplay) or --demos DEMOS.h5 ... (task replicas)");
  }
  std::printf("%s: %lld samples of %s features [%lld, 16, 16], stored as %s\n", out.c_str(), static_cast<long long>(n),
              backbone->name().c_str(), static_cast<long long>(backbone->channels()),
              affordance::ReadCacheIndex(out).storage == StorageType::kF16 ? "float16" : "float32");
  return 0;
}

// Game validation needs labels of play, the task-replica rows need demos: the other kind would
// be scored against the wrong split (every demo row counted as one held-out episode, or none).
void RequireCacheKind(const std::string& dir, const std::string& kind, const char* option) {
  const std::string got = affordance::CacheKind(dir);
  if (got != kind)
    throw UsageError(Str(option, " ", dir, ": a feature cache of ", got.empty() ? "unknown kind" : "kind '" + got + "'",
                         ", expected one of '", kind, "' (g2p features ", kind == "gameplay" ? "--labels" : "--demos",
                         ")"));
}

// The options of `g2p pretrain` are the [pretrain] keys of an experiment file (PretrainSchema):
// one default and one check for each, wherever it is set.
struct PretrainArgs {
  std::string features, out;
  affordance::PretrainOptions o;
  ConfigSchema schema = affordance::PretrainSchema(o);
};

void DeclarePretrain(OptionBinder& b, PretrainArgs& a) {
  b.Required("features", &a.features, "gameplay feature cache")
      .Required("out", &a.out, "best checkpoint (and OUT.last.safetensors, OUT.jsonl)")
      .Schema(&a.schema);
}

int RunPretrain(const PretrainArgs& a, const GivenOptions&) {
  const std::string& out = a.out;
  RefuseOverwritingInputs({out, out + ".last.safetensors", out + ".jsonl"}, {a.features});
  // A task replica's cache holds contacts but no sub-goals and no play episodes: pre-training on
  // it would report a sub-goal error of 0 from no rows at all.
  RequireCacheKind(a.features, "gameplay", "--features");
  const OutputLock lock = FileOutput(out, "out");
  const affordance::CachedSet data = affordance::LoadCache(a.features);
  affordance::PretrainOptions o = a.o;
  o.out = out;
  if (o.subgoal_fit != "from_mean" && o.subgoal_fit != "joint")
    throw UsageError("--subgoal-fit must be from_mean or joint, got '" + o.subgoal_fit + "'");
  const affordance::PretrainResult r = affordance::Pretrain(data, o, [](const affordance::PretrainProgress& p) {
    if (p.step % 10 != 0 && p.step != p.steps) return;
    const double eta = p.seconds / p.step * (p.steps - p.step);
    char line[200];
    std::snprintf(
        line, sizeof line,
        "pretrain: step %lld/%lld  loss %.3f (hm %.3f, uv %.4f, pos %.4f, rot %.3f)  val PCK@8 %s  ETA %.0f s ",
        static_cast<long long>(p.step), static_cast<long long>(p.steps), p.loss, p.heatmap, p.coord, p.position,
        p.rotation, p.val_pck8 < 0 ? "-" : (std::to_string(100 * p.val_pck8).substr(0, 4) + "%").c_str(), eta);
    ShowProgress(line);
  });
  EndProgress();
  std::printf(
      "%s: best at step %lld, validation PCK@2/4/8 %.1f/%.1f/%.1f%% (image centre %.1f/%.1f/%.1f%%), "
      "sub-goal %.1f mm / %.1f°; %lld train and %lld validation rows; %.0f samples/s%s\n",
      o.out.c_str(), static_cast<long long>(r.best_step), 100 * r.best.pck2, 100 * r.best.pck4, 100 * r.best.pck8,
      100 * r.best.centre_pck2, 100 * r.best.centre_pck4, 100 * r.best.centre_pck8, 1000 * r.best.position_error_m,
      r.best.rotation_error_deg, static_cast<long long>(r.train_rows), static_cast<long long>(r.val_rows),
      r.samples_per_s, r.resumed ? " (resumed)" : "");
  return 0;
}

nlohmann::json MetricsJson(const affordance::AffordanceMetrics& m) {
  return {{"rows", m.contacts},
          {"pck2", m.pck2},
          {"pck4", m.pck4},
          {"pck8", m.pck8},
          {"centre_pck2", m.centre_pck2},
          {"centre_pck4", m.centre_pck4},
          {"centre_pck8", m.centre_pck8},
          {"object_rows", m.object_rows},
          {"object_pck2", m.object_pck2},
          {"object_pck4", m.object_pck4},
          {"object_pck8", m.object_pck8},
          {"k", m.k},
          {"topk_pck2", m.topk_pck2},
          {"topk_pck4", m.topk_pck4},
          {"topk_pck8", m.topk_pck8},
          {"strongest_is_nearest", m.strongest_is_nearest},
          {"subgoal_rows", m.subgoals},
          {"position_error_m", m.position_error_m},
          {"rotation_error_deg", m.rotation_error_deg}};
}

void PrintRow(const std::string& name, const affordance::AffordanceMetrics& m, bool subgoal) {
  std::printf("  %-22s %8.1f %5.1f %5.1f |", name.c_str(), 100 * m.pck2, 100 * m.pck4, 100 * m.pck8);
  if (subgoal) {  // the baselines have one point, not K peaks
    std::printf(" %8.1f %5.1f %5.1f | %8.1f%% |", 100 * m.topk_pck2, 100 * m.topk_pck4, 100 * m.topk_pck8,
                100 * m.strongest_is_nearest);
    if (m.subgoals) std::printf(" %6.1f mm %5.1f°", 1000 * m.position_error_m, m.rotation_error_deg);
  }
  std::printf("\n");
}

// One domain's rows scored by the trained and the random-init heads and the nearest-object-centroid
// baseline, with the bootstrap interval over episodes.
struct DomainScores {
  std::string name;
  int64_t episodes = 0;
  affordance::AffordanceMetrics trained, random, mean_subgoal;
  affordance::MetricsInterval interval;
  std::string object_unavailable;  // why the nearest-object-centroid baseline is missing
};

DomainScores ScoreDomain(const std::string& name, const affordance::AffordanceHeads& trained,
                         const affordance::AffordanceHeads& random, const affordance::CachedSet& set,
                         const std::string& cache_dir, const std::vector<int64_t>& rows, int k) {
  DomainScores d;
  d.name = name;
  const affordance::CacheScores scores = affordance::ScoreCacheRows(trained, cache_dir, set, rows, k);
  d.object_unavailable = scores.object_unavailable;
  std::set<int64_t> episodes;
  for (const affordance::RowScore& s : scores.rows) episodes.insert(s.episode);
  d.episodes = static_cast<int64_t>(episodes.size());
  d.trained = affordance::Summarise(scores.rows, k);
  d.random = affordance::Evaluate(random, set.features, set.targets, rows, k);
  d.interval = affordance::BootstrapOverEpisodes(scores.rows, k);
  return d;
}

std::string ObjectUnavailable(const DomainScores& d) {
  return d.object_unavailable.empty() ? "the demos were recorded without affordance/object_centroids (g2p demos again)"
                                      : d.object_unavailable;
}

nlohmann::json DomainJson(const DomainScores& d) {
  nlohmann::json pre = MetricsJson(d.trained);
  pre["interval95"] = {{"lo", MetricsJson(d.interval.lo)}, {"hi", MetricsJson(d.interval.hi)}};
  nlohmann::json j = {{"pretrained", pre}, {"random_init", MetricsJson(d.random)}, {"episodes", d.episodes}};
  if (d.trained.object_rows == 0) j["object_centroid_unavailable"] = ObjectUnavailable(d);
  if (d.mean_subgoal.subgoals)
    j["mean_subgoal"] = {{"position_error_m", d.mean_subgoal.position_error_m},
                         {"rotation_error_deg", d.mean_subgoal.rotation_error_deg}};
  return j;
}

void PrintDomain(const DomainScores& d) {
  std::printf("%s (%lld rows, %lld episodes)\n", d.name.c_str(), static_cast<long long>(d.trained.contacts),
              static_cast<long long>(d.episodes));
  PrintRow("pre-trained", d.trained, true);
  if (d.episodes < 2) {
    std::printf("    95%% over episodes: one episode, no interval\n");
  } else {
    std::printf("    95%% over episodes     @8 [%.1f, %.1f]   top-%d @8 [%.1f, %.1f]", 100 * d.interval.lo.pck8,
                100 * d.interval.hi.pck8, d.trained.k, 100 * d.interval.lo.topk_pck8, 100 * d.interval.hi.topk_pck8);
    if (d.trained.subgoals)
      std::printf("   sub-goal [%.1f, %.1f] mm", 1000 * d.interval.lo.position_error_m,
                  1000 * d.interval.hi.position_error_m);
    std::printf("\n");
  }
  PrintRow("random init", d.random, true);
  PrintRow("image centre", affordance::CentreBaseline(d.trained), false);
  if (d.trained.object_rows)
    PrintRow("object centroid", affordance::NearestObjectBaseline(d.trained), false);
  else
    std::printf("  %-22s not available: %s\n", "object centroid", ObjectUnavailable(d).c_str());
  if (d.mean_subgoal.subgoals)
    std::printf("  %-22s %57s %6.1f mm %5.1f°\n", "training-mean sub-goal", "", 1000 * d.mean_subgoal.position_error_m,
                d.mean_subgoal.rotation_error_deg);
}

struct AffordanceArgs {
  std::optional<std::string> action, features, features_npy, out, viz;
  std::string checkpoint;
  std::optional<std::vector<std::string>> target;
  int k = affordance::kReadoutPeaks;
  uint64_t seed = 0;
  bool json = false;
};

void DeclareAffordance(OptionBinder& o, AffordanceArgs& a) {
  o.Maybe("action", &a.action, "eval or predict")
      .Required("checkpoint", &a.checkpoint, "heads checkpoint (.safetensors)")
      .Maybe("features", &a.features, "gameplay feature cache (eval: its validation episodes)")
      .Maybe("target", &a.target,
             "eval: task-replica feature caches (g2p features --demos), each reported under its folder's name")
      .Maybe("features-npy", &a.features_npy, "predict: features [N, C, 16, 16] as .npy")
      .Maybe("out", &a.out, "predict: folder for heatmap.npy and subgoal.npy")
      .Maybe("viz", &a.viz, "eval: write overlay pictures here")
      .Add("k", &a.k, "readout peaks per heatmap (eval: top-K PCK; K = 1 is an ablation)")
      .Add("seed", &a.seed, "seed of the random-init comparison")
      .Flag("json", &a.json, "print JSON")
      .Positional("action", 1);
}

int RunAffordanceEval(const AffordanceArgs& a) {
  const std::string& ckpt = a.checkpoint;
  if (!a.features) throw UsageError("--features is required for affordance eval");
  const std::string& features = *a.features;
  RequireCacheKind(features, "gameplay", "--features");
  const std::vector<std::string> targets = a.target.value_or(std::vector<std::string>{});
  for (const std::string& t : targets) RequireCacheKind(t, "demos", "--target");
  RefuseRepeatedInputs(targets);
  const int k = a.k;
  if (k < 1 || k > 64 * 64)
    throw UsageError("--k must be in [1, 4096] (the heatmap's cells), got " + std::to_string(k));
  const affordance::CachedSet game = affordance::LoadCache(features);
  std::vector<int64_t> train, val;
  affordance::SplitByEpisode(game, affordance::PretrainOptions{}.val_fraction, &train, &val);
  Rng init(a.seed, 1);
  affordance::AffordanceHeads trained(game.features.channels(), init), random(game.features.channels(), init);
  affordance::LoadHeads(trained, ckpt);
  std::vector<DomainScores> domains = {ScoreDomain("held-out game episodes", trained, random, game, features, val, k)};
  domains[0].mean_subgoal = affordance::MeanSubgoalBaseline(game.targets, train, val);
  nlohmann::json j;
  j["game_validation"] = DomainJson(domains[0]);
  for (const std::string& t : targets) {
    const affordance::CachedSet target = affordance::LoadCache(t);
    std::vector<int64_t> all(static_cast<size_t>(target.targets.size(0)));
    std::iota(all.begin(), all.end(), 0);
    const std::string name = fs::path(t).lexically_normal().filename().string();
    domains.push_back(ScoreDomain("task replicas: " + name, trained, random, target, t, all, k));
    j["task_replicas"][name] = DomainJson(domains.back());
  }
  if (a.viz) j["overlays"] = affordance::WriteOverlays(trained, game, val, features, *a.viz, "game", 12, k);
  if (a.json) {
    std::cout << j.dump(2) << "\n";
    return 0;
  }
  std::printf(
      "contact PCK (%% of rows within 2/4/8 cells of 64): top-1 = the heatmap's arg-max, top-%d = the nearest\n"
      "of the readout's %d peaks; strongest = how often the nearest peak is the strongest (of rows with a\n"
      "peak within 8 cells)\n",
      k, k);
  std::printf("%-26s top-1 @2    @4    @8 | top-%d @2    @4    @8 | strongest | sub-goal error\n", "", k);
  for (const DomainScores& d : domains) PrintDomain(d);
  if (j.contains("overlays")) std::printf("overlays: %s\n", j["overlays"].dump().c_str());
  return 0;
}

int RunAffordancePredict(const AffordanceArgs& a) {
  const std::string& npy = *a.features_npy;
  const Tensor features = LoadNpy(npy);
  if (features.dim() != 4 || features.size(2) != kFeatureGrid || features.size(3) != kFeatureGrid)
    G2P_FAIL(npy, ": shape ", ToString(features.shape()), ", expected (N, C, 16, 16)");
  affordance::RequireFinite(features, npy);
  Rng init(0, 1);
  affordance::AffordanceHeads heads(features.size(1), init);
  affordance::LoadHeads(heads, a.checkpoint);
  NoGradGuard no_grad;
  const affordance::HeadsOutput out = heads(Var(features));
  // Beyond the heatmap's cell count a K cannot mean anything. Finite features the heads overflow
  // on (far beyond what a backbone gives) would be written as NaN peaks, as if predicted: refused,
  // naming the first such row. Both before anything is written.
  const int k = a.k;
  const int64_t cells = out.heatmap.size(1) * out.heatmap.size(2);
  if (k < 1 || k > cells)
    throw UsageError("--k must be in [1, " + std::to_string(cells) + "] (the heatmap's cells), got " +
                     std::to_string(k));
  const Tensor peaks = TopKReadout(out.heatmap, k, affordance::kReadoutWindow, affordance::kReadoutNms).value();
  for (const Tensor& t : {out.heatmap.value(), out.subgoal.value(), peaks})
    if (const int64_t row = affordance::FirstNonFiniteRow(t); row >= 0)
      G2P_FAIL(npy, ": row ", row,
               " makes the heads' output non-finite (features far outside a backbone's range?); nothing written");
  const std::string& dir = *a.out;
  RefuseOverwritingInputs({dir + "/heatmap.npy", dir + "/subgoal.npy", dir + "/peaks.npy"}, {npy, a.checkpoint});
  fs::create_directories(dir);
  SaveNpy((fs::path(dir) / "heatmap.npy").string(), out.heatmap.value());
  SaveNpy((fs::path(dir) / "subgoal.npy").string(), out.subgoal.value());
  SaveNpy((fs::path(dir) / "peaks.npy").string(), peaks);
  std::printf("wrote %s/heatmap.npy (%lld, 64, 64), subgoal.npy (%lld, 9) and peaks.npy (%lld, %d, 3: u, v, s)\n",
              dir.c_str(), static_cast<long long>(features.size(0)), static_cast<long long>(features.size(0)),
              static_cast<long long>(features.size(0)), k);
  return 0;
}

int RunAffordance(const AffordanceArgs& a, const GivenOptions&) {
  if (!a.action) throw UsageError("affordance needs an action: eval or predict");
  const std::string& action = *a.action;
  if (action == "eval") return RunAffordanceEval(a);
  if (action == "predict") {
    if (!a.features_npy || !a.out) throw UsageError("affordance predict needs --features-npy F.npy and --out DIR");
    return RunAffordancePredict(a);
  }
  throw UsageError("affordance ACTION must be eval or predict, got '" + action + "'");
}

}  // namespace

std::vector<Command> AffordanceCommands() {
  return {BoundCommand<FeaturesArgs>(
              "features", "frozen-backbone feature caches of labelled gameplay frames (or of task-replica demos)",
              DeclareFeatures, RunFeatures),
          BoundCommand<PretrainArgs>("pretrain", "pre-train the affordance heads on a gameplay feature cache",
                                     DeclarePretrain, RunPretrain),
          BoundCommand<AffordanceArgs>("affordance",
                                       "evaluate (PCK, sub-goal errors, overlays) or run the affordance heads",
                                       DeclareAffordance, RunAffordance)};
}

G2P_REGISTER_COMMANDS(AffordanceCommands);

}  // namespace g2p::cli
