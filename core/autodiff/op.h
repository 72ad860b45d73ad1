// The op table: every differentiable operation has a tag here, so the gradient-check suite can
// prove it covers all of them (tests/core/gradcheck_ops_test.cc walks each case's graph).
#pragma once

#include <array>
#include <cstdint>
#include <string_view>

namespace g2p {

// clang-format off
#define G2P_OPS(X)                                                                  \
  X(Leaf)                                                                           \
  /* ops_elementwise.cc */                                                          \
  X(Add) X(Sub) X(Mul) X(Div) X(Neg) X(Scale) X(AddScalar)                          \
  X(Exp) X(Log) X(Sqrt) X(Pow) X(Abs) X(Clamp) X(Acos)                              \
  X(Relu) X(Gelu) X(Mish) X(Silu) X(Tanh) X(Sigmoid) X(Softplus) X(Dropout)         \
  /* ops_linalg.cc */                                                               \
  X(MatMul) X(BatchedMatMul) X(Linear)                                              \
  /* ops_reduce.cc */                                                               \
  X(Sum) X(Mean) X(Max) X(Softmax) X(LogSoftmax)                                    \
  /* ops_norm.cc */                                                                 \
  X(LayerNorm) X(GroupNorm) X(RmsNorm)                                              \
  /* ops_conv.cc */                                                                 \
  X(Conv1d) X(Conv2d) X(ConvTranspose1d)                                            \
  /* ops_spatial.cc */                                                              \
  X(UpsampleBilinear2x) X(AvgPool2d) X(GlobalAvgPool) X(SpatialSoftArgmax)          \
  X(TopKReadout) X(TapSum)                                                          \
  /* ops_shape.cc */                                                                \
  X(Reshape) X(Permute) X(Slice) X(Concat) X(Stack) X(IndexSelect) X(Gather)        \
  X(Embedding)                                                                      \
  /* ops_attention.cc */                                                            \
  X(Attention) X(Rope)
// clang-format on

enum class Op : uint8_t {
#define G2P_OP_ENUM(name) k##name,
  G2P_OPS(G2P_OP_ENUM)
#undef G2P_OP_ENUM
      kCount
};

inline constexpr int kNumOps = static_cast<int>(Op::kCount);

inline constexpr std::array<std::string_view, kNumOps> kOpNames = {
#define G2P_OP_NAME(name) #name,
    G2P_OPS(G2P_OP_NAME)
#undef G2P_OP_NAME
};
static_assert(kOpNames.size() == 53, "op added or removed: update the gradient-check table");

inline std::string_view OpName(Op op) {
  return kOpNames[static_cast<int>(op)];
}

}  // namespace g2p
