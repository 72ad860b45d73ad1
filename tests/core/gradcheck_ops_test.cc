// Every op through one finite-difference harness, in float64 (the op table's contract).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "core/testing/gradcheck.h"

namespace g2p {
namespace {

using testing::GradCheck;
using In = std::vector<Var64>;

// How a case's inputs are drawn: kinks and domains of the ops decide it.
enum class Domain { kAny, kPositive, kUnit, kAwayFromZero };

struct Case {
  std::string name;
  std::vector<Shape> shapes;
  std::function<Var64(const In&)> f;
  Domain domain = Domain::kAny;
};

void PrintTo(const Case& c, std::ostream* os) {
  *os << c.name;
}

Tensor64 Draw(const Shape& s, Domain d, uint64_t stream) {
  Tensor64 t = Tensor64::Empty(s);
  Rng rng(11, stream);
  rng.FillUniform(t, -1.0, 1.0);
  for (int64_t i = 0; i < t.numel(); ++i) {
    double& x = t.data()[i];
    switch (d) {
      case Domain::kPositive:
        x = 0.5 + std::abs(x);
        break;
      case Domain::kUnit:
        x *= 0.9;
        break;
      case Domain::kAwayFromZero:
        x = (x < 0 ? -1 : 1) * (0.1 + std::abs(x));
        break;
      case Domain::kAny:
        x *= 2.0;
        break;
    }
  }
  return t;
}

Tensor64 CausalMask(int64_t n) {
  Tensor64 m = Tensor64::Zeros({n, n});
  for (int64_t i = 0; i < n; ++i)
    for (int64_t j = i + 1; j < n; ++j) m.data()[i * n + j] = -std::numeric_limits<double>::infinity();
  return m;
}

std::vector<Case> Cases() {
  const Var64 none;
  return {
      {"add_broadcast",
       {{2, 3}, {3}},
       [](const In& x) {
         return x[0] + x[1];
       }},
      {"sub_broadcast",
       {{2, 1, 3}, {4, 1}},
       [](const In& x) {
         return x[0] - x[1];
       }},
      {"mul_broadcast",
       {{2, 3, 4}, {3, 1}},
       [](const In& x) {
         return x[0] * x[1];
       }},
      {"div", {{2, 3}, {2, 3}}, [](const In& x) { return x[0] / x[1]; }, Domain::kPositive},
      {"neg",
       {{5}},
       [](const In& x) {
         return -x[0];
       }},
      {"scale",
       {{2, 2}},
       [](const In& x) {
         return Scale(x[0], -1.5);
       }},
      {"add_scalar",
       {{3}},
       [](const In& x) {
         return AddScalar(x[0], 2.0);
       }},
      {"matmul",
       {{2, 3, 4}, {4, 5}},
       [](const In& x) {
         return MatMul(x[0], x[1]);
       }},
      {"batched_matmul",
       {{2, 3, 4}, {2, 4, 2}},
       [](const In& x) {
         return BatchedMatMul(x[0], x[1]);
       }},
      {"linear",
       {{2, 3, 4}, {5, 4}, {5}},
       [](const In& x) {
         return Linear(x[0], x[1], x[2]);
       }},
      {"linear_no_bias",
       {{3, 4}, {2, 4}},
       [none](const In& x) {
         return Linear(x[0], x[1], none);
       }},
      {"sum_axes",
       {{2, 3, 4}},
       [](const In& x) {
         return Sum(x[0], {0, 2});
       }},
      {"sum_keepdim",
       {{2, 3, 4}},
       [](const In& x) {
         return Sum(x[0], {-1}, true);
       }},
      {"sum_all",
       {{2, 3}},
       [](const In& x) {
         return Sum(x[0]);
       }},
      {"mean_axes",
       {{2, 3, 4}},
       [](const In& x) {
         return Mean(x[0], {1});
       }},
      {"mean_all",
       {{4, 2}},
       [](const In& x) {
         return Mean(x[0]);
       }},
      {"max_axis",
       {{3, 4, 2}},
       [](const In& x) {
         return Max(x[0], 1);
       }},
      {"exp",
       {{6}},
       [](const In& x) {
         return Exp(x[0]);
       }},
      {"log", {{6}}, [](const In& x) { return Log(x[0]); }, Domain::kPositive},
      {"sqrt", {{6}}, [](const In& x) { return Sqrt(x[0]); }, Domain::kPositive},
      {"pow", {{6}}, [](const In& x) { return Pow(x[0], 2.5); }, Domain::kPositive},
      {"abs", {{6}}, [](const In& x) { return Abs(x[0]); }, Domain::kAwayFromZero},
      {"clamp", {{8}}, [](const In& x) { return Clamp(x[0], -0.55, 0.45); }, Domain::kUnit},
      {"acos", {{6}}, [](const In& x) { return Acos(x[0]); }, Domain::kUnit},
      {"relu", {{8}}, [](const In& x) { return Relu(x[0]); }, Domain::kAwayFromZero},
      {"gelu",
       {{8}},
       [](const In& x) {
         return Gelu(x[0]);
       }},
      {"mish",
       {{8}},
       [](const In& x) {
         return Mish(x[0]);
       }},
      {"silu",
       {{8}},
       [](const In& x) {
         return Silu(x[0]);
       }},
      {"tanh",
       {{8}},
       [](const In& x) {
         return Tanh(x[0]);
       }},
      {"sigmoid",
       {{8}},
       [](const In& x) {
         return Sigmoid(x[0]);
       }},
      {"softplus",
       {{8}},
       [](const In& x) {
         return Softplus(Scale(x[0], 15.0));
       }},
      {"softmax_mid_axis",
       {{2, 3, 4}},
       [](const In& x) {
         return Softmax(x[0], 1);
       }},
      {"log_softmax_last",
       {{2, 5}},
       [](const In& x) {
         return LogSoftmax(x[0], -1);
       }},
      {"layer_norm",
       {{2, 3, 4}, {4}, {4}},
       [](const In& x) {
         return LayerNorm(x[0], x[1], x[2], 1e-5);
       }},
      {"group_norm",
       {{2, 4, 3, 3}, {4}, {4}},
       [](const In& x) {
         return GroupNorm(x[0], 2, x[1], x[2], 1e-5);
       }},
      {"conv2d_stride_pad",
       {{2, 3, 6, 5}, {4, 3, 3, 3}, {4}},
       [](const In& x) {
         return Conv2d(x[0], x[1], x[2], {.stride_h = 2, .stride_w = 1, .pad_h = 1, .pad_w = 1});
       }},
      {"conv2d_dilation",
       {{1, 2, 7, 7}, {3, 2, 3, 2}, {3}},
       [](const In& x) {
         return Conv2d(x[0], x[1], x[2], {.pad_h = 2, .pad_w = 1, .dilation_h = 2, .dilation_w = 3});
       }},
      {"conv2d_1x1_no_bias",
       {{2, 3, 4, 4}, {2, 3, 1, 1}},
       [none](const In& x) {
         return Conv2d(x[0], x[1], none, {});
       }},
      {"conv1d",
       {{2, 3, 9}, {4, 3, 3}, {4}},
       [](const In& x) {
         return Conv1d(x[0], x[1], x[2], 2, 1, 2);
       }},
      {"conv_transpose1d",
       {{2, 3, 5}, {3, 2, 3}, {2}},
       [](const In& x) {
         return ConvTranspose1d(x[0], x[1], x[2], 2, 1, 1, 1);
       }},
      // The 1-D UNet of Diffusion Policy: its same-length k=5 conv, GroupNorm over [N, C, T], the
      // Upsample1d transposed conv (k 4, stride 2, padding 1) and FiLM (Mish → Linear → scale and
      // shift per channel).
      {"conv1d_same_k5",
       {{2, 3, 8}, {4, 3, 5}, {4}},
       [](const In& x) {
         return Conv1d(x[0], x[1], x[2], 1, 2);
       }},
      {"rms_norm",
       {{3, 5}, {5}},
       [](const In& x) {
         return RmsNorm(x[0], x[1], 1e-6);
       }},
      {"rms_norm_3d_small_eps_dominates",
       {{2, 2, 4}, {4}},
       [](const In& x) {
         return RmsNorm(Scale(x[0], 0.01), x[1], 1e-2);
       }},
      {"group_norm_1d",
       {{2, 8, 5}, {8}, {8}},
       [](const In& x) {
         return GroupNorm(x[0], 4, x[1], x[2], 1e-5);
       }},
      {"conv_transpose1d_upsample",
       {{2, 4, 4}, {4, 4, 4}, {4}},
       [](const In& x) {
         return ConvTranspose1d(x[0], x[1], x[2], 2, 1, 0, 1);
       }},
      {"film",
       {{2, 3, 5}, {2, 4}, {6, 4}, {6}},
       [](const In& x) {
         const Var64 embed = Linear(Mish(x[1]), x[2], x[3]);  // [N, 2C]
         const Var64 scale = Reshape(Slice(embed, 1, 0, 3), {2, 3, 1}),
                     shift = Reshape(Slice(embed, 1, 3, 6), {2, 3, 1});
         return scale * x[0] + shift;
       }},
      {"upsample_bilinear2x",
       {{2, 2, 3, 4}},
       [](const In& x) {
         return UpsampleBilinear2x(x[0]);
       }},
      {"tap_sum",
       {{2, 9 * 2, 3, 4}},
       [](const In& x) {
         return TapSum(x[0], 3);
       }},
      {"avg_pool2d",
       {{1, 2, 5, 5}},
       [](const In& x) {
         return AvgPool2d(x[0], 3, 2, 1);
       }},
      {"global_avg_pool",
       {{2, 3, 2, 3}},
       [](const In& x) {
         return GlobalAvgPool(x[0]);
       }},
      {"concat",
       {{2, 3}, {2, 1}},
       [](const In& x) {
         return Concat<double>({x[0], x[1]}, 1);
       }},
      {"stack",
       {{2, 3}, {2, 3}},
       [](const In& x) {
         return Stack<double>({x[0], x[1]}, 1);
       }},
      {"index_select",
       {{4, 3}},
       [](const In& x) {
         return IndexSelect(x[0], 0, {3, 1, 1});
       }},
      {"gather",
       {{3, 4}},
       [](const In& x) {
         return Gather(x[0], 1, {0, 3, 3, 1, 2, 0}, {3, 2});
       }},
      {"embedding",
       {{5, 3}},
       [](const In& x) {
         return Embedding(x[0], {4, 0, 4, 2}, {2, 2});
       }},
      {"dropout",
       {{4, 5}},
       [](const In& x) {
         Rng rng(3);
         return Dropout(x[0], 0.3, rng, true);
       }},
      {"spatial_soft_argmax",
       {{2, 3, 4}},
       [](const In& x) {
         return SpatialSoftArgmax(x[0]);
       }},
      {"topk_readout_three_peaks_overlapping_windows",
       {{2, 8, 8}},
       [](const In& x) {
         return TopKReadout(x[0], 3, 2, 1);
       }},
      {"attention_causal",
       {{1, 4, 6}, {1, 4, 6}, {1, 4, 4}},
       [](const In& x) {
         return Attention(x[0], x[1], x[2], 2, CausalMask(4));
       }},
      {"attention_packed_qkv_views",
       {{2, 3, 12}},
       [](const In& x) {
         return Attention(Slice(x[0], 2, 0, 4), Slice(x[0], 2, 4, 8), Slice(x[0], 2, 8, 12), 2, CausalMask(3));
       }},
      {"rope_two_heads_positions_per_token",
       {{2, 3, 8}},
       [](const In& x) {
         return Rope(x[0], {0, 1, 2, 5, 6, 9}, 2, 10.0);
       }},
      {"rope_on_a_packed_qkv_view",
       {{1, 4, 12}},
       [](const In& x) {
         return Rope(Slice(x[0], 2, 4, 8), {3, 2, 1, 0}, 1);
       }},
      {"attention_cross_unmasked",
       {{2, 3, 2}, {2, 5, 2}, {2, 5, 3}},
       [](const In& x) {
         return Attention(x[0], x[1], x[2], 1, Tensor64());
       }},
      {"reshape",
       {{2, 6}},
       [](const In& x) {
         return Reshape(x[0], {3, -1});
       }},
      {"permute",
       {{2, 3, 4}},
       [](const In& x) {
         return Permute(x[0], {2, 0, 1});
       }},
      {"slice_step",
       {{3, 7}},
       [](const In& x) {
         return Slice(x[0], 1, 1, 6, 2);
       }},
  };
}

class OpGradient : public ::testing::TestWithParam<Case> {};

TEST_P(OpGradient, MatchesCentralDifferences) {
  const Case& c = GetParam();
  std::vector<Tensor64> inputs;
  for (size_t i = 0; i < c.shapes.size(); ++i) inputs.push_back(Draw(c.shapes[i], c.domain, i));
  const auto report = GradCheck(c.f, inputs);
  EXPECT_TRUE(report.ok) << c.name << ": worst " << report.worst;
}

INSTANTIATE_TEST_SUITE_P(AllOps, OpGradient, ::testing::ValuesIn(Cases()),
                         [](const auto& info) { return info.param.name; });

// The table above must exercise every op of core/autodiff/op.h: an op added without a case
// here fails this test.
TEST(OpGradientTable, CoversEveryOp) {
  std::set<Op> seen;
  for (const Case& c : Cases()) {
    std::vector<Tensor64> inputs;
    for (size_t i = 0; i < c.shapes.size(); ++i) inputs.push_back(Draw(c.shapes[i], c.domain, i));
    std::vector<Var64> leaves;
    for (const auto& t : inputs) leaves.emplace_back(t, true);
    VisitGraph<double>(c.f(leaves), [&](const Var64& v) { seen.insert(v.op()); });
  }
  for (int i = 0; i < kNumOps; ++i)
    EXPECT_TRUE(seen.count(static_cast<Op>(i))) << "no gradient check covers op " << kOpNames[i];
}

}  // namespace
}  // namespace g2p
