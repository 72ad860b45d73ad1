// `g2p reproduce --profile quick`: the chain built so far on small defaults, ending in a table
// and pictures. play → extract → features (with and without domain randomisation) → pre-train
// (both, the same budget) → scripted demos of the six task replicas → their features → evaluation
// on held-out game episodes and task-replica frames against random initialisation and the image
// centre → overlays. Every stage skips work whose output exists (caches and pre-training resume),
// so an interrupted run continues; results carry the profile's config hash.
#include <sys/resource.h>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>

#include "core/data/backbone/backbone.h"
#include "core/random/rng.h"
#include "core/util/check.h"
#include "core/util/hash.h"
#include "experiments/affordance/cache_frames.h"
#include "experiments/affordance/features_builder.h"
#include "experiments/affordance/overlays.h"
#include "experiments/cli/command.h"
#include "experiments/cli/options.h"
#include "experiments/pipeline/stages.h"
#include "learners/affordance/pretrain.h"

namespace g2p::cli {
namespace {

namespace fs = std::filesystem;

struct Profile {
  std::string name;
  int players = 4;
  double minutes = 3;
  int stride = 3, dr = 1, demos_per_task = 8;
  int64_t steps = 500, batch = 32;
  uint64_t seed = 0;
  nlohmann::json Json() const {
    return {{"profile", name},   {"players", players}, {"minutes", minutes},
            {"stride", stride},  {"dr", dr},           {"demos_per_task", demos_per_task},
            {"steps", steps},    {"batch", batch},     {"seed", seed},
            {"palms", "refined"}};
  }
};

Profile FindProfile(const std::string& name) {
  if (name == "quick") return Profile{"quick"};
  if (name == "smoke") return Profile{"smoke", 2, 0.75, 4, 1, 2, 30, 16, 0};  // the test suite's: seconds
  if (name == "full") return Profile{"full", 6, 10, 2, 1, 20, 3000, 64, 0};   // an hour of play
  // The paper's 10 hours of play (20 players × 30 min) on the full profile's step budget: more
  // and more varied data for the same number of updates, so the two profiles compare data, not compute.
  if (name == "paper") return Profile{"paper", 20, 30, 2, 1, 20, 3000, 64, 0};
  throw UsageError("unknown profile '" + name +
                   "'. Available: quick (minutes), full (an hour of play; about half an hour), paper (10 hours of "
                   "play; hours), smoke (seconds)");
}

// Wall time, CPU time and the process's peak RSS so far at the end of each stage, for the results
// (the 10-hour profile is judged by where its time goes; RSS is a running maximum, not per stage).
class Clock {
 public:
  void Stage(const std::string& key, const std::string& what) {
    Close();
    std::cerr << "[" << static_cast<int>(Seconds()) << " s] " << what << "\n";
    open_ = {key, Seconds(), CpuSeconds()};
  }
  double Seconds() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  // Closes the running stage and returns every stage's figures, in order.
  nlohmann::json Stages() {
    Close();
    return stages_;
  }

