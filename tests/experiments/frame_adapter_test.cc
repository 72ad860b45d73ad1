// Train/eval preprocessing skew, the classic bug of this field, ruled out: the frame a policy is
// trained on (built from a demos file on disk) and the frame it is given in a rollout at the same
// step (the observation through the adapter) are byte-identical.
#include <gtest/gtest.h>

#include <filesystem>

#include "experiments/policy/frame_adapter.h"
#include "sim_bullet/tasks/demonstrator.h"
#include "sim_bullet/tasks/rollout.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;

// A learned policy's stand-in: it replays the demo's actions and keeps every frame it is shown.
class RecordingPolicy final : public learners::Policy {
 public:
  RecordingPolicy(const Demo& d, std::vector<learners::Frame>* frames) : d_(d), frames_(frames) {}
  Action Act(const learners::Frame& f) override {
    frames_->push_back(f);
    Action a{};
    const int64_t t = static_cast<int64_t>(frames_->size()) - 1;
    if (t < d_.steps) std::copy_n(&d_.actions[t * kActionDim], kActionDim, a.begin());
    return a;
  }

 private:
  const Demo& d_;
  std::vector<learners::Frame>* frames_;
};

TEST(FrameAdapter, TrainingAndRolloutFramesAreByteIdentical) {
  for (const std::string task : {"cheese_in_bowl", "pour"}) {
    const tasks::TaskSpec& spec = tasks::FindTask(task);
    tasks::TaskInstance env(spec, 11);
    tasks::ScriptedDemonstrator scripted(env, 11);
    DemosFile file;
    file.env_args = R"({"task": ")" + task + R"("})";
    file.demos.emplace_back();
    tasks::RolloutOptions record;
    record.record = true;
    ASSERT_TRUE(tasks::Rollout(env, scripted, record, &file.demos[0]).success) << task;
    const fs::path path = fs::temp_directory_path() / ("g2p_frames_" + task + ".h5");
    WriteDemos(path.string(), file);
    const Demo demo = ReadDemos(path.string()).demos[0];
    fs::remove(path);

    std::vector<learners::Frame> seen;
    experiments::LearnedTaskPolicy policy(std::make_unique<RecordingPolicy>(demo, &seen), spec.prompt());
    tasks::TaskInstance again(spec, 11);
    tasks::Rollout(again, policy, {});
    ASSERT_EQ(static_cast<int64_t>(seen.size()), demo.steps) << task << ": the replay stops at the same success";
    for (int64_t t = 0; t < demo.steps; t += 7) {
      const learners::Frame trained = learners::FrameFromDemo(demo, t, spec.prompt());
      ASSERT_EQ(trained.policy_rgb.size(), seen[t].policy_rgb.size());
      EXPECT_TRUE(trained == seen[t]) << task << ": step " << t << " differs between training and rollout";
    }
  }
}

}  // namespace
}  // namespace g2p
