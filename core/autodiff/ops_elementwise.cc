// Elementwise ops: broadcasting arithmetic, pointwise math and activations, dropout.
#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/random/rng.h"
#include "core/tensor/broadcast.h"
#include "core/tensor/fast_exp.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

// Hands g back to input i, summed over the axes along which that input was broadcast.
template <typename T>
void GiveReduced(GradSink<T>& out, int i, const TensorT<T>& g, const Shape& shape) {
  if (!out.needs(i)) return;
  if (g.shape() == shape) {
    out.Add(i, g);
  } else {
    out.Take(i, SumToShape(g, shape));
  }
}

template <typename T, typename F>
TensorT<T> Binary(const TensorT<T>& a, const TensorT<T>& b, F f) {
  const TensorT<T> ac = a.Contiguous(), bc = b.Contiguous();
  TensorT<T> out = TensorT<T>::Empty(BroadcastShapes(ac.shape(), bc.shape()));
  BinaryBroadcast(ac, bc, out, f);
  return out;
}

template <typename T, typename F>
TensorT<T> Map(const TensorT<T>& x, F f) {
  const TensorT<T> xc = x.Contiguous();
  TensorT<T> y = TensorT<T>::Empty(xc.shape());
  const T* px = xc.data();
  T* py = y.data();
  ParallelFor(xc.numel(), 1 << 16, [&](int64_t lo, int64_t hi) {
    for (int64_t i = lo; i < hi; ++i) py[i] = f(px[i]);
  });
  return y;
}

// A pointwise op y = f(x) whose derivative is dfdx(x, y).
template <typename T, typename F, typename D>
VarT<T> Unary(Op op, const VarT<T>& x, F f, D dfdx) {
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = Map(xv, f);
  return MakeVar<T>(op, y, {x}, [xv, y, dfdx](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dx = TensorT<T>::Empty(xv.shape());
    const T *pg = g.data(), *px = xv.data(), *py = y.data();
    T* pd = dx.data();
    ParallelFor(dx.numel(), 1 << 16, [&](int64_t lo, int64_t hi) {
      for (int64_t i = lo; i < hi; ++i) pd[i] = pg[i] * dfdx(px[i], py[i]);
    });
    out.Take(0, std::move(dx));
  });
}

template <typename T>
T SigmoidOf(T x) {
  return T(1) / (T(1) + ExpOf(-x));
}
template <typename T>
T SoftplusOf(T x) {
  return x > T(20) ? x : std::log1p(std::exp(x));
}

}  // namespace

template <typename T>
VarT<T> Add(const VarT<T>& a, const VarT<T>& b) {
  return MakeVar<T>(Op::kAdd, Binary(a.value(), b.value(), [](T x, T y) { return x + y; }), {a, b},
                    [sa = a.shape(), sb = b.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      GiveReduced(out, 0, g, sa);
                      GiveReduced(out, 1, g, sb);
                    });
}

template <typename T>
VarT<T> Sub(const VarT<T>& a, const VarT<T>& b) {
  return MakeVar<T>(Op::kSub, Binary(a.value(), b.value(), [](T x, T y) { return x - y; }), {a, b},
                    [sa = a.shape(), sb = b.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      GiveReduced(out, 0, g, sa);
                      if (out.needs(1)) GiveReduced(out, 1, Map(g, [](T v) { return -v; }), sb);
                    });
}

template <typename T>
VarT<T> Mul(const VarT<T>& a, const VarT<T>& b) {
  return MakeVar<T>(Op::kMul, Binary(a.value(), b.value(), [](T x, T y) { return x * y; }), {a, b},
                    [](const TensorT<T>& g, const In<T>& in, GradSink<T>& out) {
                      auto mul = [](T x, T y) {
                        return x * y;
                      };
                      if (out.needs(0)) GiveReduced(out, 0, Binary(g, in[1].value(), mul), in[0].shape());
                      if (out.needs(1)) GiveReduced(out, 1, Binary(g, in[0].value(), mul), in[1].shape());
                    });
}

template <typename T>
VarT<T> Div(const VarT<T>& a, const VarT<T>& b) {
  return MakeVar<T>(Op::kDiv, Binary(a.value(), b.value(), [](T x, T y) { return x / y; }), {a, b},
                    [](const TensorT<T>& g, const In<T>& in, GradSink<T>& out) {
                      if (out.needs(0))
                        GiveReduced(out, 0, Binary(g, in[1].value(), [](T x, T y) { return x / y; }), in[0].shape());
                      if (out.needs(1)) {
                        // d(a/b)/db = −a/b²
                        const TensorT<T> q =
                            Binary(in[0].value(), in[1].value(), [](T x, T y) { return -x / (y * y); });
                        GiveReduced(out, 1, Binary(g, q, [](T x, T y) { return x * y; }), in[1].shape());
                      }
                    });
}

