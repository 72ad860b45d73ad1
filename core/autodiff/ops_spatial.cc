// Spatial ops on [N, C, H, W] maps: bilinear ×2 upsampling, average pools, spatial soft-argmax, the
// top-K readout and the tap sum of a convolution.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/util/check.h"

namespace g2p {
namespace {

// A map's softmax into p (max-subtracted, so large logits do not overflow).
template <typename T>
void SoftmaxMap(const T* in, T* p, int64_t area) {
  const T mx = *std::max_element(in, in + area);
  T sum = 0;
  for (int64_t i = 0; i < area; ++i) sum += (p[i] = std::exp(in[i] - mx));
  for (int64_t i = 0; i < area; ++i) p[i] /= sum;
}

template <typename T>
using In = std::vector<VarT<T>>;

// Bilinear ×2 with align_corners=False is separable with constant weights: output 2i samples
// src = i − ¼ (¾·x[i] + ¼·x[i−1]), output 2i+1 samples i + ¼ (¾·x[i] + ¼·x[i+1]), indices
// clamped at the borders as PyTorch clamps src. Each pass is a contiguous, vectorisable loop.
template <typename T>
void Upsample2xLine(const T* x, int64_t n, T* y) {  // y[2n] from x[n]
  for (int64_t i = 0; i < n; ++i) {
    const T lo = x[i > 0 ? i - 1 : 0], hi = x[i + 1 < n ? i + 1 : n - 1];
    y[2 * i] = T(0.75) * x[i] + T(0.25) * lo;
    y[2 * i + 1] = T(0.75) * x[i] + T(0.25) * hi;
  }
}

template <typename T>
void Upsample2xLineAdjoint(const T* g, int64_t n, T* dx) {  // dx[n] += adjoint of g[2n]
  for (int64_t i = 0; i < n; ++i) {
    dx[i] += T(0.75) * (g[2 * i] + g[2 * i + 1]);
    dx[i > 0 ? i - 1 : 0] += T(0.25) * g[2 * i];
    dx[i + 1 < n ? i + 1 : n - 1] += T(0.25) * g[2 * i + 1];
  }
}

// dst = a·p + b·q over n elements.
template <typename T>
void Blend(const T* p, T a, const T* q, T b, int64_t n, T* dst) {
  for (int64_t j = 0; j < n; ++j) dst[j] = a * p[j] + b * q[j];
}

}  // namespace

template <typename T>
VarT<T> UpsampleBilinear2x(const VarT<T>& x) {
  G2P_CHECK(x.dim() == 4, ToString(x.shape()));
  const int64_t planes = x.size(0) * x.size(1), h = x.size(2), w = x.size(3), w2 = 2 * w;
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty({x.size(0), x.size(1), 2 * h, w2});
  ParallelFor(planes, 8, [&](int64_t lo, int64_t hi) {
    TensorT<T> rows = TensorT<T>::Empty({h, w2});  // the plane widened, then blended vertically
    for (int64_t p = lo; p < hi; ++p) {
      const T* src = xv.data() + p * h * w;
      T* dst = y.data() + p * 2 * h * w2;
      T* r = rows.data();
      for (int64_t i = 0; i < h; ++i) Upsample2xLine(src + i * w, w, r + i * w2);
      for (int64_t i = 0; i < h; ++i) {
        const T* up = r + (i > 0 ? i - 1 : 0) * w2;
        const T* down = r + (i + 1 < h ? i + 1 : h - 1) * w2;
        Blend(r + i * w2, T(0.75), up, T(0.25), w2, dst + 2 * i * w2);
        Blend(r + i * w2, T(0.75), down, T(0.25), w2, dst + (2 * i + 1) * w2);
      }
    }
  });
  return MakeVar<T>(Op::kUpsampleBilinear2x, y, {x},
                    [planes, h, w, w2, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      TensorT<T> dx = TensorT<T>::Zeros(xs);
                      ParallelFor(planes, 8, [&](int64_t lo, int64_t hi) {
                        TensorT<T> rows = TensorT<T>::Empty({h, w2});
                        for (int64_t p = lo; p < hi; ++p) {
                          const T* gp = g.data() + p * 2 * h * w2;
                          T* r = rows.data();
                          // Vertical adjoint: each input row collects ¾ of its two output rows
                          // and ¼ of its neighbours' (clamped at the borders).
                          std::fill(r, r + h * w2, T(0));
                          for (int64_t i = 0; i < h; ++i) {
                            const T* g0 = gp + 2 * i * w2;
                            const T* g1 = g0 + w2;
                            T* up = r + (i > 0 ? i - 1 : 0) * w2;
                            T* down = r + (i + 1 < h ? i + 1 : h - 1) * w2;
                            T* mid = r + i * w2;
                            for (int64_t j = 0; j < w2; ++j) {
                              mid[j] += T(0.75) * (g0[j] + g1[j]);
                              up[j] += T(0.25) * g0[j];
                              down[j] += T(0.25) * g1[j];
                            }
                          }
                          for (int64_t i = 0; i < h; ++i)
                            Upsample2xLineAdjoint(r + i * w2, w, dx.data() + (p * h + i) * w);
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
  // Calls f(input offset, output offset) for every (window tap, output cell) pair of one plane,
  // output cells in order and each cell's taps in order.
  auto for_taps = [=](auto&& f) {
    for (int64_t oy = 0; oy < ho; ++oy)
      for (int64_t ox = 0; ox < wo; ++ox)
        for (int64_t ky = 0; ky < kernel; ++ky)
          for (int64_t kx = 0; kx < kernel; ++kx) {
            const int64_t iy = oy * stride - padding + ky, ix = ox * stride - padding + kx;
            if (iy >= 0 && iy < h && ix >= 0 && ix < w) f(iy * w + ix, oy * wo + ox);
          }
  };
  // Planes are independent and each sums its taps in one order: split across threads, the bits
  // do not depend on the thread count. Each output cell's taps come together, so the forward sums
  // them in a register (an add through memory per tap was a sixth of Diffusion Policy's step).
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Zeros({x.size(0), x.size(1), ho, wo});
  const T* px = xv.data();
  T* py = y.data();
  ParallelFor(planes, 16, [=](int64_t lo, int64_t hi) {
    for (int64_t p = lo; p < hi; ++p) {
      const T* in = px + p * h * w;
      T* cells = py + p * ho * wo;
      if (padding == 0) {  // every tap inside: the same sums in the same order, without the tests
        for (int64_t oy = 0; oy < ho; ++oy)
          for (int64_t ox = 0; ox < wo; ++ox) {
            const T* window = in + oy * stride * w + ox * stride;
            T sum = 0;
            for (int64_t ky = 0; ky < kernel; ++ky)
              for (int64_t kx = 0; kx < kernel; ++kx) sum += inv * window[ky * w + kx];
            cells[oy * wo + ox] = sum;
          }
        continue;
      }
      int64_t cell = -1;
      T sum = 0;
      for_taps([&](int64_t i, int64_t o) {
        if (o != cell) {
          if (cell >= 0) cells[cell] = sum;
          cell = o;
          sum = 0;
        }
        sum += inv * in[i];
      });
      if (cell >= 0) cells[cell] = sum;
    }
  });
  return MakeVar<T>(Op::kAvgPool2d, y, {x}, [=, xs = x.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
    TensorT<T> dx = TensorT<T>::Zeros(xs);
    const T* pg = g.data();
    T* pdx = dx.data();
    ParallelFor(planes, 16, [=](int64_t lo, int64_t hi) {
      for (int64_t p = lo; p < hi; ++p) {
        T* grad_in = pdx + p * h * w;
        const T* grad_out = pg + p * ho * wo;
        for_taps([&](int64_t i, int64_t o) { grad_in[i] += inv * grad_out[o]; });
      }
    });
    out.Take(0, std::move(dx));
  });
}

template <typename T>
VarT<T> GlobalAvgPool(const VarT<T>& x) {
  G2P_CHECK(x.dim() == 4, ToString(x.shape()));
  const int64_t planes = x.size(0) * x.size(1), area = x.size(2) * x.size(3);
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty({x.size(0), x.size(1)});
  // Each plane sums its cells in order, eight planes at a time: eight independent chains of adds
  // instead of one, the same bits.
  constexpr int64_t kPlanes = 8;
  const T* px = xv.data();
  T* py = y.data();
  ParallelFor(planes, 16, [=](int64_t lo, int64_t hi) {
    int64_t p = lo;
    for (; p + kPlanes <= hi; p += kPlanes) {
      T s[kPlanes] = {};
      for (int64_t i = 0; i < area; ++i)
        for (int64_t l = 0; l < kPlanes; ++l) s[l] += px[(p + l) * area + i];
      for (int64_t l = 0; l < kPlanes; ++l) py[p + l] = s[l] / static_cast<T>(area);
    }
    for (; p < hi; ++p) {
      T s = 0;
      for (int64_t i = 0; i < area; ++i) s += px[p * area + i];
      py[p] = s / static_cast<T>(area);
    }
  });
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
      SoftmaxMap(in, p, area);
      // Rows and columns as loops, not i / w and i % w per cell (two integer divisions each);
      // the same expressions in the same order, so the same bits.
      T u = 0, v = 0;
      for (int64_t iy = 0, i = 0; iy < h; ++iy)
        for (int64_t ix = 0; ix < w; ++ix, ++i) {
          u += p[i] * (static_cast<T>(ix) + T(0.5)) / static_cast<T>(w);
          v += p[i] * (static_cast<T>(iy) + T(0.5)) / static_cast<T>(h);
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
            const T* pm = prob.data() + m * area;
            T* dm = dx.data() + m * area;
            for (int64_t iy = 0; iy < h; ++iy) {
              const T vk = (static_cast<T>(iy) + T(0.5)) / static_cast<T>(h);
              for (int64_t ix = 0; ix < w; ++ix) {
                const T uk = (static_cast<T>(ix) + T(0.5)) / static_cast<T>(w);
                dm[iy * w + ix] = pm[iy * w + ix] * (gu * (uk - u) + gv * (vk - v));
              }
            }
          }
        });
        out.Take(0, std::move(dx));
      });
}

template <typename T>
VarT<T> TopKReadout(const VarT<T>& x, int k, int window, int nms) {
  G2P_CHECK(x.dim() == 3 && k >= 1 && window >= 0 && nms >= 0, ToString(x.shape()), k, window, nms);
  const int64_t n = x.size(0), h = x.size(1), w = x.size(2), area = h * w;
  const TensorT<T> xv = x.value().Contiguous();
  TensorT<T> prob = TensorT<T>::Empty(xv.shape());
  TensorT<T> y = TensorT<T>::Empty({n, k, 3});
  std::vector<int64_t> peaks(static_cast<size_t>(n * k));
  ParallelFor(n, 4, [&](int64_t lo, int64_t hi) {
    std::vector<char> suppressed(static_cast<size_t>(area));
    for (int64_t m = lo; m < hi; ++m) {
      const T* in = xv.data() + m * area;
      T* p = prob.data() + m * area;
      SoftmaxMap(in, p, area);
      std::fill(suppressed.begin(), suppressed.end(), 0);
      for (int i = 0; i < k; ++i) {
        int64_t best = -1;
        for (int64_t c = 0; c < area; ++c)
          if (!suppressed[c] && (best < 0 || in[c] > in[best])) best = c;
        if (best < 0) best = peaks[m * k + i - 1];  // everything suppressed: repeat the last peak
        peaks[m * k + i] = best;
        const int64_t py = best / w, px = best % w;
        for (int64_t yy = std::max<int64_t>(0, py - nms); yy <= std::min<int64_t>(h - 1, py + nms); ++yy)
          for (int64_t xx = std::max<int64_t>(0, px - nms); xx <= std::min<int64_t>(w - 1, px + nms); ++xx)
            suppressed[yy * w + xx] = 1;
        T s = 0, u = 0, v = 0;
        for (int64_t yy = std::max<int64_t>(0, py - window); yy <= std::min<int64_t>(h - 1, py + window); ++yy)
          for (int64_t xx = std::max<int64_t>(0, px - window); xx <= std::min<int64_t>(w - 1, px + window); ++xx) {
            const T q = p[yy * w + xx];
            s += q;
            u += q * (static_cast<T>(xx) + T(0.5)) / static_cast<T>(w);
            v += q * (static_cast<T>(yy) + T(0.5)) / static_cast<T>(h);
          }
        T* out = y.data() + (m * k + i) * 3;
        out[0] = u / s;
        out[1] = v / s;
        out[2] = s;
      }
    }
  });
  return MakeVar<T>(Op::kTopKReadout, y, {x},
                    [prob, y, peaks, n, h, w, area, k, window](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      // dL/dp_j over each window, then through the softmax: dx_c = p_c (q_c − Σ p q).
                      TensorT<T> dx = TensorT<T>::Zeros(prob.shape());
                      ParallelFor(n, 4, [&](int64_t lo, int64_t hi) {
                        std::vector<T> q(static_cast<size_t>(area));
                        for (int64_t m = lo; m < hi; ++m) {
                          std::fill(q.begin(), q.end(), T(0));
                          for (int i = 0; i < k; ++i) {
                            const T* yi = y.data() + (m * k + i) * 3;
                            const T* gi = g.data() + (m * k + i) * 3;
                            const int64_t py = peaks[m * k + i] / w, px = peaks[m * k + i] % w;
                            for (int64_t yy = std::max<int64_t>(0, py - window);
                                 yy <= std::min<int64_t>(h - 1, py + window); ++yy)
                              for (int64_t xx = std::max<int64_t>(0, px - window);
                                   xx <= std::min<int64_t>(w - 1, px + window); ++xx) {
                                const T uc = (static_cast<T>(xx) + T(0.5)) / static_cast<T>(w);
                                const T vc = (static_cast<T>(yy) + T(0.5)) / static_cast<T>(h);
                                q[yy * w + xx] += gi[2] + (gi[0] * (uc - yi[0]) + gi[1] * (vc - yi[1])) / yi[2];
                              }
                          }
                          const T* p = prob.data() + m * area;
                          T pq = 0;
                          for (int64_t c = 0; c < area; ++c) pq += p[c] * q[c];
                          for (int64_t c = 0; c < area; ++c) dx.data()[m * area + c] = p[c] * (q[c] - pq);
                        }
                      });
                      out.Take(0, std::move(dx));
                    });
}

namespace {

// dst[i, j] += src[i + di, j + dj] wherever both are inside the h×w plane.
template <typename T>
void AddShifted(const T* src, int64_t h, int64_t w, int64_t di, int64_t dj, T* dst) {
  const int64_t i0 = std::max<int64_t>(0, -di), i1 = std::min(h, h - di);
  const int64_t j0 = std::max<int64_t>(0, -dj), j1 = std::min(w, w - dj);
  for (int64_t i = i0; i < i1; ++i) {
    const T* s = src + (i + di) * w + dj;
    T* d = dst + i * w;
    for (int64_t j = j0; j < j1; ++j) d[j] += s[j];
  }
}

}  // namespace

template <typename T>
VarT<T> TapSum(const VarT<T>& z, int k) {
  G2P_CHECK(z.dim() == 4 && k > 0 && k % 2 == 1 && z.size(1) % (k * k) == 0, ToString(z.shape()), k);
  const int64_t n = z.size(0), o = z.size(1) / (k * k), h = z.size(2), w = z.size(3), area = h * w, r = k / 2;
  const TensorT<T> zv = z.value().Contiguous();
  TensorT<T> y = TensorT<T>::Zeros({n, o, h, w});
  // Plane (n, oc) of y gathers tap t's plane (n, t·O + oc) shifted by (a − r, b − r).
  ParallelFor(n * o, 8, [&](int64_t lo, int64_t hi) {
    for (int64_t p = lo; p < hi; ++p)
      for (int64_t t = 0; t < k * k; ++t)
        AddShifted(zv.data() + ((p / o) * k * k * o + t * o + p % o) * area, h, w, t / k - r, t % k - r,
                   y.data() + p * area);
  });
  return MakeVar<T>(Op::kTapSum, y, {z},
                    [n, o, h, w, area, k, r, zs = z.shape()](const TensorT<T>& g, const In<T>&, GradSink<T>& out) {
                      TensorT<T> dz = TensorT<T>::Zeros(zs);  // the adjoint: each tap's plane is g shifted back
                      ParallelFor(n * o, 8, [&](int64_t lo, int64_t hi) {
                        for (int64_t p = lo; p < hi; ++p)
                          for (int64_t t = 0; t < k * k; ++t)
                            AddShifted(g.data() + p * area, h, w, r - t / k, r - t % k,
                                       dz.data() + ((p / o) * k * k * o + t * o + p % o) * area);
                      });
                      out.Take(0, std::move(dz));
                    });
}

#define G2P_INST(T)                                            \
  template VarT<T> UpsampleBilinear2x(const VarT<T>&);         \
  template VarT<T> AvgPool2d(const VarT<T>&, int, int, int);   \
  template VarT<T> GlobalAvgPool(const VarT<T>&);              \
  template VarT<T> SpatialSoftArgmax(const VarT<T>&);          \
  template VarT<T> TopKReadout(const VarT<T>&, int, int, int); \
  template VarT<T> TapSum(const VarT<T>&, int);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
