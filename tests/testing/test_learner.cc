// A learner that lives outside learners/, in a static library of its own, as a user's learner
// might: it predicts the mean action of its demos. It exists to show that G2P_REGISTER_LEARNER
// survives static linking and that `g2p learners` lists what registers.
#include "core/nn/checkpoint.h"
#include "core/nn/module.h"
#include "learners/policy/learner.h"

namespace g2p::testing {
namespace {

class MeanAction final : public Module {
 public:
  MeanAction() : mean_(RegisterBuffer("mean_action", Tensor::Zeros({kActionDim}))) {}
  Tensor mean_;  // a handle on the buffer
};

class MeanActionLearner final : public learners::Learner {
 public:
  MeanActionLearner() { schema_.Add("scale", &scale_, "multiplies the mean action"); }
  std::string name() const override { return "test_mean_action"; }
  ConfigSchema& config() override { return schema_; }
  void Train(const learners::TrainSet& data, const learners::TrainOptions&) override {
    int64_t n = 0;
    for (const Demo& d : data.demos)
      for (int64_t i = 0; i < d.steps * kActionDim; ++i, ++n) model_.mean_.data()[i % kActionDim] += d.actions[i];
    for (int k = 0; k < kActionDim; ++k) model_.mean_.data()[k] *= static_cast<float>(kActionDim * scale_ / n);
  }
  std::unique_ptr<learners::Policy> NewPolicy(uint64_t) const override { return std::make_unique<Constant>(*this); }
  void Save(const std::string& path) const override {
    SaveCheckpoint(path, model_, nullptr, {name(), schema_.Canonical(), "", 0, {}});
  }
  void Load(const std::string& path) override { LoadCheckpoint(path, model_, nullptr, name()); }

 private:
  class Constant final : public learners::Policy {
   public:
    explicit Constant(const MeanActionLearner& l) : l_(l) {}
    Action Act(const learners::Frame&) override {
      Action a{};
      for (int k = 0; k < kActionDim; ++k) a[k] = l_.model_.mean_.data()[k];
      return a;
    }

   private:
    const MeanActionLearner& l_;
  };
  double scale_ = 1.0;
  ConfigSchema schema_{"test_mean_action"};
  MeanAction model_;
};

}  // namespace

G2P_REGISTER_LEARNER("test_mean_action", MeanActionLearner, "the demos' mean action (a test fixture)");

}  // namespace g2p::testing