template <typename T>
VarT<T> Neg(const VarT<T>& x) {
  return Unary(
      Op::kNeg, x, [](T v) { return -v; }, [](T, T) { return T(-1); });
}

template <typename T>
VarT<T> Scale(const VarT<T>& x, double s) {
  const T k = static_cast<T>(s);
  return Unary(
      Op::kScale, x, [k](T v) { return k * v; }, [k](T, T) { return k; });
}

template <typename T>
VarT<T> AddScalar(const VarT<T>& x, double s) {
  const T k = static_cast<T>(s);
  return Unary(
      Op::kAddScalar, x, [k](T v) { return v + k; }, [](T, T) { return T(1); });
}

template <typename T>
VarT<T> Exp(const VarT<T>& x) {
  return Unary(
      Op::kExp, x, [](T v) { return std::exp(v); }, [](T, T y) { return y; });
}

template <typename T>
VarT<T> Log(const VarT<T>& x) {
  return Unary(
      Op::kLog, x, [](T v) { return std::log(v); }, [](T v, T) { return T(1) / v; });
}

template <typename T>
VarT<T> Sqrt(const VarT<T>& x) {
  return Unary(
      Op::kSqrt, x, [](T v) { return std::sqrt(v); }, [](T, T y) { return T(0.5) / y; });
}

template <typename T>
VarT<T> Pow(const VarT<T>& x, double p) {
  const T e = static_cast<T>(p);
  return Unary(
      Op::kPow, x, [e](T v) { return std::pow(v, e); }, [e](T v, T) { return e * std::pow(v, e - T(1)); });
}

template <typename T>
VarT<T> Abs(const VarT<T>& x) {
  return Unary(
      Op::kAbs, x, [](T v) { return std::abs(v); }, [](T v, T) { return v > 0 ? T(1) : (v < 0 ? T(-1) : T(0)); });
}

template <typename T>
VarT<T> Clamp(const VarT<T>& x, double lo, double hi) {
  const T l = static_cast<T>(lo), h = static_cast<T>(hi);
  return Unary(
      Op::kClamp, x, [l, h](T v) { return std::min(std::max(v, l), h); },
      [l, h](T v, T) { return v >= l && v <= h ? T(1) : T(0); });
}

template <typename T>
VarT<T> Acos(const VarT<T>& x) {
  return Unary(
      Op::kAcos, x, [](T v) { return std::acos(v); }, [](T v, T) { return T(-1) / std::sqrt(T(1) - v * v); });
}

template <typename T>
VarT<T> Relu(const VarT<T>& x) {
  return Unary(
      Op::kRelu, x, [](T v) { return v > 0 ? v : T(0); }, [](T v, T) { return v > 0 ? T(1) : T(0); });
}

template <typename T>
VarT<T> Gelu(const VarT<T>& x) {
  const T inv_sqrt2 = T(1) / std::numbers::sqrt2_v<T>;
  const T inv_sqrt2pi = T(1) / std::sqrt(T(2) * std::numbers::pi_v<T>);
  return Unary(
      Op::kGelu, x, [=](T v) { return T(0.5) * v * (T(1) + std::erf(v * inv_sqrt2)); },
      [=](T v, T) { return T(0.5) * (T(1) + std::erf(v * inv_sqrt2)) + v * inv_sqrt2pi * std::exp(T(-0.5) * v * v); });
}

template <typename T>
VarT<T> Mish(const VarT<T>& x) {
  // tanh(softplus(v)) = n/(n + 2) with n = eᵛ(eᵛ + 2): one exp instead of exp, log1p and tanh
  // (Mish is most of a 1-D UNet's elementwise time). Above 20 the ratio is 1 to float precision
  // and eᵛ would overflow on the way.
  const auto ratio = [](T v) {
    if (v > T(20)) return T(1);
    const T e = ExpOf(v), n = e * (e + T(2));
    return n / (n + T(2));
  };
  return Unary(
      Op::kMish, x, [ratio](T v) { return v * ratio(v); },
      [ratio](T v, T) {
        if (v > T(20)) return T(1);
        const T e = ExpOf(v), n = e * (e + T(2)), d = n + T(2);
        // d/dv [v·n/(n+2)] = n/(n+2) + v·2n′/(n+2)², n′ = 2eᵛ(eᵛ + 1)
        return n / d + v * T(4) * e * (e + T(1)) / (d * d);
      });
}

