// The feature cache's index and shards.
#include "learners/affordance/feature_cache.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numeric>
#include <set>

#include "core/io/atomic_file.h"
#include "core/io/npy.h"
#include "core/util/check.h"
#include "core/util/hash.h"

namespace g2p::affordance {
namespace {

namespace fs = std::filesystem;

std::string IndexPath(const std::string& dir) {
  return (fs::path(dir) / "index.json").string();
}

template <typename T>
T Field(const nlohmann::json& j, const char* key, const std::string& path) {
  if (!j.contains(key)) G2P_FAIL(path, ": field '", key, "' missing");
  try {
    return j.at(key).get<T>();
  } catch (const std::exception& e) {
    G2P_FAIL(path, ": field '", key, "': ", e.what());
  }
}

// A shard is a file of the cache's own folder: a name with a folder in it (an edited index,
// "../x" or "/dev/zero") would read outside the cache.
bool IsPlainFileName(const std::string& f) {
  return !f.empty() && f != "." && f != ".." && f.find('/') == std::string::npos && f.find('\0') == std::string::npos;
}

// Each shard once: a shard listed twice (an edited index) would count its rows twice. The rows
// are summed here so a later allocation of them cannot overflow.
void CheckShards(const CacheIndex& x, const std::string& path) {
  std::set<std::string> keys, files;
  int64_t rows = 0;
  for (size_t i = 0; i < x.shards.size(); ++i) {
    const CacheIndex::Shard& s = x.shards[i];
    if (s.rows <= 0) G2P_FAIL(path, ": shards[", i, "].rows is ", s.rows, ", expected > 0");
    if (s.rows > (int64_t{1} << 40) - rows)
      G2P_FAIL(path, ": shards[", i, "].rows ", s.rows, " brings the cache past 2^40 rows");
    rows += s.rows;
    if (!keys.insert(s.key).second) G2P_FAIL(path, ": shards[", i, "].key '", s.key, "' is listed twice");
    for (const std::string& f : {s.features, s.targets}) {
      if (!IsPlainFileName(f))
        G2P_FAIL(path, ": shards[", i, "]: file '", f, "', expected a file name in the cache's folder");
      if (!files.insert(f).second) G2P_FAIL(path, ": shards[", i, "]: file '", f, "' is listed twice");
    }
  }
  if (x.channels <= 0 || x.grid <= 0)
    G2P_FAIL(path, ": channels ", x.channels, " and grid ", x.grid, ", expected positive sizes");
}

}  // namespace

bool CacheExists(const std::string& dir) {
  return fs::exists(IndexPath(dir));
}

CacheIndex ReadCacheIndex(const std::string& dir) {
  const std::string path = IndexPath(dir);
  std::ifstream in(path);
  if (!in) G2P_FAIL(path, ": cannot open (not a feature cache?)");
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    G2P_FAIL(path, ": not valid JSON: ", e.what());
  }
  if (!j.is_object()) G2P_FAIL(path, ": a JSON ", j.type_name(), ", expected an object (the cache's index)");
  if (Field<std::string>(j, "schema", path) != kFeaturesSchema)
    G2P_FAIL(path, ": schema '", j["schema"].get<std::string>(), "', expected '", kFeaturesSchema, "'");
  CacheIndex x;
  x.backbone = Field<std::string>(j, "backbone", path);
  x.channels = Field<int64_t>(j, "channels", path);
  x.grid = Field<int64_t>(j, "grid", path);
  const std::string storage = Field<std::string>(j, "storage", path);
  if (storage != "f32" && storage != "f16") G2P_FAIL(path, ": field 'storage' is '", storage, "', expected f32 or f16");
  x.storage = storage == "f16" ? StorageType::kF16 : StorageType::kF32;
  const nlohmann::json settings = Field<nlohmann::json>(j, "settings", path);
  if (!settings.is_object()) G2P_FAIL(path, ": field 'settings' is ", settings.type_name(), ", expected an object");
  x.settings = settings.dump();
  x.episodes = Field<std::vector<std::string>>(j, "episodes", path);
  const nlohmann::json shards = Field<nlohmann::json>(j, "shards", path);
  if (!shards.is_array()) G2P_FAIL(path, ": field 'shards' is ", shards.type_name(), ", expected an array");
  for (const auto& s : shards) {
    if (!s.is_object()) G2P_FAIL(path, ": a shard is ", s.type_name(), ", expected an object");
    x.shards.push_back({Field<std::string>(s, "features", path), Field<std::string>(s, "targets", path),
                        Field<int64_t>(s, "rows", path), Field<std::string>(s, "key", path)});
  }
  // Caches of a g2p before the marker were written whole.
  x.complete = j.contains("complete") ? Field<bool>(j, "complete", path) : true;
  CheckShards(x, path);
  return x;
}

void WriteCacheIndex(const std::string& dir, const CacheIndex& x) {
  nlohmann::json shards = nlohmann::json::array();
  for (const auto& s : x.shards)
    shards.push_back({{"features", s.features}, {"targets", s.targets}, {"rows", s.rows}, {"key", s.key}});
  const nlohmann::json j = {{"schema", kFeaturesSchema},
                            {"backbone", x.backbone},
                            {"channels", x.channels},
                            {"grid", x.grid},
                            {"storage", x.storage == StorageType::kF16 ? "f16" : "f32"},
                            {"settings", nlohmann::json::parse(x.settings.empty() ? "{}" : x.settings)},
                            {"episodes", x.episodes},
                            {"complete", x.complete},
                            {"shards", shards}};
  WriteAtomically(IndexPath(dir), [&](const std::string& tmp) {
    std::ofstream out(tmp);
    out << j.dump(1) << "\n";
    if (!out.flush()) G2P_FAIL(dir, ": cannot write the index");
  });
}

