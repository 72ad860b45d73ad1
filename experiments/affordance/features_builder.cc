// Feature caches from gameplay labels and from robot demos.
#include "experiments/affordance/features_builder.h"

#include <cstdio>
#include <filesystem>
#include <mutex>
#include <nlohmann/json.hpp>

#include "core/data/gameplay/affordance_labels.h"
#include "core/data/io/demos.h"
#include "core/data/io/recording.h"
#include "core/io/file_hash.h"
#include "core/io/npy.h"
#include "core/parallel/parallel.h"
#include "core/tensor/allocator.h"
#include "core/util/check.h"
#include "core/util/identity.h"
#include "core/util/registry.h"
#include "experiments/affordance/domain_randomization.h"
#include "learners/affordance/feature_cache.h"
#include "sim_bullet/kitchen/replay.h"

namespace g2p::affordance {
namespace {

namespace fs = std::filesystem;
constexpr int kRender = 128;

// Whether a listed shard's two files are there and hold what the index says: its rows, the
// cache's channels and grid, the sizes their headers promise (a truncated file fails that).
bool ShardIntact(const std::string& dir, const CacheIndex& x, const CacheIndex::Shard& s) {
  try {
    const NpyLayout f = ReadNpyLayout((fs::path(dir) / s.features).string());
    const NpyLayout t = ReadNpyLayout((fs::path(dir) / s.targets).string());
    return f.shape == Shape{s.rows, x.channels, x.grid, x.grid} && t.shape == Shape{s.rows, kTargetColumns};
  } catch (const Error&) {
    return false;
  }
}

// A resumed build trusts no listed shard it cannot read as listed (deleted, truncated or reshaped
// since): the index keeps the shards before the first such one and the build goes on from there,
// as from an interruption, so the shards keep their order and their names.
void DropDamagedShards(const std::string& dir, CacheIndex& x) {
  for (size_t i = 0; i < x.shards.size(); ++i) {
    if (ShardIntact(dir, x, x.shards[i])) continue;
    std::fprintf(stderr, "%s: shard %s is missing or damaged; the cache is made again from it (%zu shards kept)\n",
                 dir.c_str(), x.shards[i].key.c_str(), i);
    x.shards.resize(i);
    WriteCacheIndex(dir, x);
    return;
  }
}

// Opens (resuming) or creates the cache at dir; refuses a cache made otherwise. settings =
// {"identity": what made it (settings and inputs by content: compared), "sources": where the
// inputs were (paths, for overlays: not compared, so a moved folder is the same cache)}.
CacheIndex OpenCache(const std::string& dir, const Backbone& backbone, StorageType storage,
                     const nlohmann::json& settings) {
  fs::create_directories(dir);
  if (CacheExists(dir)) {
    CacheIndex x = ReadCacheIndex(dir);
    const auto stored = nlohmann::json::parse(x.settings, nullptr, false);
    const nlohmann::json stored_identity = stored.is_object() ? stored.value("identity", nlohmann::json()) : nullptr;
    if (stored_identity != settings["identity"] || x.backbone != backbone.name()) {
      std::vector<std::string> differs = JsonIdentityDifferences(settings["identity"], stored_identity);
      if (x.backbone != backbone.name())
        differs.insert(differs.begin(), "backbone: " + backbone.name() + " here, " + x.backbone + " there");
      G2P_FAIL(dir,
               ": holds a feature cache made with other settings or inputs; it differs in: ", JoinNames(differs, "; "),
               ". Use another --out or remove it");
    }
    x.complete = false;  // until this build has finished what it resumes
    DropDamagedShards(dir, x);
    return x;
  }
  CacheIndex x;
  x.backbone = backbone.name();
  x.channels = backbone.channels();
  x.storage = storage;
  x.settings = settings.dump();
  return x;
}

// The rows of the shard listed under `key`, −1 when there is none.
int64_t ShardRowsOf(const CacheIndex& x, const std::string& key) {
  for (const auto& s : x.shards)
    if (s.key == key) return s.rows;
  return -1;
}

bool HasShard(const CacheIndex& x, const std::string& key) {
  return ShardRowsOf(x, key) >= 0;
}

int EpisodeId(CacheIndex& x, const std::string& name) {
  for (size_t i = 0; i < x.episodes.size(); ++i)
    if (x.episodes[i] == name) return static_cast<int>(i);
  x.episodes.push_back(name);
  return static_cast<int>(x.episodes.size()) - 1;
}

std::vector<int32_t> WallAndFloorIds(const kitchen::Layout& l) {
  std::vector<int32_t> ids;
  for (size_t k = 0; k < l.fixtures.size(); ++k)
    if (l.fixtures[k].name == "floor" || l.fixtures[k].name.rfind("wall", 0) == 0)
      ids.push_back(1000 + static_cast<int32_t>(k));
  return ids;
}

// The recording under a label's name must be the one it was extracted from (by content, length
// and seed): a shorter recording would be rendered at frames it does not have, another session's
// at the wrong scenes. Labels of an older g2p carry no identity, so nothing shows which recordings
// they belong to (a length check passes another session's recording of the same length): they
// are refused, to be extracted again. All before the cache is opened, so nothing is written.
void CheckRecording(const std::string& labels_path, const Labels& labels, uint32_t rec, const std::string& path,
                    const std::string& content) {
  const RecordingSummary r = ReadRecordingSummary(path);
  if (labels.sources.empty())
    G2P_FAIL(labels_path, ": has no /recordings_content (labels of an older g2p name no recording's identity), so ",
             path, " cannot be checked to be the recording they were extracted from: re-run g2p extract on it");
  const RecordingIdentity& want = labels.sources[rec];
  if (content != want.content)
    G2P_FAIL(path, ": is not the recording ", labels_path, " was extracted from (content ", content, ", the labels' ",
             want.content, "; ", want.frames, " frames, seed ", want.seed, "): re-run g2p extract on it");
  if (want.frames != r.frames || want.seed != r.seed)
    G2P_FAIL(labels_path, ": /recordings_frames, /recordings_seed: row ", rec, " says ", want.frames,
             " frames and seed ", want.seed, "; ", path, " has ", r.frames, " frames and seed ", r.seed);
  for (const FrameLabel& f : labels.frames)
    if (f.recording == rec && f.frame >= r.frames)
      G2P_FAIL(labels_path, ": /frames/frame: frame ", f.frame, " lies beyond ", path, " (", r.frames,
               " frames): the labels were extracted from another recording");
}

// Rows per shard: a recording × variant is written in shards of at most 128 MiB of float32
// features (at least 256 rows), so a build holds one shard, not a whole recording, whatever the
// backbone's width or the recording's length.
int64_t ShardRows(int64_t channels) {
  return std::max<int64_t>(256, (int64_t{128} << 20) / (channels * kFeatureGrid * kFeatureGrid * 4));
}

// The frames each recording contributes, in the labels' order: every stride-th valid one.
std::vector<std::vector<const FrameLabel*>> SelectedFrames(const Labels& labels, int stride) {
  std::vector<std::vector<const FrameLabel*>> frames(labels.recordings.size());
  std::vector<int64_t> seen(labels.recordings.size(), 0);
  for (const FrameLabel& f : labels.frames)
    if (f.valid && f.recording < frames.size() && seen[f.recording]++ % stride == 0) frames[f.recording].push_back(&f);
  return frames;
}

StorageType AutoStorage(const std::vector<std::vector<const FrameLabel*>>& frames, const GameFeatureOptions& o,
                        const Backbone& backbone) {
  int64_t rows = 0;
  for (const auto& f : frames) rows += static_cast<int64_t>(f.size()) * (1 + o.variants);
  const int64_t bytes = rows * backbone.channels() * kFeatureGrid * kFeatureGrid * 4;
  return bytes > o.auto_f16_bytes ? StorageType::kF16 : StorageType::kF32;
}

// The cache's settings: its inputs by content, not by path (a moved folder is still the same
// cache, an edited labels file or recording is not), each recording checked against its labels.
nlohmann::json GameCacheSettings(const GameFeatureOptions& o, const Labels& labels, const std::string& rec_dir) {
  nlohmann::json recordings = nlohmann::json::object();
  for (size_t rec = 0; rec < labels.recordings.size(); ++rec) {
    const std::string& name = labels.recordings[rec];
    const fs::path path = fs::path(rec_dir) / name;
    if (!fs::is_regular_file(path))
      G2P_FAIL(o.labels, ": its recording ", name, " is not in ", rec_dir.empty() ? "." : rec_dir,
               o.recordings_dir.empty() ? " (the labels' folder; --recordings DIR says where the recordings are)"
                                        : " (--recordings)");
    recordings[name] = FileContentHash(path.string());
    CheckRecording(o.labels, labels, static_cast<uint32_t>(rec), path.string(), recordings[name]);
  }
  nlohmann::json settings = {
      {"kind", "gameplay"},
      {"identity",
       {{"labels_content", FileContentHash(o.labels)},
        {"recordings_content", recordings},
        {"variants", o.variants},
        {"stride", o.stride},
        {"seed", o.seed},
        {"image", kRender}}},
      {"sources", {{"labels", fs::absolute(o.labels).string()}, {"recordings_dir", fs::absolute(rec_dir).string()}}}};
  // The hand switches only when set: caches made with the defaults keep the identity they had.
  if (!o.plain_hands) settings["identity"]["plain_hands"] = false;
  if (o.dr_hide_hands > 0) settings["identity"]["dr_hide_hands"] = o.dr_hide_hands;
  return settings;
}

// One row's targets: the contact in image fractions, its grasp's sub-goal, where the row came from.
void FillTargets(const Labels& labels, const FrameLabel& f, int episode, int variant, float* t) {
  const GraspLabel& g = labels.grasps[f.grasp];
  t[kU] = f.u / static_cast<float>(labels.image_width);
  t[kV] = f.v / static_cast<float>(labels.image_height);
  t[kContactValid] = 1;
  std::copy(g.subgoal.begin(), g.subgoal.end(), t + kSubgoal);
  t[kSubgoalValid] = f.frame <= g.t_c ? 1.0f : 0.0f;  // the sub-goal is predicted before contact
  t[kEpisode] = static_cast<float>(episode);
  t[kFrame] = static_cast<float>(f.frame);
  t[kVariant] = static_cast<float>(variant);
}

// One recording's rows: its selected frames rendered from its replay (variant 0 plain, others
// domain-randomised) through an image backbone, or a row backbone's rows, and labelled.
struct RecordingRows {
  const Backbone& backbone;
  const GameFeatureOptions& o;
  const Labels& labels;
  bool rendered;  // false: the backbone's rows
  uint32_t rec;
  const std::vector<const FrameLabel*>& frames;
  int64_t first_row;  // a row backbone's row of this recording's first frame
  Recording recording;
  std::unique_ptr<kitchen::Replay> replay;  // loaded by the first shard that renders
  std::vector<int32_t> walls;