template <typename T>
VarT<T> Silu(const VarT<T>& x) {
  return Unary(
      Op::kSilu, x, [](T v) { return v * SigmoidOf(v); },
      [](T v, T) {
        const T s = SigmoidOf(v);
        return s * (T(1) + v * (T(1) - s));
      });
}

template <typename T>
VarT<T> Tanh(const VarT<T>& x) {
  return Unary(
      Op::kTanh, x, [](T v) { return std::tanh(v); }, [](T, T y) { return T(1) - y * y; });
}

template <typename T>
VarT<T> Sigmoid(const VarT<T>& x) {
  return Unary(
      Op::kSigmoid, x, [](T v) { return SigmoidOf(v); }, [](T, T y) { return y * (T(1) - y); });
}

template <typename T>
VarT<T> Softplus(const VarT<T>& x) {
  return Unary(
      Op::kSoftplus, x, [](T v) { return SoftplusOf(v); }, [](T v, T) { return v > T(20) ? T(1) : SigmoidOf(v); });
}

// y = x·keep/(1 − p): the keep flags are drawn and applied in one pass each way, and kept as
// bytes (a quarter of a float mask's memory) for the backward pass.
template <typename T>
VarT<T> Dropout(const VarT<T>& x, double p, Rng& rng, bool training) {
  G2P_CHECK(p >= 0.0 && p < 1.0, p);
  if (!training || p == 0.0) return x;
  const TensorT<T> xv = x.value().Contiguous();
  const int64_t n = xv.numel();  // once: numel() is a product over the shape, not a field
  // Not value-initialised: FillKeep writes every flag, and zeroing them first was a serial
  // memset of a few MB per feed-forward block (5 % of ACT's training step).
  const std::shared_ptr<uint8_t[]> keep(new uint8_t[n]);
  rng.FillKeep(keep.get(), n, p);
  const T scale = static_cast<T>(1.0 / (1.0 - p));
  const auto apply = [keep, scale](const TensorT<T>& in) {
    TensorT<T> out = TensorT<T>::Empty(in.shape());
    const T* pi = in.data();
    const uint8_t* k = keep.get();
    T* po = out.data();
    ParallelFor(in.numel(), 1 << 16, [&](int64_t lo, int64_t hi) {
      // A product with the flag, not a select: GCC vectorises this form (flags widened to floats).
      for (int64_t i = lo; i < hi; ++i) po[i] = pi[i] * scale * static_cast<T>(k[i]);
    });
    return out;
  };
  return MakeVar<T>(Op::kDropout, apply(xv), {x}, [apply](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    out.Take(0, apply(g.Contiguous()));
  });
}

#define G2P_INST(T)                                       \
  template VarT<T> Add(const VarT<T>&, const VarT<T>&);   \
  template VarT<T> Sub(const VarT<T>&, const VarT<T>&);   \
  template VarT<T> Mul(const VarT<T>&, const VarT<T>&);   \
  template VarT<T> Div(const VarT<T>&, const VarT<T>&);   \
  template VarT<T> Neg(const VarT<T>&);                   \
  template VarT<T> Scale(const VarT<T>&, double);         \
  template VarT<T> AddScalar(const VarT<T>&, double);     \
  template VarT<T> Exp(const VarT<T>&);                   \
  template VarT<T> Log(const VarT<T>&);                   \
  template VarT<T> Sqrt(const VarT<T>&);                  \
  template VarT<T> Pow(const VarT<T>&, double);           \
  template VarT<T> Abs(const VarT<T>&);                   \
  template VarT<T> Clamp(const VarT<T>&, double, double); \
  template VarT<T> Acos(const VarT<T>&);                  \
  template VarT<T> Relu(const VarT<T>&);                  \
  template VarT<T> Gelu(const VarT<T>&);                  \
  template VarT<T> Mish(const VarT<T>&);                  \
  template VarT<T> Silu(const VarT<T>&);                  \
  template VarT<T> Tanh(const VarT<T>&);                  \
  template VarT<T> Sigmoid(const VarT<T>&);               \
  template VarT<T> Softplus(const VarT<T>&);              \
  template VarT<T> Dropout(const VarT<T>&, double, Rng&, bool);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
