// Spatial ops on [N, C, H, W] maps: bilinear ×2 upsampling, average pools, spatial soft-argmax.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

// Source taps for one axis of ×2 upsampling with align_corners=False (PyTorch's rule:
// src = (dst + 0.5) / 2 − 0.5, clamped at 0; the upper tap clamps at the border).
struct Taps {
  std::vector<int64_t> i0, i1;
  std::vector<double> w0, w1;
};
Taps UpsampleTaps(int64_t in) {
  Taps t;
  for (int64_t o = 0; o < 2 * in; ++o) {
    const double src = std::max(0.0, (o + 0.5) / 2.0 - 0.5);
    const int64_t i0 = std::min<int64_t>(static_cast<int64_t>(src), in - 1);
    const int64_t i1 = std::min<int64_t>(i0 + 1, in - 1);
    const double l1 = src - i0;
    t.i0.push_back(i0);
    t.i1.push_back(i1);
    t.w0.push_back(1.0 - l1);
    t.w1.push_back(l1);
  }
  return t;
}

}  // namespace

template <typename T>
VarT<T> UpsampleBilinear2x(const VarT<T>& x) {
  G2P_CHECK(x.dim() == 4, ToString(x.shape()));
  const int64_t planes = x.size(0) * x.size(1), h = x.size(2), w = x.size(3);
  const Taps ty = UpsampleTaps(h), tx = UpsampleTaps(w);
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty({x.size(0), x.size(1), 2 * h, 2 * w});
  ParallelFor(planes, 8, [&](int64_t lo, int64_t hi) {
    for (int64_t p = lo; p < hi; ++p) {
      const T* src = xv.data() + p * h * w;
      T* dst = y.data() + p * 4 * h * w;
      for (int64_t oy = 0; oy < 2 * h; ++oy) {
        const T* r0 = src + ty.i0[oy] * w;
        const T* r1 = src + ty.i1[oy] * w;
        const T a = static_cast<T>(ty.w0[oy]), b = static_cast<T>(ty.w1[oy]);
        for (int64_t ox = 0; ox < 2 * w; ++ox) {
          const T c = static_cast<T>(tx.w0[ox]), d = static_cast<T>(tx.w1[ox]);
          dst[oy * 2 * w + ox] =
              a * (c * r0[tx.i0[ox]] + d * r0[tx.i1[ox]]) + b * (c * r1[tx.i0[ox]] + d * r1[tx.i1[ox]]);
        }
      }
    }
  });
  return MakeVar<T>(Op::kUpsampleBilinear2x, y, {x},
                    [ty, tx, planes, h, w, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      TensorT<T> dx = TensorT<T>::Zeros(xs);
                      ParallelFor(planes, 8, [&](int64_t lo, int64_t hi) {
                        for (int64_t p = lo; p < hi; ++p) {
                          const T* gp = g.data() + p * 4 * h * w;
                          T* dp = dx.data() + p * h * w;
                          for (int64_t oy = 0; oy < 2 * h; ++oy) {
                            T* r0 = dp + ty.i0[oy] * w;
                            T* r1 = dp + ty.i1[oy] * w;
                            const T a = static_cast<T>(ty.w0[oy]), b = static_cast<T>(ty.w1[oy]);
                            for (int64_t ox = 0; ox < 2 * w; ++ox) {
                              const T v = gp[oy * 2 * w + ox];
                              const T c = static_cast<T>(tx.w0[ox]), d = static_cast<T>(tx.w1[ox]);
                              r0[tx.i0[ox]] += a * c * v;
                              r0[tx.i1[ox]] += a * d * v;
                              r1[tx.i0[ox]] += b * c * v;
                              r1[tx.i1[ox]] += b * d * v;
                            }
                          }
                        }
                      });
                      out.Take(0, std::move(dx));
                    });
}

