// Checkpoints: buffers beside parameters, every optimiser's state, identity metadata, refusal of
// another learner's, another shape's or a truncated file, and the same-run check.
#include <gtest/gtest.h>

#include <filesystem>

#include "core/io/safetensors.h"
#include "core/nn/checkpoint.h"
#include "core/nn/layers.h"
#include "core/optim/optimizer.h"
#include "core/random/rng.h"
#include "core/util/hash.h"
#include "tests/testing/errors.h"
#include "tests/testing/tensors.h"

namespace g2p {
namespace {

namespace fs = std::filesystem;
using testing::ErrorOf;

// A linear layer with a normaliser's statistics as buffers, as a learner keeps them.
class Normalised final : public Module {
 public:
  explicit Normalised(Rng& rng, int64_t in = 3) : fc_(in, 2, rng) {
    RegisterModule("fc", &fc_);
    mean_ = RegisterBuffer("mean", Tensor::Zeros({in}));
  }
  Tensor mean_;  // a handle on the buffer
  Var operator()(const Var& x) const { return fc_(x - Constant(mean_)); }

 private:
  nn::Linear fc_;
};

std::string TempPath(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / "g2p_checkpoint_test";
  fs::create_directories(dir);
  return (dir / name).string();
}

void TrainSteps(Normalised& m, Optimizer& opt, int steps) {
  for (int i = 0; i < steps; ++i) {
    const Var y = m(Var(testing::RandomTensor({4, 3}, 10 + i)));
    const Var loss = Sum(y * y);
    opt.ZeroGrad();
    loss.Backward();
    opt.Step();
  }
}

TEST(Checkpoint, BuffersAndOptimiserStateResumeExactly) {
  for (const std::string kind : {"sgd", "adamw"}) {
    Rng r1(1), r2(2);
    Normalised a(r1), b(r2);
    a.mean_.data()[1] = 0.25f;
    const auto make = [&](Module& m) -> std::unique_ptr<Optimizer> {
      if (kind == "sgd") return std::make_unique<Sgd>(std::vector<ParamGroup>{{"all", m.Parameters(), 0.05}}, 0.9);
      return std::make_unique<AdamW>(std::vector<ParamGroup>{{"all", m.Parameters(), 0.05, 0.01}});
    };
    auto oa = make(a), ob = make(b);
    TrainSteps(a, *oa, 3);
    const std::string path = TempPath(kind + ".safetensors");
    SaveCheckpoint(path, a, oa.get(), {"toy", "lr=0.05\n", "", 3, {{"note", "x"}}});
    const CheckpointInfo info = LoadCheckpoint(path, b, ob.get(), "toy");
    EXPECT_EQ(info.step, 3);
    EXPECT_EQ(info.config_hash, HashHex("lr=0.05\n"));
    EXPECT_EQ(info.extra.at("note"), "x");
    EXPECT_EQ(b.mean_.data()[1], 0.25f) << "the buffer is loaded into the module's own storage";
    // Both continue: identical weights after more steps means the optimiser state came back.
    TrainSteps(a, *oa, 2);
    TrainSteps(b, *ob, 2);
    for (size_t i = 0; i < a.Parameters().size(); ++i)
      EXPECT_EQ(a.Parameters()[i].value().ToVector(), b.Parameters()[i].value().ToVector()) << kind;
  }
}

TEST(Checkpoint, RefusesAnotherLearnerShapeOrTruncatedFile) {
  Rng rng(1);
  Normalised a(rng), wide_in(rng, 5);
  const std::string path = TempPath("act.safetensors");
  SaveCheckpoint(path, a, nullptr, {"act", "k=1\n", "", 0, {}});
  EXPECT_EQ(ErrorOf([&] { LoadCheckpoint(path, a, nullptr, "dp"); }),
            path + ": a checkpoint of learner 'act', not of 'dp'");
  const std::string shape = ErrorOf([&] { LoadCheckpoint(path, wide_in, nullptr, "act"); });
  EXPECT_NE(shape.find(path + ": tensor 'fc.weight' has shape (2,3), expected (2,5)"), std::string::npos) << shape;
  fs::resize_file(path, fs::file_size(path) - 7);
  const std::string cut = ErrorOf([&] { LoadCheckpoint(path, a, nullptr, "act"); });
  EXPECT_NE(cut.find(path), std::string::npos) << cut;
  EXPECT_NE(cut.find("truncated"), std::string::npos) << cut;
}

TEST(Checkpoint, SameRunCheckNamesWhatDiffers) {
  const CheckpointInfo stored{"affordance", "lr=0.001\nsteps=20\n", HashHex("lr=0.001\nsteps=20\n"), 20, {}};
  const auto run = [](const std::string& learner, const std::string& config, const std::string& hash = "") {
    return CheckpointInfo{learner, config, hash, 0, {}};
  };
  EXPECT_EQ(ErrorOf([&] { CheckSameRun("x.last", stored, run("affordance", "lr=0.001\nsteps=20\n"), ""); }), "");
  const std::string e =
      ErrorOf([&] { CheckSameRun("x.last", stored, run("affordance", "lr=0.5\nsteps=30\n"), "lr; steps"); });
  EXPECT_NE(e.find("x.last: holds another run"), std::string::npos) << e;
  EXPECT_NE(e.find("it differs in: lr; steps"), std::string::npos) << e;
  EXPECT_NE(ErrorOf([&] { CheckSameRun("x.last", stored, run("act", stored.config), ""); }).find("not of 'act'"),
            std::string::npos);
  // A run that sets its identity hash is judged by it, not by its text (a path that moved).
  EXPECT_EQ(ErrorOf([&] { CheckSameRun("x.last", stored, run("affordance", "moved\n", stored.config_hash), ""); }),
            "");
  EXPECT_NE(ErrorOf([&] { CheckSameRun("x.last", stored, run("affordance", stored.config, "0123"), ""); }),
            "");
  EXPECT_EQ(IdentityHash(run("a", "lr=1\n")), HashHex("lr=1\n"));
  EXPECT_EQ(IdentityHash(run("a", "lr=1\n", "0123")), "0123");
}

}  // namespace
}  // namespace g2p
