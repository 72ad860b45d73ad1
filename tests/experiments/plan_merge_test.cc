// MergePlans, what a tune uses to run an evaluation's seeds in one registry run: the union holds
// every stage of its plans once, each dependency and cell pointing at the stage of the same kind
// and hash as in the plan it came from.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>

#include "experiments/registry/plan.h"

namespace g2p::registry {
namespace {

namespace fs = std::filesystem;

std::string Id(const Stage& s) {
  return s.kind + "/" + s.hash;
}

Plan PlanOfSeed(const std::string& file, int seed) {
  return BuildPlan(LoadExperiment(file, {}, {"experiment.seeds=" + std::to_string(seed)}));
}

TEST(MergePlans, HoldsEachStageOnceWithDependenciesAndCellsMapped) {
  const fs::path file = fs::path(::testing::TempDir()) / "merge.ini";
  std::ofstream(file) << "[experiment]\ntasks = bowl_on_plate\nlearners = act\nmethods = target_only, ours\n"
                         "demos = 5\nrollouts = 2\n";
  const std::vector<Plan> plans = {PlanOfSeed(file, 0), PlanOfSeed(file, 1), PlanOfSeed(file, 0)};
  const Plan merged = MergePlans(plans);

  std::set<std::string> expected, seen;
  size_t cells = 0;
  for (const Plan& p : plans) {
    for (const Stage& s : p.stages) expected.insert(Id(s));
    cells += p.cells.size();
  }
  for (const Stage& s : merged.stages) EXPECT_TRUE(seen.insert(Id(s)).second) << "twice: " << s.label;
  EXPECT_EQ(seen, expected);
  // The seeds share the pre-training chain, so the union is smaller than the plans side by side.
  EXPECT_LT(merged.stages.size(), plans[0].stages.size() + plans[1].stages.size());
  EXPECT_EQ(merged.analysis, -1);

  std::map<std::string, int> at;
  for (size_t i = 0; i < merged.stages.size(); ++i) at[Id(merged.stages[i])] = static_cast<int>(i);
  for (const Plan& p : plans)
    for (const Stage& s : p.stages) {
      const Stage& m = merged.stages[at.at(Id(s))];
      ASSERT_EQ(m.deps.size(), s.deps.size()) << s.label;
      for (size_t d = 0; d < s.deps.size(); ++d) {
        EXPECT_EQ(Id(merged.stages[m.deps[d]]), Id(p.stages[s.deps[d]])) << s.label;
        EXPECT_LT(m.deps[d], at.at(Id(s))) << "a dependency after its stage: " << s.label;
      }
    }

  ASSERT_EQ(merged.cells.size(), cells);
  size_t c = 0;
  for (const Plan& p : plans)
    for (const Cell& cell : p.cells) {
      const Cell& m = merged.cells[c++];
      EXPECT_EQ(m.Path(), cell.Path());
      EXPECT_EQ(Id(merged.stages[m.train]), Id(p.stages[cell.train])) << cell.Path();
      EXPECT_EQ(Id(merged.stages[m.eval]), Id(p.stages[cell.eval])) << cell.Path();
    }
}

}  // namespace
}  // namespace g2p::registry