template <typename T>
VarT<T> AvgPool2d(const VarT<T>& x, int kernel, int stride, int padding) {
  G2P_CHECK(x.dim() == 4 && kernel > 0 && stride > 0 && padding >= 0 && 2 * padding <= kernel, ToString(x.shape()),
            kernel, stride, padding);
  const int64_t planes = x.size(0) * x.size(1), h = x.size(2), w = x.size(3);
  const int64_t ho = (h + 2 * padding - kernel) / stride + 1, wo = (w + 2 * padding - kernel) / stride + 1;
  G2P_CHECK(ho > 0 && wo > 0, ToString(x.shape()), kernel);
  const T inv = T(1) / static_cast<T>(kernel * kernel);  // count_include_pad=True, PyTorch's default
  // Calls f(input offset, output offset) for every (window tap, output cell) pair of one plane.
  auto for_taps = [=](auto&& f) {
    for (int64_t oy = 0; oy < ho; ++oy)
      for (int64_t ox = 0; ox < wo; ++ox)
        for (int64_t ky = 0; ky < kernel; ++ky)
          for (int64_t kx = 0; kx < kernel; ++kx) {
            const int64_t iy = oy * stride - padding + ky, ix = ox * stride - padding + kx;
            if (iy >= 0 && iy < h && ix >= 0 && ix < w) f(iy * w + ix, oy * wo + ox);
          }
  };
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Zeros({x.size(0), x.size(1), ho, wo});
  for (int64_t p = 0; p < planes; ++p)
    for_taps([&](int64_t i, int64_t o) { y.data()[p * ho * wo + o] += inv * xv.data()[p * h * w + i]; });
  return MakeVar<T>(Op::kAvgPool2d, y, {x}, [=, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dx = TensorT<T>::Zeros(xs);
    for (int64_t p = 0; p < planes; ++p)
      for_taps([&](int64_t i, int64_t o) { dx.data()[p * h * w + i] += inv * g.data()[p * ho * wo + o]; });
    out.Take(0, std::move(dx));
  });
}

template <typename T>
VarT<T> GlobalAvgPool(const VarT<T>& x) {
  G2P_CHECK(x.dim() == 4, ToString(x.shape()));
  const int64_t planes = x.size(0) * x.size(1), area = x.size(2) * x.size(3);
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty({x.size(0), x.size(1)});
  for (int64_t p = 0; p < planes; ++p) {
    T s = 0;
    for (int64_t i = 0; i < area; ++i) s += xv.data()[p * area + i];
    y.data()[p] = s / static_cast<T>(area);
  }
  return MakeVar<T>(Op::kGlobalAvgPool, y, {x},
                    [planes, area, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      TensorT<T> dx = TensorT<T>::Empty(xs);
                      for (int64_t p = 0; p < planes; ++p)
                        std::fill(dx.data() + p * area, dx.data() + (p + 1) * area, g.data()[p] / static_cast<T>(area));
                      out.Take(0, std::move(dx));
                    });
}

template <typename T>
VarT<T> SpatialSoftArgmax(const VarT<T>& x) {
  G2P_CHECK(x.dim() >= 2, ToString(x.shape()));
  const int64_t h = x.size(-2), w = x.size(-1), area = h * w, maps = x.value().numel() / area;
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> prob = TensorT<T>::Empty(xv.shape());
  Shape out_shape(x.shape().begin(), x.shape().end() - 2);
  out_shape.push_back(2);
  TensorT<T> y = TensorT<T>::Empty(out_shape);
  ParallelFor(maps, 16, [&](int64_t lo, int64_t hi) {
    for (int64_t m = lo; m < hi; ++m) {
      const T* in = xv.data() + m * area;
      T* p = prob.data() + m * area;
      const T mx = *std::max_element(in, in + area);
      T sum = 0;
      for (int64_t i = 0; i < area; ++i) sum += (p[i] = std::exp(in[i] - mx));
      T u = 0, v = 0;
      for (int64_t i = 0; i < area; ++i) {
        p[i] /= sum;
        u += p[i] * (static_cast<T>(i % w) + T(0.5)) / static_cast<T>(w);
        v += p[i] * (static_cast<T>(i / w) + T(0.5)) / static_cast<T>(h);
      }
      y.data()[2 * m] = u;
      y.data()[2 * m + 1] = v;
    }
  });
  return MakeVar<T>(
      Op::kSpatialSoftArgmax, y, {x}, [prob, y, h, w, area, maps](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
        // d u / d x_k = p_k (u_k − u), likewise for v.
        TensorT<T> dx = TensorT<T>::Empty(prob.shape());
        ParallelFor(maps, 16, [&](int64_t lo, int64_t hi) {
          for (int64_t m = lo; m < hi; ++m) {
            const T u = y.data()[2 * m], v = y.data()[2 * m + 1], gu = g.data()[2 * m], gv = g.data()[2 * m + 1];
            for (int64_t i = 0; i < area; ++i) {
              const T uk = (static_cast<T>(i % w) + T(0.5)) / static_cast<T>(w);
              const T vk = (static_cast<T>(i / w) + T(0.5)) / static_cast<T>(h);
              dx.data()[m * area + i] = prob.data()[m * area + i] * (gu * (uk - u) + gv * (vk - v));
            }
          }
        });
        out.Take(0, std::move(dx));
      });
}

#define G2P_INST(T)                                          \
  template VarT<T> UpsampleBilinear2x(const VarT<T>&);       \
  template VarT<T> AvgPool2d(const VarT<T>&, int, int, int); \
  template VarT<T> GlobalAvgPool(const VarT<T>&);            \
  template VarT<T> SpatialSoftArgmax(const VarT<T>&);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
