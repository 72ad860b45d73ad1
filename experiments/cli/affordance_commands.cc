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
#include "learners/affordance/pretrain.h"

namespace g2p::cli {
namespace {

namespace fs = std::filesystem;

// --backbone SPEC, with the --onnx-* options handed to the onnx kind only.
std::unique_ptr<Backbone> BackboneOption(const po::variables_map& vm) {
  const std::string spec = vm["backbone"].as<std::string>();
  BackboneOptions options;
  if (spec.rfind("onnx:", 0) == 0) {
    const auto mean = vm["onnx-mean"].as<std::vector<double>>(), std = vm["onnx-std"].as<std::vector<double>>();
    if (mean.size() != 3 || std.size() != 3) throw UsageError("--onnx-mean and --onnx-std take three values (R G B)");
    const auto text = [](const std::vector<double>& v) {
      std::ostringstream os;
      os.precision(17);
      os << v[0] << " " << v[1] << " " << v[2];
      return os.str();
    };
    options = {{"size", std::to_string(vm["onnx-size"].as<int>())},
               {"layout", vm["onnx-layout"].as<std::string>()},
               {"mean", text(mean)},
               {"std", text(std)}};
  }
  return MakeBackbone(spec, options);
}

int RunFeatures(const po::variables_map& vm) {
  const auto backbone = BackboneOption(vm);
  const std::string storage_name = vm.count("fp16") ? "f16" : vm["storage"].as<std::string>();
  if (storage_name != "auto" && storage_name != "f32" && storage_name != "f16")
    throw UsageError("--storage must be auto, f32 or f16, got '" + storage_name + "'");
  if (vm.count("fp16") && vm["storage"].as<std::string>() != "auto")
    throw UsageError("--fp16 is --storage f16: give one of them");
  std::optional<StorageType> storage;  // auto: the builder decides from the cache's size
  if (storage_name != "auto") storage = storage_name == "f16" ? StorageType::kF16 : StorageType::kF32;
  const std::string out = vm["out"].as<std::string>();
  int64_t n = 0;
  {  // the cache's folder must not hold what it is built from (its shards would land beside them)
    std::vector<std::string> inputs = Strings(vm, "demos");
    if (vm.count("labels")) inputs.push_back(vm["labels"].as<std::string>());
    std::error_code ec;
    for (const std::string& in : inputs)
      if (fs::exists(out, ec) && fs::exists(in, ec) && fs::equivalent(fs::absolute(in).parent_path(), out, ec))
        throw UsageError("--out " + out + " holds the input " + in + ": a feature cache goes in a folder of its own");
  }
  if (vm.count("demos") && (vm.count("labels") || vm.count("recordings")))
    throw UsageError("--demos (task replicas) and --labels/--recordings (gameplay) make different caches: give one");
  // An option of the other kind of cache would be ignored without a word: refused instead.
  const auto refuse = [&](const std::vector<std::string>& names, const std::string& why) {
    for (const std::string& name : names)
      if (vm.count(name) && !vm[name].defaulted()) throw UsageError("--" + name + " is " + why);
  };
  if (vm.count("demos"))
    refuse({"dr", "stride", "seed", "hands", "dr-hide-hands"},
           "for gameplay caches (--labels): a demos cache's frames are its demos' steps before each grasp "
           "(--lookback), not randomised");
  else
    refuse({"lookback"}, "for --demos: a gameplay cache takes the labels' lookback frames");
  const OutputLock lock = OutputLock::Folder(out);
  if (vm.count("demos")) {
    affordance::DemoFeatureOptions o;
    o.demos = vm["demos"].as<std::vector<std::string>>();
    RefuseRepeatedInputs(o.demos);
    o.out = out;
    o.storage = storage.value_or(StorageType::kF32);  // task-replica caches are small
    o.lookback_steps = vm["lookback"].as<int>();
    if (o.lookback_steps < 0) throw UsageError("--lookback must be ≥ 0 steps");
    n = affordance::BuildDemoFeatures(*backbone, o);
  } else if (vm.count("labels")) {
    affordance::GameFeatureOptions o;
    o.labels = vm["labels"].as<std::string>();
    o.recordings_dir = vm.count("recordings") ? vm["recordings"].as<std::string>() : "";
    o.out = out;
    o.variants = vm["dr"].as<int>();
    o.stride = vm["stride"].as<int>();
    o.seed = vm["seed"].as<uint64_t>();
    o.storage = storage;
    const std::string hands = vm["hands"].as<std::string>();
    if (hands != "drawn" && hands != "hidden") throw UsageError("--hands must be drawn or hidden, got '" + hands + "'");
    o.plain_hands = hands == "drawn";
    o.dr_hide_hands = vm["dr-hide-hands"].as<double>();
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

int RunPretrain(const po::variables_map& vm) {
  const std::string out = vm["out"].as<std::string>();
  RefuseOverwritingInputs({out, out + ".last.safetensors", out + ".jsonl"}, {vm["features"].as<std::string>()});
  // A task replica's cache holds contacts but no sub-goals and no play episodes: pre-training on
  // it would report a sub-goal error of 0 from no rows at all.
  RequireCacheKind(vm["features"].as<std::string>(), "gameplay", "--features");
  const OutputLock lock = FileOutput(out, "out");
  const affordance::CachedSet data = affordance::LoadCache(vm["features"].as<std::string>());
  affordance::PretrainOptions o;
  o.out = vm["out"].as<std::string>();
  o.steps = vm["steps"].as<int64_t>();
  o.batch = vm["batch"].as<int64_t>();
  o.lr = vm["lr"].as<double>();
  o.seed = vm["seed"].as<uint64_t>();
  o.eval_every = vm["eval-every"].as<int64_t>();
  o.subgoal_fit = vm["subgoal-fit"].as<std::string>();
  if (o.steps <= 0 || o.batch <= 0 || o.eval_every <= 0)
    throw UsageError("--steps, --batch and --eval-every must be positive");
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
  std::vector<affordance::RowScore> scores = affordance::ScoreRows(trained, set.features, set.targets, rows, k);
  d.object_unavailable = affordance::AttachObjectDistances(cache_dir, set, rows, scores);
  std::set<int64_t> episodes;
  for (const affordance::RowScore& s : scores) episodes.insert(s.episode);
  d.episodes = static_cast<int64_t>(episodes.size());
  d.trained = affordance::Summarise(scores, k);
  d.random = affordance::Evaluate(random, set.features, set.targets, rows, k);
  d.interval = affordance::BootstrapOverEpisodes(scores, k);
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

int RunAffordanceEval(const po::variables_map& vm) {
  const std::string ckpt = vm["checkpoint"].as<std::string>();
  RequireCacheKind(Required<std::string>(vm, "features", "for affordance eval"), "gameplay", "--features");
  const std::vector<std::string> targets = Strings(vm, "target");
  for (const std::string& t : targets) RequireCacheKind(t, "demos", "--target");
  RefuseRepeatedInputs(targets);
  const int k = vm["k"].as<int>();
  if (k < 1 || k > 64 * 64)
    throw UsageError("--k must be in [1, 4096] (the heatmap's cells), got " + std::to_string(k));
  const affordance::CachedSet game = affordance::LoadCache(vm["features"].as<std::string>());
  std::vector<int64_t> train, val;
  affordance::SplitByEpisode(game, affordance::PretrainOptions{}.val_fraction, &train, &val);
  Rng init(vm["seed"].as<uint64_t>(), 1);
  affordance::AffordanceHeads trained(game.features.channels(), init), random(game.features.channels(), init);
  affordance::LoadHeads(trained, ckpt);
  std::vector<DomainScores> domains = {
      ScoreDomain("held-out game episodes", trained, random, game, vm["features"].as<std::string>(), val, k)};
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
  if (vm.count("viz")) {
    const std::string dir = vm["viz"].as<std::string>();
    j["overlays"] = affordance::WriteOverlays(trained, game, val, vm["features"].as<std::string>(), dir, "game", 12, k);
  }
  if (vm.count("json")) {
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

int RunAffordancePredict(const po::variables_map& vm) {
  const Tensor features = LoadNpy(vm["features-npy"].as<std::string>());
  if (features.dim() != 4 || features.size(2) != kFeatureGrid || features.size(3) != kFeatureGrid)
    G2P_FAIL(vm["features-npy"].as<std::string>(), ": shape ", ToString(features.shape()), ", expected (N, C, 16, 16)");
  affordance::RequireFinite(features, vm["features-npy"].as<std::string>());
  Rng init(0, 1);
  affordance::AffordanceHeads heads(features.size(1), init);
  affordance::LoadHeads(heads, vm["checkpoint"].as<std::string>());
  NoGradGuard no_grad;
  const affordance::HeadsOutput out = heads(Var(features));
  // Beyond the heatmap's cell count a K cannot mean anything. Finite features the heads overflow
  // on (far beyond what a backbone gives) would be written as NaN peaks, as if predicted: refused,
  // naming the first such row. Both before anything is written.
  const int k = vm["k"].as<int>();
  const int64_t cells = out.heatmap.size(1) * out.heatmap.size(2);
  if (k < 1 || k > cells)
    throw UsageError("--k must be in [1, " + std::to_string(cells) + "] (the heatmap's cells), got " +
                     std::to_string(k));
  const Tensor peaks = TopKReadout(out.heatmap, k, affordance::kReadoutWindow, affordance::kReadoutNms).value();
  for (const Tensor& t : {out.heatmap.value(), out.subgoal.value(), peaks})
    if (const int64_t row = affordance::FirstNonFiniteRow(t); row >= 0)
      G2P_FAIL(vm["features-npy"].as<std::string>(), ": row ", row,
               " makes the heads' output non-finite (features far outside a backbone's range?); nothing written");
  const std::string dir = vm["out"].as<std::string>();
  RefuseOverwritingInputs({dir + "/heatmap.npy", dir + "/subgoal.npy", dir + "/peaks.npy"},
                          {vm["features-npy"].as<std::string>(), vm["checkpoint"].as<std::string>()});
  fs::create_directories(dir);
  SaveNpy((fs::path(dir) / "heatmap.npy").string(), out.heatmap.value());
  SaveNpy((fs::path(dir) / "subgoal.npy").string(), out.subgoal.value());
  SaveNpy((fs::path(dir) / "peaks.npy").string(), peaks);
  std::printf("wrote %s/heatmap.npy (%lld, 64, 64), subgoal.npy (%lld, 9) and peaks.npy (%lld, %d, 3: u, v, s)\n",
              dir.c_str(), static_cast<long long>(features.size(0)), static_cast<long long>(features.size(0)),
              static_cast<long long>(features.size(0)), k);
  return 0;
}

int RunAffordance(const po::variables_map& vm) {
  if (!vm.count("action")) throw UsageError("affordance needs an action: eval or predict");
  const std::string action = vm["action"].as<std::string>();
  if (action == "eval") return RunAffordanceEval(vm);
  if (action == "predict") {
    if (!vm.count("features-npy") || !vm.count("out"))
      throw UsageError("affordance predict needs --features-npy F.npy and --out DIR");
    return RunAffordancePredict(vm);
  }
  throw UsageError("affordance ACTION must be eval or predict, got '" + action + "'");
}

}  // namespace

std::vector<Command> AffordanceCommands() {
  return {
      {"features", "frozen-backbone feature caches of labelled gameplay frames (or of task-replica demos)",
       [](po::options_description& d, po::positional_options_description&) {
         d.add_options()("backbone", po::value<std::string>()->default_value("embedded"),
                         "image backbone: embedded, learned[:WEIGHTS], npy:F.npy, onnx:M.onnx")(
             "labels", po::value<std::string>(), "g2p.labels/1 file (recordings beside it, or --recordings)")(
             "recordings", po::value<std::string>(), "folder of the labels' recordings")(
             "demos", po::value<std::vector<std::string>>()->multitoken(), "robomimic-layout demos files")(
             "out", po::value<std::string>()->required(), "cache folder (resumed if it exists)")(
             "dr", po::value<int>()->default_value(0), "domain-randomised variants per frame")(
             "stride", po::value<int>()->default_value(2), "every stride-th labelled frame")(
             "lookback", po::value<int>()->default_value(30),
             "demos: the steps before each grasp whose frames are cached (30: Eq. 1's 1.5 s at 20 Hz)")(
             "seed", po::value<uint64_t>()->default_value(0), "domain-randomisation seed")(
             "hands", po::value<std::string>()->default_value("drawn"),
             "gameplay: drawn or hidden in the plain frames (hidden measures how much the heads rely on them)")(
             "dr-hide-hands", po::value<double>()->default_value(0.0),
             "gameplay: fraction of the DR variants rendered without the hands (embodiment augmentation)")(
             "storage", po::value<std::string>()->default_value("auto"),
             "features as f32, f16, or auto (gameplay: f16 beyond 2 GiB of f32)")(
             "fp16", "store features as float16 (= --storage f16)")("onnx-size", po::value<int>()->default_value(224),
                                                                    "onnx: square input side")(
             "onnx-mean",
             po::value<std::vector<double>>()->multitoken()->default_value({123.675, 116.28, 103.53}, "ImageNet"),
             "onnx: per-channel mean on 0-255 RGB")(
             "onnx-std",
             po::value<std::vector<double>>()->multitoken()->default_value({58.395, 57.12, 57.375}, "ImageNet"),
             "onnx: per-channel std on 0-255 RGB")("onnx-layout", po::value<std::string>()->default_value("tokens"),
                                                   "onnx: nchw or tokens");
       },
       RunFeatures},
      {"pretrain", "pre-train the affordance heads on a gameplay feature cache",
       [](po::options_description& d, po::positional_options_description&) {
         d.add_options()("features", po::value<std::string>()->required(), "gameplay feature cache")(
             "out", po::value<std::string>()->required(), "best checkpoint (and OUT.last.safetensors, OUT.jsonl)")(
             "steps", po::value<int64_t>()->default_value(2000), "optimiser steps")(
             "batch", po::value<int64_t>()->default_value(64), "samples per step")(
             "lr", po::value<double>()->default_value(1e-3), "peak learning rate (AdamW, warm-up + cosine)")(
             "seed", po::value<uint64_t>()->default_value(0), "initialisation and batches")(
             "eval-every", po::value<int64_t>()->default_value(200), "validation interval, steps")(
             "subgoal-fit", po::value<std::string>()->default_value("from_mean"),
             "from_mean (the sub-goal head starts at the training mean, kept at its own best validation) or joint "
             "(random start, kept with the contact head)");
       },
       RunPretrain},
      {"affordance", "evaluate (PCK, sub-goal errors, overlays) or run the affordance heads",
       [](po::options_description& d, po::positional_options_description& p) {
         d.add_options()("action", po::value<std::string>(), "eval or predict")(
             "checkpoint", po::value<std::string>()->required(), "heads checkpoint (.safetensors)")(
             "features", po::value<std::string>(), "gameplay feature cache (eval: its validation episodes)")(
             "target", po::value<std::vector<std::string>>()->multitoken(),
             "eval: task-replica feature caches (g2p features --demos), each reported under its folder's name")(
             "features-npy", po::value<std::string>(), "predict: features [N, C, 16, 16] as .npy")(
             "out", po::value<std::string>(), "predict: folder for heatmap.npy and subgoal.npy")(
             "viz", po::value<std::string>(), "eval: write overlay pictures here")(
             "k", po::value<int>()->default_value(affordance::kReadoutPeaks),
             "readout peaks per heatmap (eval: top-K PCK; K = 1 is an ablation)")(
             "seed", po::value<uint64_t>()->default_value(0), "seed of the random-init comparison")("json",
                                                                                                    "print JSON");
         p.add("action", 1);
       },
       RunAffordance},
  };
}

G2P_REGISTER_COMMANDS(AffordanceCommands);

}  // namespace g2p::cli