  void Load(const std::string& path) {
    if (replay || !rendered) return;
    recording = ReadRecording(path);
    replay = std::make_unique<kitchen::Replay>(recording);
    walls = WallAndFloorIds(kitchen::FindLayout(recording.scene));
  }

  // Frame f's features under `variant` into out [C·16·16].
  void Features(const FrameLabel& f, int64_t i, int variant, render::Rasterizer& raster, render::Frame& frame,
                float* out) const {
    const int64_t per = backbone.channels() * kFeatureGrid * kFeatureGrid;
    if (!rendered) {
      std::copy_n(backbone.Row(first_row + i), per, out);
      return;
    }
    // Each (recording, frame, variant) draws from its own stream: any thread order, same cache.
    Rng rng(o.seed, (static_cast<uint64_t>(rec) << 40) ^ (static_cast<uint64_t>(f.frame) << 8) ^ variant);
    const render::Lighting light = variant == 0 ? render::Lighting{} : RandomLighting(rng);
    // Its own stream, drawn only when asked, so caches without the switch are unchanged.
    const bool hands =
        variant == 0 ? o.plain_hands : !(o.dr_hide_hands > 0 && rng.Fork(0x68616e64).Bernoulli(o.dr_hide_hands));
    raster.Render(replay->Scene(f.frame, hands), replay->Camera(f.frame, kRender, kRender), light, frame,
                  {0.6f, 0.7f, 0.8f});
    if (variant > 0) {
      RandomBackground(frame, walls, rng);
      ColourJitter(frame, rng);
    }
    const Tensor x = backbone.Features(frame.rgb.data(), frame.width, frame.height);
    std::copy(x.data(), x.data() + per, out);
  }

