// The linear probe's arithmetic on synthetic caches: where the features hold the object's yaw or
// place it reads them within a few degrees or millimetres, on noise no better than the constant;
// and what it refuses, naming the file.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "core/random/rng.h"
#include "core/util/check.h"
#include "experiments/affordance/feature_probe.h"
#include "learners/affordance/feature_cache.h"
#include "tests/testing/demos.h"

namespace g2p::affordance {
namespace {

namespace fs = std::filesystem;
constexpr int kDemos = 30;

class FeatureProbe : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("g2p_probe_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    Rng rng(5);
    for (int i = 0; i < kDemos; ++i) {
      theta_.push_back((45 + 90 * rng.Uniform()) * std::numbers::pi / 180);
      place_.push_back({0.45 + 0.1 * rng.Uniform(), -0.05 + 0.1 * rng.Uniform()});
    }
    DemosFile f = testing::SmallDemos(kDemos, 6, 4);
    for (int i = 0; i < kDemos; ++i) {  // the joints, the width, then object 0's pose (its y axis at θ)
      Demo& d = f.demos[i];
      d.state_dim = 15;
      d.states.clear();
      for (int64_t t = 0; t < d.steps; ++t) d.actions[t * 7] = 0;  // SmallDemos' x action grows with the demo
      const double h = theta_[i] / 2 - std::numbers::pi / 4;
      for (int64_t t = 0; t < d.steps; ++t)
        for (double v :
             {0., 0., 0., 0., 0., 0., 0., 0., place_[i][0], place_[i][1], 0.1, std::cos(h), 0., 0., std::sin(h)})
          d.states.push_back(v);
    }
    WriteDemos((dir_ / "fake.h5").string(), f);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // A demos cache of one frame per demo: noise, plus (cos 2θ, sin 2θ) and the place in four
  // channels when informative.
  std::string Cache(const std::string& name, bool informative, const std::string& kind = "demos") {
    const std::string dir = (dir_ / name).string();
    fs::create_directories(dir);
    CacheIndex x;
    x.backbone = "synthetic";
    x.channels = 4;
    x.settings = Str("{\"kind\": \"", kind, "\"}");
    Tensor features = Tensor::Empty({kDemos, 4, 16, 16}), targets = Tensor::Zeros({kDemos, kTargetColumns});
    Rng rng(9);
    rng.FillNormal(features, 0.0, 1.0);
    for (int i = 0; i < kDemos; ++i) {
      x.episodes.push_back("fake.h5/demo_" + std::to_string(i));
      targets.data()[i * kTargetColumns + kEpisode] = static_cast<float>(i);
      const double signal[4] = {std::cos(2 * theta_[i]), std::sin(2 * theta_[i]), 20 * (place_[i][0] - 0.5),
                                20 * place_[i][1]};
      for (int c = 0; c < 4 && informative; ++c)
        for (int p = 0; p < 256; ++p) features.data()[(i * 4 + c) * 256 + p] += static_cast<float>(3 * signal[c]);
    }
    AppendShard(dir, x, "all", features, targets);
    x.complete = true;
    WriteCacheIndex(dir, x);
    return dir;
  }

  static double Median(const ProbeResult& r, const std::string& pooling) {
    for (const auto& l : r.lines)
      if (l.pooling == pooling) return l.median;
    ADD_FAILURE() << "no line " << pooling;
    return 0;
  }

  fs::path dir_;
  std::vector<double> theta_;
  std::vector<std::array<double, 2>> place_;
};

TEST_F(FeatureProbe, ReadsTheYawAndThePlaceWhereTheFeaturesHoldThemAndOnlyThere) {
  ProbeOptions o;
  o.object = 0;
  const std::string demos = (dir_ / "fake.h5").string(), good = Cache("good", true), noise = Cache("noise", false);
  const ProbeResult yaw = ProbeFeatures(good, demos, o);
  EXPECT_EQ(yaw.frames, kDemos);
  EXPECT_EQ(yaw.demos, kDemos);
  ASSERT_EQ(yaw.lines.size(), 5u);
  EXPECT_LT(Median(yaw, "mean"), 5.0);       // degrees
  EXPECT_GT(Median(yaw, "constant"), 10.0);  // θ spans 90°: the mean misses by about 20°
  const ProbeResult yaw_noise = ProbeFeatures(noise, demos, o);
  EXPECT_GT(std::min(Median(yaw_noise, "mean"), Median(yaw_noise, "grid 4x4")), 0.6 * Median(yaw_noise, "constant"));
  o.target = "position";
  const ProbeResult place = ProbeFeatures(good, demos, o);
  EXPECT_LT(Median(place, "mean"), 5.0);       // mm
  EXPECT_GT(Median(place, "constant"), 15.0);  // the places span 10 cm
  const ProbeResult place_noise = ProbeFeatures(noise, demos, o);
  EXPECT_GT(std::min(Median(place_noise, "mean"), Median(place_noise, "grid 4x4")),
            0.6 * Median(place_noise, "constant"));
  EXPECT_NE(ProbeText(place, o, good).find("  grid 4x4        64 dims: position error median"), std::string::npos)
      << ProbeText(place, o, good);
}

TEST_F(FeatureProbe, RefusesWhatItCannotProbeNamingTheFile) {
  const std::string demos = (dir_ / "fake.h5").string();
  const auto refused = [&](const std::string& cache, ProbeOptions o, const std::string& expected) {
    try {
      ProbeFeatures(cache, demos, o);
      ADD_FAILURE() << "probed " << cache;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  };
  ProbeOptions o;
  o.object = 0;
  const std::string play = Cache("play", true, "gameplay");
  refused(play, o, play + ": settings.kind is 'gameplay', expected 'demos'");
  o.folds = 40;
  const std::string good = Cache("good", true);
  refused(good, o, good + ": 30 demos, fewer than --folds 40");
  o.folds = 5;
  o.object = 3;
  refused(good, o, "fake.h5 demo_0: states of width 15 hold no object 3");
  o.object = 0;
  o.target = "colour";
  refused(good, o, "probe target 'colour': expected yaw or position");
  // A cache of demos that another file holds: its episodes are not this file's.
  fs::copy_file(dir_ / "fake.h5", dir_ / "other.h5");
  o.target = "yaw";
  try {
    ProbeFeatures(good, (dir_ / "other.h5").string(), o);
    ADD_FAILURE() << "probed a cache against another demos file";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("episode fake.h5/demo_0 is not in"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace g2p::affordance
