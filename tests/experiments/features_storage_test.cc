// The gameplay cache's storage: unset, float16 only beyond its threshold of float32 bytes, so a
// small cache keeps its float32 bits and hours of play take half the disk; a resumed cache keeps
// the storage it was made with.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/data/backbone/backbone.h"
#include "core/data/gameplay/affordance_labels.h"
#include "experiments/affordance/features_builder.h"
#include "experiments/pipeline/stages.h"
#include "learners/affordance/feature_cache.h"

namespace g2p::affordance {
namespace {

namespace fs = std::filesystem;

class FeaturesStorage : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("g2p_storage_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    pipeline::PlayOptions play;
    play.players = 2;
    play.minutes = 0.3;
    play.out = (dir_ / "play").string();
    const std::vector<std::string> recordings = pipeline::Play(play);
    WriteLabels((dir_ / "play" / "labels.h5").string(), pipeline::Extract(recordings, GraspConfig{}, true).labels);
  }
  void TearDown() override { fs::remove_all(dir_); }
  GameFeatureOptions Options(const std::string& name) const {
    GameFeatureOptions o;
    o.labels = (dir_ / "play" / "labels.h5").string();
    o.out = (dir_ / name).string();
    return o;
  }
  fs::path dir_;
};

TEST_F(FeaturesStorage, UnsetIsFloat32BelowTheThresholdAndFloat16BeyondIt) {
  const auto backbone = MakeBackbone("embedded");
  GameFeatureOptions small = Options("small");
  const int64_t rows = BuildGameFeatures(*backbone, small);
  ASSERT_GT(rows, 0);
  EXPECT_EQ(ReadCacheIndex(small.out).storage, StorageType::kF32);
  const int64_t bytes = rows * backbone->channels() * 16 * 16 * 4;  // the cache as float32
  GameFeatureOptions large = Options("large");
  large.auto_f16_bytes = bytes - 1;
  EXPECT_EQ(BuildGameFeatures(*backbone, large), rows);
  EXPECT_EQ(ReadCacheIndex(large.out).storage, StorageType::kF16);
  GameFeatureOptions at = Options("at");
  at.auto_f16_bytes = bytes;  // exactly at the threshold: not beyond it
  BuildGameFeatures(*backbone, at);
  EXPECT_EQ(ReadCacheIndex(at.out).storage, StorageType::kF32);
  // The same rows, rounded to float16.
  const CachedSet a = LoadCache(small.out), b = LoadCache(large.out);
  const Tensor x = a.features.Gather({0, rows - 1}), y = b.features.Gather({0, rows - 1});
  for (int64_t i = 0; i < x.numel(); ++i) EXPECT_NEAR(y.data()[i], x.data()[i], 1e-3 * std::abs(x.data()[i]) + 1e-4);
  // Resumed with an explicit other storage, the cache keeps its own.
  large.storage = StorageType::kF32;
  BuildGameFeatures(*backbone, large);
  EXPECT_EQ(ReadCacheIndex(large.out).storage, StorageType::kF16);
}

}  // namespace
}  // namespace g2p::affordance