void AppendShard(const std::string& dir, CacheIndex& index, const std::string& key, const Tensor& features,
                 const Tensor& targets) {
  G2P_CHECK(features.size(0) == targets.size(0) && targets.size(1) == kTargetColumns, ToString(features.shape()),
            ToString(targets.shape()));
  char name[32];
  std::snprintf(name, sizeof(name), "%05zu", index.shards.size());
  const CacheIndex::Shard s{std::string("features_") + name + ".npy", std::string("targets_") + name + ".npy",
                            features.size(0), key};
  SaveNpy((fs::path(dir) / s.features).string(), features, index.storage);
  SaveNpy((fs::path(dir) / s.targets).string(), targets);
  index.shards.push_back(s);
  WriteCacheIndex(dir, index);
}

CachedSet LoadCache(const std::string& dir) {
  const CacheIndex x = ReadCacheIndex(dir);
  if (!x.complete)
    G2P_FAIL(IndexPath(dir), ": an incomplete cache (its build stopped after ", x.shards.size(),
             " shards): run the same g2p features command again to finish it");
  CachedSet out;
  out.episodes = x.episodes;
  std::vector<FeatureRows::Shard> shards;
  std::vector<Tensor> targets;  // joined once every shard's file has shown its rows (the index may lie)
  ByteHasher hash;
  for (const auto& s : x.shards) {
    const std::string fpath = (fs::path(dir) / s.features).string(), tpath = (fs::path(dir) / s.targets).string();
    const NpyLayout f = ReadNpyLayout(fpath);
    if (f.shape != Shape{s.rows, x.channels, x.grid, x.grid})
      G2P_FAIL(fpath, ": shape ", ToString(f.shape), ", expected (", s.rows, ", ", x.channels, ", ", x.grid, ", ",
               x.grid, ") per the index");
    const Tensor t = LoadNpy(tpath);
    if (t.shape() != Shape{s.rows, kTargetColumns})
      G2P_FAIL(tpath, ": shape ", ToString(t.shape()), ", expected (", s.rows, ", ", kTargetColumns, ")");
    RequireFinite(t, tpath);
    shards.push_back({fpath, s.rows, f.half, f.data_offset});
    // The features once through, a block of rows at a time: finite, and hashed as float32.
    const FeatureRows shard = FeatureRows::FromShards({shards.back()}, x.channels, x.grid, 0);
    constexpr int64_t kBlock = 256;
    for (int64_t r = 0; r < s.rows; r += kBlock) {
      std::vector<int64_t> block(static_cast<size_t>(std::min(kBlock, s.rows - r)));
      std::iota(block.begin(), block.end(), r);
      const Tensor b = shard.Gather(block);
      RequireFinite(b, fpath, r);
      hash.Add(b.data(), static_cast<size_t>(b.numel()) * sizeof(float));
    }
    for (int64_t r = 0; r < s.rows; ++r) {
      const double e = t.data()[r * kTargetColumns + kEpisode];
      if (e < 0 || e >= static_cast<double>(x.episodes.size()))
        G2P_FAIL(tpath, ": row ", r, " names episode ", e, " of ", x.episodes.size());
    }
    targets.push_back(t);
  }
  int64_t rows = 0;
  for (const Tensor& t : targets) rows += t.size(0);
  out.targets = Tensor::Empty({rows, kTargetColumns});
  int64_t at = 0;
  for (const Tensor& t : targets) {
    std::copy(t.data(), t.data() + t.numel(), out.targets.data() + at * kTargetColumns);
    at += t.size(0);
  }
  out.features = FeatureRows::FromShards(shards, x.channels, x.grid, hash.Finish());
  return out;
}

namespace {
int64_t FirstNonFinite(const Tensor& t) {  // element index, −1 when none
  const float* d = t.data();
  for (int64_t i = 0; i < t.numel(); ++i)
    if (!std::isfinite(d[i])) return i;
  return -1;
}
int64_t PerRow(const Tensor& t) {
  return t.dim() > 0 && t.size(0) > 0 ? t.numel() / t.size(0) : 1;
}
}  // namespace

int64_t FirstNonFiniteRow(const Tensor& t) {
  const int64_t i = FirstNonFinite(t);
  return i < 0 ? -1 : i / PerRow(t);
}

void RequireFinite(const Tensor& t, const std::string& path, int64_t first_row) {
  const int64_t i = FirstNonFinite(t), per_row = PerRow(t);
  if (i >= 0)
    G2P_FAIL(path, ": row ", first_row + i / per_row, " holds ", t.data()[i], " (element ", i % per_row,
             "; expected finite values)");
}

std::string CacheKind(const std::string& dir) {
  const auto settings = nlohmann::json::parse(ReadCacheIndex(dir).settings, nullptr, false);
  if (!settings.is_object() || !settings.contains("kind")) return "";
  if (!settings["kind"].is_string())
    G2P_FAIL(IndexPath(dir), ": settings.kind is ", settings["kind"].type_name(),
             ", expected \"gameplay\" or \"demos\"");
  return settings["kind"].get<std::string>();
}

bool IsValidationEpisode(const std::string& name, double fraction) {
  return static_cast<double>(Fnv1a64(name) % 10000) / 10000.0 < fraction;
}

}  // namespace g2p::affordance
