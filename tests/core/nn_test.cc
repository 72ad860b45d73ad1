// nn modules: PyTorch's parameter names and shapes, default init bounds, values by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "core/nn/transformer.h"
#include "core/util/check.h"
#include "tests/testing/tensors.h"

namespace g2p {
namespace {

std::vector<std::string> Names(const Module& m) {
  std::vector<std::string> out;
  for (const auto& [name, p] : m.NamedParameters()) out.push_back(name + ToString(p.shape()));
  return out;
}

TEST(Linear, ComputesXWtPlusBAndInitsWithinPyTorchBound) {
  Rng rng(0);
  nn::Linear lin(400, 3, rng);
  const double bound = 1.0 / std::sqrt(400.0);
  double max_abs = 0;
  for (float v : lin.weight.value().ToVector()) max_abs = std::max(max_abs, static_cast<double>(std::abs(v)));
  EXPECT_LE(max_abs, bound);
  EXPECT_GT(max_abs, 0.9 * bound);  // uniform over the whole range, not a narrower one
  nn::Linear small(2, 1, rng);
  small.weight.mutable_value().CopyFrom(Tensor::FromVector({1, 2}, {2, -1}));
  small.bias.mutable_value().CopyFrom(Tensor::FromVector({1}, {0.5}));
  EXPECT_EQ(small(Constant(Tensor::FromVector({1, 2}, {3, 4}))).value().item(), 2 * 3 - 4 + 0.5f);
  EXPECT_EQ(Names(small), std::vector<std::string>({"weight(1,2)", "bias(1)"}));
}

TEST(TransformerEncoderLayer, ParameterNamesMatchTorchNn) {
  Rng rng(1);
  const nn::TransformerOptions o{.d_model = 8, .nhead = 2, .dim_feedforward = 16};
  nn::TransformerEncoderLayer layer(o, rng);
  // The state_dict keys of torch.nn.TransformerEncoderLayer(8, 2, 16).
  EXPECT_EQ(Names(layer),
            std::vector<std::string>(
                {"self_attn.in_proj_weight(24,8)", "self_attn.in_proj_bias(24)", "self_attn.out_proj.weight(8,8)",
                 "self_attn.out_proj.bias(8)", "linear1.weight(16,8)", "linear1.bias(16)", "linear2.weight(8,16)",
                 "linear2.bias(8)", "norm1.weight(8)", "norm1.bias(8)", "norm2.weight(8)", "norm2.bias(8)"}));
}

TEST(TransformerDecoderLayer, ParameterNamesMatchTorchNn) {
  Rng rng(2);
  nn::TransformerDecoderLayer layer({.d_model = 8, .nhead = 2, .dim_feedforward = 16}, rng);
  const auto names = Names(layer);
  ASSERT_EQ(names.size(), 18u);
  EXPECT_EQ(names[4], "multihead_attn.in_proj_weight(24,8)");
  EXPECT_EQ(names[17], "norm3.bias(8)");
}

TEST(MultiheadAttention, SingleHeadWithIdentityProjectionsIsPlainAttention) {
  Rng rng(3);
  nn::MultiheadAttention mha(2, 1, rng);
  Tensor eye = Tensor::Zeros({6, 2});
  for (int i = 0; i < 6; ++i) eye.data()[i * 2 + i % 2] = 1.0f;  // q = k = v = x
  mha.in_proj_weight.mutable_value().CopyFrom(eye);
  for (auto& [name, p] : mha.NamedParameters())
    if (name == "out_proj.weight") p.mutable_value().CopyFrom(Tensor::FromVector({2, 2}, {1, 0, 0, 1}));
  const Tensor x = Tensor::FromVector({1, 2, 2}, {1, 0, 0, 1});
  const Tensor y = mha(Constant(x), Constant(x), Constant(x)).value();
  // token 0 attends with weights softmax([1, 0]/√2) to [1,0] and [0,1]
  const double a = 1.0 / (1.0 + std::exp(-1.0 / std::sqrt(2.0)));
  EXPECT_NEAR(y.at({0, 0, 0}), a, 1e-6);
  EXPECT_NEAR(y.at({0, 0, 1}), 1 - a, 1e-6);
}

TEST(TransformerEncoderLayer, PreAndPostNormDiffer) {
  Rng r1(4), r2(4), drop(0);
  nn::TransformerEncoderLayer post({.d_model = 8, .nhead = 2, .dim_feedforward = 16, .dropout = 0.0}, r1);
  nn::TransformerEncoderLayer pre({.d_model = 8, .nhead = 2, .dim_feedforward = 16, .dropout = 0.0, .norm_first = true},
                                  r2);
  const Var x = Constant(testing::RandomTensor({2, 5, 8}, 5));
  const Tensor a = post(x, Tensor(), drop).value(), b = pre(x, Tensor(), drop).value();
  EXPECT_EQ(a.shape(), Shape({2, 5, 8}));
  EXPECT_FALSE(testing::AllClose(a, b, 1e-3));
  // Post-norm output rows are normalised (LayerNorm with weight 1, bias 0 last).
  double m = 0;
  for (int j = 0; j < 8; ++j) m += a.at({0, 0, j});
  EXPECT_NEAR(m / 8, 0.0, 1e-5);
}

// DETR's positions go into the attention's queries and keys only: with one token the attention
// weight is 1 whatever the queries and keys are, so positions cannot change the output, and with
// two tokens they do. Added to the values (or the tokens), they would change both.
TEST(TransformerLayers, PositionsEnterQueriesAndKeysOnly) {
  Rng r1(4), r2(4), drop(0);
  const nn::TransformerOptions o{.d_model = 8, .nhead = 2, .dim_feedforward = 16, .dropout = 0.0};
  nn::TransformerEncoderLayer enc(o, r1);
  nn::TransformerDecoderLayer dec(o, r2);
  const Var one = Constant(testing::RandomTensor({2, 1, 8}, 5)), two = Constant(testing::RandomTensor({2, 2, 8}, 6));
  const Var pos1 = Constant(testing::RandomTensor({1, 1, 8}, 7)), pos2 = Constant(testing::RandomTensor({1, 2, 8}, 8));
  EXPECT_TRUE(testing::AllClose(enc(one, pos1, Tensor(), drop).value(), enc(one, Tensor(), drop).value(), 1e-5));
  EXPECT_FALSE(testing::AllClose(enc(two, pos2, Tensor(), drop).value(), enc(two, Tensor(), drop).value(), 1e-3));
  // A single query over a single memory token: neither position can matter.
  EXPECT_TRUE(testing::AllClose(dec(one, one, pos1, pos1, Tensor(), Tensor(), drop).value(),
                                dec(one, one, Tensor(), Tensor(), drop).value(), 1e-5));
  EXPECT_FALSE(testing::AllClose(dec(one, two, Var(), pos2, Tensor(), Tensor(), drop).value(),
                                 dec(one, two, Tensor(), Tensor(), drop).value(), 1e-3));
}

TEST(MLP, SequentialNamesAndShapes) {
  Rng rng(6);
  nn::MLP mlp({4, 8, 8, 2}, rng);
  EXPECT_EQ(Names(mlp), std::vector<std::string>({"0.weight(8,4)", "0.bias(8)", "2.weight(8,8)", "2.bias(8)",
                                                  "4.weight(2,8)", "4.bias(2)"}));
  EXPECT_EQ(mlp(Constant(Tensor::Zeros({3, 4}))).shape(), Shape({3, 2}));
}

TEST(FiLM, ScalesAndShiftsChannelsFromTheCondition) {
  Rng rng(7);
  nn::FiLM film(1, 2, rng);
  ASSERT_EQ(Names(film), std::vector<std::string>({"cond_encoder.1.weight(4,1)", "cond_encoder.1.bias(4)"}));
  auto params = film.NamedParameters();
  params[0].second.mutable_value().CopyFrom(Tensor::Zeros({4, 1}));
  params[1].second.mutable_value().CopyFrom(Tensor::FromVector({4}, {2, 3, 10, 20}));  // scale (2,3), bias (10,20)
  const Tensor y = film(Constant(Tensor::Full({1, 2, 3}, 1.0f)), Constant(Tensor::Zeros({1, 1}))).value();
  EXPECT_EQ(y.at({0, 0, 2}), 12.0f);
  EXPECT_EQ(y.at({0, 1, 0}), 23.0f);
}

TEST(Module, LoadStateNamesTheMissingOrMisshapenTensor) {
  Rng rng(8);
  nn::Linear lin(3, 2, rng);
  std::map<std::string, Tensor> state = {{"weight", Tensor::Zeros({2, 3})}};
  try {
    lin.LoadState(state, "ckpt.safetensors");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ckpt.safetensors: missing tensor 'bias'"), std::string::npos) << e.what();
  }
  state["bias"] = Tensor::Zeros({3});
  try {
    lin.LoadState(state, "ckpt.safetensors");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("'bias' has shape (3), expected (2)"), std::string::npos) << e.what();
  }
}

TEST(Conv2dModule, PyTorchLayoutAndFanIn) {
  Rng rng(9);
  nn::Conv2d conv(3, 5, 3, rng, {.pad_h = 1, .pad_w = 1});
  EXPECT_EQ(conv.weight.shape(), Shape({5, 3, 3, 3}));
  for (float v : conv.bias.value().ToVector()) EXPECT_LE(std::abs(v), 1.0 / std::sqrt(27.0));
  EXPECT_EQ(conv(Constant(Tensor::Zeros({2, 3, 8, 8}))).shape(), Shape({2, 5, 8, 8}));
  nn::ConvTranspose1d up(4, 2, 4, rng, 2, 1);
  EXPECT_EQ(up.weight.shape(), Shape({4, 2, 4}));
  EXPECT_EQ(up(Constant(Tensor::Zeros({1, 4, 8}))).shape(), Shape({1, 2, 16}));
}

}  // namespace
}  // namespace g2p
