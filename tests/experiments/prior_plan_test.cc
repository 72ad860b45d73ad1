// The prior stage in a plan: what it depends on, and that adding it to an experiment leaves the
// stages method ours already had (their keys, so their stored results) as they were.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "experiments/registry/plan.h"

namespace g2p::registry {
namespace {

namespace fs = std::filesystem;

Plan PlanOf(const std::string& text, const std::string& name) {
  const fs::path file = fs::path(::testing::TempDir()) / name;
  std::ofstream(file) << text;
  return BuildPlan(LoadExperiment(file.string()));
}

std::map<std::string, int> KindCounts(const Plan& p) {
  std::map<std::string, int> n;
  for (const Stage& s : p.stages) ++n[s.kind];
  return n;
}

TEST(PriorPlan, EvaluatesBothPretrainingsOnEveryTasksDemos) {
  const Plan p = PlanOf(
      "[experiment]\ntasks = bowl_on_plate, pour\nmethods =\nprior = true\n[pretrain]\ndr = 2\n[demos]\nnum = 3\n",
      "prior.ini");
  ASSERT_GE(p.prior, 0);
  EXPECT_EQ(KindCounts(p),
            (std::map<std::string, int>{
                {"play", 1}, {"extract", 1}, {"features", 2}, {"pretrain", 2}, {"demos", 2}, {"prior", 1}}));
  const Stage& prior = p.stages[p.prior];
  ASSERT_EQ(prior.deps.size(), 5u);  // DR pre-training, plain pre-training, plain features, two demos
  EXPECT_EQ(p.stages[prior.deps[0]].kind, "pretrain");
  EXPECT_EQ(p.stages[prior.deps[1]].kind, "pretrain");
  EXPECT_EQ(p.stages[prior.deps[2]].kind, "features");
  EXPECT_NE(p.stages[p.stages[prior.deps[0]].deps[0]].key.find("\ndr=2\n"), std::string::npos);
  EXPECT_NE(p.stages[p.stages[prior.deps[1]].deps[0]].key.find("\ndr=0\n"), std::string::npos);
  EXPECT_EQ(p.stages[prior.deps[1]].deps[0], prior.deps[2]) << "the plain pre-training reads the plain features";
  EXPECT_EQ(p.stages[prior.deps[3]].kind, "demos");
}

TEST(PriorPlan, LeavesTheStagesOfMethodOursAsTheyWere) {
  const std::string grid =
      "[experiment]\ntasks = bowl_on_plate\nlearners = act\nmethods = ours\ndemos = 5\nrollouts = 2\n";
  const Plan without = PlanOf(grid, "ours.ini"), with = PlanOf(grid + "prior = true\n", "ours_prior.ini");
  EXPECT_EQ(without.prior, -1);
  std::map<std::string, std::string> keys;
  for (const Stage& s : with.stages) keys[s.kind + "/" + s.hash] = s.key;
  for (const Stage& s : without.stages) EXPECT_EQ(keys.count(s.kind + "/" + s.hash), 1u) << s.label;
  EXPECT_EQ(with.stages.size(), without.stages.size() + 3) << "plain features, plain pre-training, prior";
}

}  // namespace
}  // namespace g2p::registry