 private:
  struct Open {
    std::string key;
    double wall = 0, cpu = 0;
  };
  static rusage Usage() {
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    return u;
  }
  static double CpuSeconds() {
    const rusage u = Usage();
    return u.ru_utime.tv_sec + u.ru_stime.tv_sec + 1e-6 * (u.ru_utime.tv_usec + u.ru_stime.tv_usec);
  }
  void Close() {
    if (open_.key.empty()) return;
    stages_.push_back({{"stage", open_.key},
                       {"wall_s", Seconds() - open_.wall},
                       {"cpu_s", CpuSeconds() - open_.cpu},
                       {"peak_rss_mb_so_far", Usage().ru_maxrss / 1024.0}});  // kilobytes on Linux
    open_ = {};
  }
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  Open open_;
  nlohmann::json stages_ = nlohmann::json::array();
};

std::vector<std::string> Recordings(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == ".h5" && e.path().filename().string().rfind("kitchen_", 0) == 0)
      out.push_back(e.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

bool IsBaseline(const std::string& row) {
  return row == "image centre" || row == "object centroid";
}

// The heads' metrics on `rows` of a cache, with the nearest-object-centroid distances of the
// same frames when the cache's sources still have them (its PCK is then NearestObjectBaseline's).
affordance::AffordanceMetrics ScoredWithObjects(const affordance::AffordanceHeads& heads,
                                                const affordance::CachedSet& set, const std::string& cache_dir,
                                                const std::vector<int64_t>& rows) {
  std::vector<affordance::RowScore> scores = affordance::ScoreRows(heads, set.features, set.targets, rows);
  const std::string why = affordance::AttachObjectDistances(cache_dir, set, rows, scores);
  if (!why.empty())
    std::fprintf(stderr, "object-centroid baseline of %s not available: %s\n", cache_dir.c_str(), why.c_str());
  return affordance::Summarise(scores);
}

// 1–2. Play (unless the recordings are there) and extract; the labels beside the recordings.
pipeline::ExtractResult PlayAndExtract(const Profile& p, const std::string& rec_dir, Clock& clock) {
  if (!fs::exists(rec_dir) || Recordings(rec_dir).size() != static_cast<size_t>(p.players)) {
    clock.Stage("play",
                "play: " + std::to_string(p.players) + " players × " + std::to_string(p.minutes).substr(0, 4) + " min");
    pipeline::Play({p.players, p.minutes, p.seed, rec_dir, "", ""});
  }
  clock.Stage("extract", "extract: grasp intervals, Eq. 1 contacts, Eq. 2 sub-goals");
  // The palms refined as `g2p extract` and the registry do by default (the profile's hash says so).
  pipeline::ExtractResult x = pipeline::Extract(Recordings(rec_dir), GraspConfig{}, true);
  WriteLabels(rec_dir + "/labels.h5", x.labels);
  return x;
}

void ShowPretrainProgress(const affordance::PretrainProgress& s) {
  if (s.step % 25 != 0 && s.step != s.steps) return;
  char line[120];
  std::snprintf(line, sizeof line, "  step %lld/%lld loss %.3f val PCK@8 %s ", static_cast<long long>(s.step),
                static_cast<long long>(s.steps), s.loss,
                s.val_pck8 < 0 ? "-" : (std::to_string(100 * s.val_pck8).substr(0, 4) + "%").c_str());
  ShowProgress(line);
}

// 4. Pre-training with and without domain randomisation, on the same budget.
struct Pretrained {
  affordance::PretrainOptions options;
  affordance::PretrainResult with_dr, without_dr;
};

Pretrained PretrainBoth(const Profile& p, const std::string& dir, const affordance::CachedSet& plain_set,
                        const affordance::CachedSet& dr_set, Clock& clock) {
  Pretrained r;
  r.options.steps = p.steps;
  r.options.batch = p.batch;
  r.options.eval_every = std::max<int64_t>(50, p.steps / 5);
  r.options.seed = p.seed;
  clock.Stage("pretrain_dr", "pretrain: with domain randomisation");
  r.options.out = dir + "/heads_dr.safetensors";
  r.with_dr = affordance::Pretrain(dr_set, r.options, ShowPretrainProgress);
  EndProgress();
  clock.Stage("pretrain_plain", "pretrain: without domain randomisation (same steps and batch)");
  r.options.out = dir + "/heads_plain.safetensors";
  r.without_dr = affordance::Pretrain(plain_set, r.options, ShowPretrainProgress);
  EndProgress();
  return r;
}

// 5. Scripted demos of every task replica (those not yet written) and their feature cache.
std::string TaskReplicaFeatures(const Profile& p, const std::string& dir, const Backbone& backbone, Clock& clock) {
  clock.Stage("demos", "demos: " + std::to_string(p.demos_per_task) + " scripted per task replica");
  affordance::DemoFeatureOptions o;
  for (const auto& t : tasks::Tasks()) {
    const std::string f = dir + "/demos/" + t->name() + ".h5";
    fs::create_directories(dir + "/demos");
    if (!fs::exists(f)) pipeline::ScriptedDemos(*t, p.demos_per_task, 100000 + p.seed, f);
    o.demos.push_back(f);
  }
  o.out = dir + "/features_tasks";
  affordance::BuildDemoFeatures(backbone, o);
  return o.out;
}

struct Row {
  std::string name;
  affordance::AffordanceMetrics game, tasks;
};

// 6. Each predictor's metrics on the held-out game rows (`val`) and every task-replica row.
std::vector<Row> EvaluationRows(const affordance::AffordanceHeads& dr_heads,
                                const affordance::AffordanceHeads& plain_heads,
                                const affordance::AffordanceHeads& random, const affordance::CachedSet& game,
                                const std::string& game_dir, const std::vector<int64_t>& val,
                                const affordance::CachedSet& target, const std::string& target_dir,
                                const std::vector<int64_t>& all_target) {
  std::vector<Row> rows = {{"pre-trained, DR", ScoredWithObjects(dr_heads, game, game_dir, val),
                            ScoredWithObjects(dr_heads, target, target_dir, all_target)},
                           {"pre-trained, no DR", affordance::Evaluate(plain_heads, game.features, game.targets, val),
                            affordance::Evaluate(plain_heads, target.features, target.targets, all_target)},
                           {"random init", affordance::Evaluate(random, game.features, game.targets, val),
                            affordance::Evaluate(random, target.features, target.targets, all_target)}};
  rows.push_back({"image centre", affordance::CentreBaseline(rows[0].game), affordance::CentreBaseline(rows[0].tasks)});
  // What finding the object alone reaches (over the rows whose frames have object centroids).
  if (rows[0].game.object_rows > 0 && rows[0].tasks.object_rows > 0)
    rows.push_back({"object centroid", affordance::NearestObjectBaseline(rows[0].game),
                    affordance::NearestObjectBaseline(rows[0].tasks)});
  return rows;
}

nlohmann::json AffordanceJson(const std::vector<Row>& rows) {
  nlohmann::json out;
  for (const Row& r : rows) {
    nlohmann::json& j = out[r.name];
    j = {{"game_pck2", r.game.pck2},
         {"game_pck8", r.game.pck8},
         {"tasks_pck2", r.tasks.pck2},
         {"tasks_pck8", r.tasks.pck8}};
    if (!IsBaseline(r.name)) {  // a baseline of one point, no peaks and no sub-goal
      j["k"] = r.tasks.k, j["game_topk_pck8"] = r.game.topk_pck8, j["tasks_topk_pck8"] = r.tasks.topk_pck8;
      j["subgoal_position_error_m"] = r.game.position_error_m;
      j["subgoal_rotation_error_deg"] = r.game.rotation_error_deg;
    }
  }
  return out;
}

// 7. The table on stdout.
void PrintSummary(const Profile& p, const std::string& dir, const std::string& hash, double seconds,
                  const pipeline::ExtractResult& x, const int64_t samples[3], const std::vector<Row>& rows,
                  const Pretrained& pre) {
  std::printf("\ng2p reproduce --profile %s (config %s), %.1f min\n", p.name.c_str(), hash.c_str(), seconds / 60);
  std::printf(
      "gameplay: %d players × %.0f min; %d grasps kept; vs /truth: interval recall %.3f, precision %.3f, "
      "contact PCK@2 %.1f%%\n",
      p.players, p.minutes, x.counts.kept, x.intervals.recall(), x.intervals.precision(), 100 * x.contacts.pck());
  std::printf("features: %lld game samples (%lld with DR), %lld task-replica samples; held-out game rows %lld\n\n",
              static_cast<long long>(samples[0]), static_cast<long long>(samples[1]),
              static_cast<long long>(samples[2]), static_cast<long long>(rows[0].game.contacts));
  std::printf("contact PCK (%%)          held-out game          task replicas      sub-goal (game)\n");
  std::printf("                         @2     @4     @8      @2     @4     @8\n");
  for (const Row& r : rows) {
    std::printf("  %-20s %5.1f  %5.1f  %5.1f   %5.1f  %5.1f  %5.1f", r.name.c_str(), 100 * r.game.pck2,
                100 * r.game.pck4, 100 * r.game.pck8, 100 * r.tasks.pck2, 100 * r.tasks.pck4, 100 * r.tasks.pck8);
    if (!IsBaseline(r.name))
      std::printf("   %5.0f mm %5.1f°", 1000 * r.game.position_error_m, r.game.rotation_error_deg);
    std::printf("\n");
  }
  if (rows.back().name != "object centroid")
    std::printf("  %-20s not available (the sources' object centroids are missing)\n", "object centroid");
  if (pre.with_dr.samples_per_s > 0)
    std::printf("\npre-training throughput from the cache: %.0f samples/s (batch %lld)\n", pre.with_dr.samples_per_s,
                static_cast<long long>(p.batch));
  else
    std::printf("\npre-training: resumed from finished checkpoints (delete %s to train again)\n", dir.c_str());
  std::printf("pictures: %s/overlays/ (game_*.png, tasks_*.png)\nresults: %s/results.json\n", dir.c_str(), dir.c_str());
}

struct ReproduceArgs {
  std::string profile = "quick", out = "runs";
  uint64_t seed = 0;
};

void DeclareReproduce(OptionBinder& o, ReproduceArgs& a) {
  o.Add("profile", &a.profile,
        "quick (minutes), full (an hour of play; about half an hour), paper (10 hours of play) or smoke (seconds)")
      .Add("out", &a.out, "results go to OUT/PROFILE[_seedS]")
      .Add("seed", &a.seed, "play, domain randomisation, initialisation, demos");
}

int RunReproduce(const ReproduceArgs& a, const GivenOptions&) {
  Profile p = FindProfile(a.profile);
  p.seed = a.seed;
  const std::string dir = a.out + "/" + p.name + (p.seed ? "_seed" + std::to_string(p.seed) : "");
  const std::string hash = HashHex(p.Json().dump());
  fs::create_directories(dir);
  Clock clock;
  const auto backbone = MakeEmbeddedBackbone();
  const pipeline::ExtractResult x = PlayAndExtract(p, dir + "/recordings", clock);
  // 3. Features: plain and domain-randomised.
  clock.Stage("features", "features: embedded backbone on re-rendered labelled frames");
  affordance::GameFeatureOptions plain;
  plain.labels = dir + "/recordings/labels.h5";
  plain.out = dir + "/features_plain";
  plain.stride = p.stride;
  plain.seed = p.seed;
  affordance::GameFeatureOptions randomised = plain;
  randomised.out = dir + "/features_dr";
  randomised.variants = p.dr;
  affordance::BuildGameFeatures(*backbone, plain);
  affordance::BuildGameFeatures(*backbone, randomised);
  const affordance::CachedSet plain_set = affordance::LoadCache(plain.out),
                              dr_set = affordance::LoadCache(randomised.out);
  const Pretrained pre = PretrainBoth(p, dir, plain_set, dr_set, clock);
  const std::string target_dir = TaskReplicaFeatures(p, dir, *backbone, clock);
  const affordance::CachedSet target = affordance::LoadCache(target_dir);
  clock.Stage("evaluate", "evaluate");
  std::vector<int64_t> train, val, all_target;
  affordance::SplitByEpisode(plain_set, pre.options.val_fraction, &train, &val);
  for (int64_t i = 0; i < target.targets.size(0); ++i) all_target.push_back(i);
  Rng init(p.seed, 1);
  affordance::AffordanceHeads dr_heads(backbone->channels(), init), plain_heads(backbone->channels(), init);
  Rng other(p.seed + 1, 1);
  affordance::AffordanceHeads random(backbone->channels(), other);
  affordance::LoadHeads(dr_heads, dir + "/heads_dr.safetensors");
  affordance::LoadHeads(plain_heads, dir + "/heads_plain.safetensors");
  const std::vector<Row> rows =
      EvaluationRows(dr_heads, plain_heads, random, plain_set, plain.out, val, target, target_dir, all_target);
  const nlohmann::json game_pics = affordance::WriteOverlays(dr_heads, plain_set, val, plain.out, dir + "/overlays",
                                                             "game", 6, affordance::kReadoutPeaks);
  const nlohmann::json task_pics = affordance::WriteOverlays(dr_heads, target, all_target, target_dir,
                                                             dir + "/overlays", "tasks", 6, affordance::kReadoutPeaks);
  nlohmann::json results = {{"config", p.Json()}, {"config_hash", hash}, {"seconds", clock.Seconds()}};
  results["extraction"] = {{"recall", x.intervals.recall()},
                           {"precision", x.intervals.precision()},
                           {"contact_pck2", x.contacts.pck()},
                           {"grasps", x.counts.kept}};
  results["affordance"] = AffordanceJson(rows);
  results["pretrain_samples_per_s"] = {{"dr", pre.with_dr.samples_per_s}, {"plain", pre.without_dr.samples_per_s}};
  results["overlays"] = {{"game", game_pics}, {"tasks", task_pics}};
  results["stages"] = clock.Stages();
  std::ofstream(dir + "/results.json") << results.dump(2) << "\n";
  const int64_t samples[3] = {plain_set.targets.size(0), dr_set.targets.size(0), target.targets.size(0)};
  PrintSummary(p, dir, hash, clock.Seconds(), x, samples, rows, pre);
  return 0;
}

}  // namespace

Command ReproduceCommand() {
  return BoundCommand<ReproduceArgs>("reproduce", "run the pipeline end to end on a profile and report (the main job)",
                                     DeclareReproduce, RunReproduce);
}

G2P_REGISTER_COMMANDS(ReproduceCommand);

}  // namespace g2p::cli
