// The learner registry as a user meets it: a learner registered by macro from a static library
// is found, listed by `g2p learners` with its keys, and every learners/*/ folder that is not a
// shared piece registers a learner under its folder's name.
#include <gtest/gtest.h>

#include <filesystem>

#include "experiments/cli/command.h"
#include "experiments/report/paper_values.h"
#include "experiments/report/report.h"
#include "learners/policy/learner.h"
#include "tests/testing/demos.h"
#include "tests/testing/errors.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;
namespace po = boost::program_options;

std::string RunCli(const std::string& name, const std::vector<std::string>& args) {
  const cli::Command& cmd = cli::Commands().Get(name);
  po::options_description desc;
  po::positional_options_description positional;
  cmd.options(desc, positional);
  po::variables_map vm;
  po::store(po::command_line_parser(args).options(desc).positional(positional).run(), vm);
  po::notify(vm);
  ::testing::internal::CaptureStdout();
  cmd.run(vm);
  return ::testing::internal::GetCapturedStdout();
}

TEST(LearnerRegistry, AMacroRegisteredLearnerFromAStaticLibraryIsListed) {
  ASSERT_NE(learners::Learners().Find("test_mean_action"), nullptr);
  const std::string out = RunCli("learners", {"--keys"});
  EXPECT_NE(out.find("test_mean_action the demos' mean action"), std::string::npos) << out;
  EXPECT_NE(out.find("scale"), std::string::npos) << out;
  EXPECT_EQ(testing::ErrorOf([] { learners::MakeLearner("test_mean_actoin"); }),
            "unknown learner 'test_mean_actoin'; did you mean 'test_mean_action'? Available: " +
                JoinNames(learners::Learners().Names()) + ".");
}

TEST(LearnerRegistry, EveryLearnerFolderRegistersUnderItsName) {
  for (const auto& entry : fs::directory_iterator(fs::path(G2P_SOURCE_DIR) / "learners")) {
    if (!entry.is_directory()) continue;
    const std::string folder = entry.path().filename().string();
    if (std::find(learners::kSharedFolders.begin(), learners::kSharedFolders.end(), folder) !=
        learners::kSharedFolders.end())
      continue;
    const learners::LearnerEntry* e = learners::Learners().Find(folder);
    ASSERT_NE(e, nullptr) << "learners/" << folder << "/ registers no learner named '" << folder << "'";
    EXPECT_NE(e->source.find("learners/" + folder + "/"), std::string::npos) << e->source;
  }
}

// The paper's Table III is keyed by registered learner names, so a report finds the paper's
// numbers beside ours (a "diffusion_policy" key once left Diffusion Policy's column empty).
TEST(LearnerRegistry, ThePapersTableThreeNamesRegisteredLearners) {
  for (const std::string name : {"act", "diffusion", "smolvla"}) {
    EXPECT_NE(learners::Learners().Find(name), nullptr) << name;
    EXPECT_TRUE(report::PaperValues()["table3"].contains(name)) << name;
  }
  for (const auto& [name, values] : report::PaperValues()["table3"].items())
    EXPECT_NE(learners::Learners().Find(name), nullptr) << name << " is no learner";
}

TEST(LearnerRegistry, TheTestLearnerTrainsSavesAndLoads) {
  auto a = learners::MakeLearner("test_mean_action"), b = learners::MakeLearner("test_mean_action");
  learners::TrainSet set;
  set.demos = testing::SmallDemos(2, 10, 4).demos;
  a->Train(set, {});
  const fs::path path = fs::temp_directory_path() / "g2p_test_mean_action.safetensors";
  a->Save(path.string());
  b->Load(path.string());
  const learners::Frame frame;
  EXPECT_EQ(a->NewPolicy(0)->Act(frame), b->NewPolicy(0)->Act(frame));
  EXPECT_NEAR(a->NewPolicy(0)->Act(frame)[1], -0.5, 1e-6) << "every demo's action[1] is −0.5";
  fs::remove(path);
}

}  // namespace
}  // namespace g2p

namespace g2p {
namespace {

// The report's verdicts (docs/protocol.md), one case each: a claimed gain shown, its opposite
// shown, neither with the paper's size inside the interval, neither with it excluded (Table III's
// ACT at 5 demos: −1.1 [−5.1, 2.9] against the paper's +10.9), a claimed non-difference held and
// broken, and a negative claim mirrored.
TEST(Report, VerdictsFollowTheProtocol) {
  EXPECT_EQ(report::Verdict(10.9, {4, 1, 8}), "reproduced");
  EXPECT_EQ(report::Verdict(10.9, {-6, -9, -2}), "not reproduced");
  EXPECT_EQ(report::Verdict(10.9, {3, -4, 12}), "inconclusive");
  EXPECT_EQ(report::Verdict(10.9, {-1.1, -5.1, 2.9}), "inconclusive (the paper's size excluded)");
  EXPECT_EQ(report::Verdict(0.8, {-0.4, -4.4, 3.6}), "reproduced");
  EXPECT_EQ(report::Verdict(0.8, {5, 2, 9}), "not reproduced");
  EXPECT_EQ(report::Verdict(-8, {1, -2, 3}), "inconclusive (the paper's size excluded)");
}

}  // namespace
}  // namespace g2p
