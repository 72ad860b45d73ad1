// `g2p bench data`'s arithmetic: the play shape of an amount of hours and the scaling figures,
// against values worked out by hand.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include "experiments/bench/data_workloads.h"

namespace g2p::bench {
namespace {

TEST(BenchData, PlayShapeSplitsHoursIntoEqualSessionsOfAtMostPlayerMinutes) {
  int players = 0;
  double minutes = 0;
  PlayShape(10, 30, &players, &minutes);  // the paper's scale
  EXPECT_EQ(players, 20);
  EXPECT_DOUBLE_EQ(minutes, 30);
  PlayShape(1, 25, &players, &minutes);  // 60 min in sessions of ≤ 25: three of 20
  EXPECT_EQ(players, 3);
  EXPECT_DOUBLE_EQ(minutes, 20);
  PlayShape(0.1, 30, &players, &minutes);
  EXPECT_EQ(players, 1);
  EXPECT_DOUBLE_EQ(minutes, 6);
}

DataRun Amount(double hours, double seconds, int64_t rss) {
  DataRun r;
  r.hours = hours;
  r.stages = {{"features", 2 * seconds, seconds, rss, 0}};  // wall twice the CPU: a busy machine
  return r;
}

TEST(BenchData, ScalingIsTheGrowthPerDoublingBeyondLinearAndTheRssRatio) {
  // 1 → 2 h: 10 → 24 s is 1.2× linear; 2 → 8 h (two doublings): 24 → 24·4·1.2² s, 1.2× per doubling.
  const std::vector<DataRun> runs = {Amount(1, 10, 1000), Amount(2, 24, 1100), Amount(8, 24 * 4 * 1.44, 1500)};
  const nlohmann::json j = nlohmann::json::parse(ToJson(runs));
  const auto& f = j["scaling"]["features"];
  ASSERT_EQ(f["per_doubling_beyond_linear"].size(), 2u);
  EXPECT_NEAR(f["per_doubling_beyond_linear"][0].get<double>(), 1.2, 1e-12);
  EXPECT_NEAR(f["per_doubling_beyond_linear"][1].get<double>(), 1.2, 1e-12);
  EXPECT_DOUBLE_EQ(f["peak_rss_ratio"].get<double>(), 1.5);
  EXPECT_EQ(j["data"][2]["stages"]["features"]["peak_rss_bytes"].get<int64_t>(), 1500);
  EXPECT_DOUBLE_EQ(j["data"][0]["stages"]["features"]["seconds"].get<double>(), 20);
  EXPECT_NE(ToTable(runs).find("1.20×"), std::string::npos) << ToTable(runs);
}

}  // namespace
}  // namespace g2p::bench