  // Rows [lo, lo + n) of the recording's frames under `variant`.
  void Shard(int64_t lo, int64_t n, int variant, int episode, Tensor& features, Tensor& targets) const {
    const int64_t per = backbone.channels() * kFeatureGrid * kFeatureGrid;
    features = Tensor::Empty({n, backbone.channels(), kFeatureGrid, kFeatureGrid});
    targets = Tensor::Zeros({n, kTargetColumns});
    ParallelFor(n, 8, [&](int64_t from, int64_t to) {
      render::Rasterizer raster;
      render::Frame frame;
      for (int64_t i = from; i < to; ++i) {
        Features(*frames[lo + i], lo + i, variant, raster, frame, features.data() + i * per);
        FillTargets(labels, *frames[lo + i], episode, variant, targets.data() + i * kTargetColumns);
      }
    });
  }
};

// A row backbone's features were computed elsewhere from the plain frames, one row per selected
// frame: there is nothing to hide the hands in or to randomise, and every row must be a frame.
void CheckRows(const Backbone& backbone, const GameFeatureOptions& o) {
  if (!o.plain_hands || o.dr_hide_hands > 0)
    G2P_FAIL(backbone.name(), ": precomputed features cannot hide the hands (they are not rendered here)");
  if (o.variants > 0) G2P_FAIL(backbone.name(), ": precomputed features have no DR variants (use --dr 0)");
}

void CheckRowCount(const Backbone& backbone, int64_t selected, bool all_selected) {
  if (selected > backbone.rows())
    G2P_FAIL(backbone.name(), ": holds ", backbone.rows(), " rows; the labels select more (at least ", selected,
             ") — rows must follow the cache's frame order (docs/affordance.md)");
  if (all_selected && selected != backbone.rows())
    G2P_FAIL(backbone.name(), ": holds ", backbone.rows(), " rows, the labels select ", selected,
             " frames (the cache's frame order: docs/affordance.md)");
}

// The shards of one recording under each variant that the cache does not hold yet. Returns the
// rows written.
int64_t AppendRecording(const std::string& rec_dir, const std::string& out, CacheIndex& index, RecordingRows& rows,
                        int variants, const std::function<void()>& shard_done) {
  const std::string name = rows.labels.recordings[rows.rec];
  const int64_t n_all = static_cast<int64_t>(rows.frames.size()), chunk = ShardRows(rows.backbone.channels());
  int64_t samples = 0;
  for (int variant = 0; variant <= variants; ++variant) {
    const std::string key = name + "#" + std::to_string(variant);
    // A shard of an older g2p held a whole recording × variant under the first chunk's key.
    if (!rows.frames.empty() && ShardRowsOf(index, key) != n_all)
      for (int64_t lo = 0, c = 0; lo < n_all; lo += chunk, ++c) {
        const std::string chunk_key = c == 0 ? key : key + "#" + std::to_string(c);
        if (HasShard(index, chunk_key)) continue;
        rows.Load((fs::path(rec_dir) / name).string());
        const int64_t n = std::min(chunk, n_all - lo);
        Tensor features, targets;
        rows.Shard(lo, n, variant, EpisodeId(index, name), features, targets);
        AppendShard(out, index, chunk_key, features, targets);
        samples += n;
      }
    shard_done();
  }
  return samples;
}

}  // namespace

int64_t BuildGameFeatures(const Backbone& backbone, const GameFeatureOptions& o,
                          const std::function<void(int, int)>& progress) {
  const Labels labels = ReadLabels(o.labels);
  const std::string rec_dir = o.recordings_dir.empty() ? fs::path(o.labels).parent_path().string() : o.recordings_dir;
  const nlohmann::json settings = GameCacheSettings(o, labels, rec_dir);
  const std::vector<std::vector<const FrameLabel*>> selected = SelectedFrames(labels, o.stride);
  CacheIndex index =
      OpenCache(o.out, backbone, o.storage ? *o.storage : AutoStorage(selected, o, backbone), settings);
  const bool rendered = backbone.input() == Backbone::Input::kImages;
  if (!rendered) CheckRows(backbone, o);
  int64_t next_row = 0;  // a row backbone's first row of this recording's frames
  const int total = static_cast<int>(labels.recordings.size()) * (1 + o.variants);
  int done = 0;
  int64_t samples = 0;
  for (const auto& s : index.shards) samples += s.rows;
  for (uint32_t rec = 0; rec < labels.recordings.size(); ++rec) {
    RecordingRows rows{backbone, o, labels, rendered, rec, selected[rec], next_row, {}, nullptr, {}};
    next_row += static_cast<int64_t>(rows.frames.size());
    if (!rendered) CheckRowCount(backbone, next_row, false);
    samples += AppendRecording(rec_dir, o.out, index, rows, o.variants, [&] {
      if (progress) progress(++done, total);
    });
    // Each recording's last chunk has a size of its own: idle in the tensor allocator's cache, they
    // would pile up to its limit over hours of play.
    ReleaseCachedBuffers();
  }
  if (!rendered) CheckRowCount(backbone, next_row, true);
  index.complete = true;
  WriteCacheIndex(o.out, index);
  return samples;
}

int64_t BuildDemoFeatures(const Backbone& backbone, const DemoFeatureOptions& o) {
  nlohmann::json content = nlohmann::json::object(), paths = nlohmann::json::array();
  for (const auto& d : o.demos) {
    content[fs::path(d).filename().string()] = FileContentHash(d);
    paths.push_back(fs::absolute(d).string());
  }
  const nlohmann::json settings = {
      {"kind", "demos"},
      {"identity", {{"demos_content", content}, {"lookback_steps", o.lookback_steps}, {"stride", o.stride}}},
      {"sources", {{"demos", paths}}}};
  CacheIndex index = OpenCache(o.out, backbone, o.storage, settings);
  int64_t samples = 0;
  for (const auto& s : index.shards) samples += s.rows;
  for (const std::string& path : o.demos) {
    const std::string key = fs::path(path).filename().string();
    if (HasShard(index, key)) continue;
    const DemosFile f = ReadDemos(path);
    for (size_t d = 0; d < f.demos.size(); ++d)
      if (f.demos[d].image_size == 0)
        G2P_FAIL(path, ": data/demo_", d,
                 "/obs holds no images (agentview_rgb, eye_in_hand_rgb) to compute features of");
    struct Row {
      int demo;
      int64_t step;
      const DemoGrasp* g;
    };
    std::vector<Row> rows;
    for (size_t d = 0; d < f.demos.size(); ++d)
      for (const DemoGrasp& g : f.demos[d].grasps) {
        if (!g.valid) continue;
        for (int64_t s = std::max<int64_t>(0, static_cast<int64_t>(g.frame) - o.lookback_steps); s <= g.frame;
             s += o.stride)
          rows.push_back({static_cast<int>(d), s, &g});
      }
    std::vector<int> episode(f.demos.size());
    for (size_t d = 0; d < f.demos.size(); ++d) episode[d] = EpisodeId(index, key + "/demo_" + std::to_string(d));
    const int64_t n = static_cast<int64_t>(rows.size()), per = backbone.channels() * kFeatureGrid * kFeatureGrid;
    if (n == 0) G2P_FAIL(path, ": no demo has a valid grasp projection in data/demo_*/affordance");
    Tensor features = Tensor::Empty({n, backbone.channels(), kFeatureGrid, kFeatureGrid});
    Tensor targets = Tensor::Zeros({n, kTargetColumns});
    ParallelFor(n, 8, [&](int64_t lo, int64_t hi) {
      for (int64_t i = lo; i < hi; ++i) {
        const Demo& d = f.demos[rows[i].demo];
        const int64_t s = d.image_size;
        const Tensor x =
            backbone.Features(&d.agentview_rgb[rows[i].step * s * s * 3], static_cast<int>(s), static_cast<int>(s));
        std::copy(x.data(), x.data() + per, features.data() + i * per);
        float* t = targets.data() + i * kTargetColumns;
        // The policy cameras are fixed: the contact's projection at the grasp holds for the
        // frames before it.
        t[kU] = rows[i].g->uv[0] / static_cast<float>(s);
        t[kV] = rows[i].g->uv[1] / static_cast<float>(s);
        t[kContactValid] = 1;
        t[kEpisode] = static_cast<float>(episode[rows[i].demo]);
        t[kFrame] = static_cast<float>(rows[i].step);
      }
    });
    AppendShard(o.out, index, key, features, targets);
    samples += n;
  }
  index.complete = true;
  WriteCacheIndex(o.out, index);
  return samples;
}

}  // namespace g2p::affordance
