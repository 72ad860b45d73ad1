// Convolutions as GEMMs over im2col columns, a chunk of samples per GEMM: conv2d, conv1d (h = 1)
// and conv-transpose1d (the adjoint of conv1d). Chunks run in parallel; weight gradients are
// summed per chunk and then across chunks in order, so results do not depend on the thread count.
#include <algorithm>
#include <memory>
#include <vector>

#include "core/autodiff/im2col.h"
#include "core/autodiff/instantiate.h"
#include "core/autodiff/ops.h"
#include "core/parallel/parallel.h"
#include "core/tensor/gemm.h"
#include "core/util/check.h"

namespace g2p {
namespace {

template <typename T>
using In = std::vector<VarT<T>>;

// One convolution of n samples: x [n, c, h, w] → y [n, o, ho, wo] with weight [o, c·kh·kw].
// Samples are taken in chunks whose columns sit side by side, [c·kh·kw, m·ho·wo], so one GEMM
// serves a chunk: a 1-D conv over 16 steps is otherwise a GEMM 16 columns wide per sample, all
// overhead. The chunk size depends on the geometry only, never on the thread count.
template <typename T>
struct ConvCore {
  ConvGeometry g;
  int64_t n, o;

  int64_t in_size() const { return g.c * g.h * g.w; }
  int64_t out_size() const { return o * g.cols(); }
  int64_t chunk() const { return std::clamp<int64_t>((256 + g.cols() - 1) / g.cols(), 4, 16); }

  // The columns of samples lo…hi−1 side by side: [rows, m·cols].
  TensorT<T> Columns(const T* x, int64_t lo, int64_t hi) const {
    const int64_t m = hi - lo, width = m * g.cols();
    TensorT<T> cols = TensorT<T>::Empty({g.rows(), width});
    for (int64_t j = 0; j < m; ++j) {
      const T* src = x + (lo + j) * in_size();
      if (!g.identity()) {
        Im2Col(src, g, cols.data() + j * g.cols(), width);
        continue;
      }
      for (int64_t r = 0; r < g.rows(); ++r)
        std::copy_n(src + r * g.cols(), g.cols(), cols.data() + r * width + j * g.cols());
    }
    return cols;
  }

  // Per-sample blocks [o, cols] of samples lo…hi−1 side by side, [o, m·cols], and back.
  void Gather(const T* per_sample, int64_t lo, int64_t hi, T* side_by_side) const {
    const int64_t m = hi - lo, width = m * g.cols();
    for (int64_t j = 0; j < m; ++j)
      for (int64_t oc = 0; oc < o; ++oc)
        std::copy_n(per_sample + (lo + j) * out_size() + oc * g.cols(), g.cols(),
                    side_by_side + oc * width + j * g.cols());
  }

  // Bytes of the columns of all n samples, which Forward can keep for BackwardWeight.
  int64_t columns_bytes() const { return g.rows() * g.cols() * n * static_cast<int64_t>(sizeof(T)); }

  // keep (sized NumChunks(n, chunk())): each chunk's columns, so the weight gradient need not
  // unfold the input again.
  void Forward(const T* x, const T* w, const T* b, T* y, std::vector<TensorT<T>>* keep = nullptr) const {
    ParallelFor(n, chunk(), [&](int64_t lo, int64_t hi) {
      TensorT<T> cols = Columns(x, lo, hi);
      const int64_t width = (hi - lo) * g.cols();
      TensorT<T> out = TensorT<T>::Empty({o, width});
      GemmSerial<T>(false, false, o, width, g.rows(), T(1), w, g.rows(), cols.data(), width, T(0), out.data(), width);
      for (int64_t j = 0; j < hi - lo; ++j)
        for (int64_t oc = 0; oc < o; ++oc) {
          T* yi = y + (lo + j) * out_size() + oc * g.cols();
          const T* src = out.data() + oc * width + j * g.cols();
          const T bias = b ? b[oc] : T(0);
          for (int64_t p = 0; p < g.cols(); ++p) yi[p] = src[p] + bias;
        }
      if (keep) (*keep)[lo / chunk()] = std::move(cols);
    });
  }

  // dx = fold(wᵀ·gy) per sample.
  void BackwardData(const T* w, const T* gy, T* dx) const {
    ParallelFor(n, chunk(), [&](int64_t lo, int64_t hi) {
      const int64_t width = (hi - lo) * g.cols();
      TensorT<T> grads = TensorT<T>::Empty({o, width}), cols = TensorT<T>::Empty({g.rows(), width});
      Gather(gy, lo, hi, grads.data());
      GemmSerial<T>(true, false, g.rows(), width, o, T(1), w, g.rows(), grads.data(), width, T(0), cols.data(), width);
      for (int64_t j = 0; j < hi - lo; ++j) {
        T* dxi = dx + (lo + j) * in_size();
        if (!g.identity()) {
          std::fill(dxi, dxi + in_size(), T(0));
          Col2ImAdd(cols.data() + j * g.cols(), g, dxi, width);
          continue;
        }
        for (int64_t r = 0; r < g.rows(); ++r)
          std::copy_n(cols.data() + r * width + j * g.cols(), g.cols(), dxi + r * g.cols());
      }
    });
  }

  // dw = Σ_i gy_i·cols_iᵀ, db = Σ_i Σ_p gy_i (either may be null): one GEMM per chunk, then the
  // chunks' sums in order.
  void BackwardWeight(const T* x, const T* gy, T* dw, T* db, const std::vector<TensorT<T>>* kept = nullptr) const {
    const int64_t chunks = NumChunks(n, chunk()), wsize = o * g.rows();
    std::vector<TensorT<T>> partial(chunks);
    ParallelFor(n, chunk(), [&](int64_t lo, int64_t hi) {
      TensorT<T>& acc = partial[lo / chunk()];
      acc = TensorT<T>::Empty({wsize + o});
      const int64_t width = (hi - lo) * g.cols();
      TensorT<T> grads = TensorT<T>::Empty({o, width});
      Gather(gy, lo, hi, grads.data());
      if (dw) {
        const TensorT<T> cols = kept ? (*kept)[lo / chunk()] : Columns(x, lo, hi);
        GemmSerial<T>(false, true, o, g.rows(), width, T(1), grads.data(), width, cols.data(), width, T(0), acc.data(),
                      g.rows());
      }
      if (db)
        for (int64_t oc = 0; oc < o; ++oc) {
          T s = 0;
          for (int64_t p = 0; p < width; ++p) s += grads.data()[oc * width + p];
          acc.data()[wsize + oc] = s;
        }
    });
    // Each element sums the chunks in order, split by elements across threads: the same bits.
    const auto sum_chunks = [&](T* dst, int64_t offset, int64_t count) {
      ParallelFor(count, 4096, [&](int64_t lo, int64_t hi) {
        std::fill(dst + lo, dst + hi, T(0));
        for (const auto& acc : partial)
          for (int64_t j = lo; j < hi; ++j) dst[j] += acc.data()[offset + j];
      });
    };
    if (dw) sum_chunks(dw, 0, wsize);
    if (db) sum_chunks(db, wsize, o);
  }
};

template <typename T>
VarT<T> ConvImpl(Op op, const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, const ConvCore<T>& core,
                 const Shape& out_shape) {
  const TensorT<T> xv = x.value().Contiguous(), wv = w.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty(out_shape);
  // Training keeps the unfolded input for the weight gradient (a UNet's convolution: about a MB
  // each) rather than unfolding it again; not beyond kKeepColumnsBytes, where memory matters more.
  constexpr int64_t kKeepColumnsBytes = int64_t{32} << 20;
  std::shared_ptr<std::vector<TensorT<T>>> kept;  // null: BackwardWeight unfolds again
  if (GradEnabled() && w.requires_grad() && !core.g.identity() && core.columns_bytes() <= kKeepColumnsBytes)
    kept = std::make_shared<std::vector<TensorT<T>>>(NumChunks(core.n, core.chunk()));
  core.Forward(xv.data(), wv.data(), b.defined() ? b.value().data() : nullptr, y.data(), kept.get());
  std::vector<VarT<T>> inputs = {x, w};
  if (b.defined()) inputs.push_back(b);
  return MakeVar<T>(op, y, inputs, [core, xv, wv, kept](const TensorT<T>& g, const In<T>& in, GradSink<T>& out) {
    if (out.needs(0)) {
      TensorT<T> dx = TensorT<T>::Empty(xv.shape());
      core.BackwardData(wv.data(), g.data(), dx.data());
      out.Take(0, std::move(dx));
    }
    const bool need_b = in.size() == 3 && out.needs(2);
    if (out.needs(1) || need_b) {
      TensorT<T> dw = TensorT<T>::Empty(wv.shape()), db;
      if (need_b) db = TensorT<T>::Empty(in[2].shape());
      core.BackwardWeight(xv.data(), g.data(), dw.data(), need_b ? db.data() : nullptr, kept.get());
      out.Take(1, std::move(dw));
      if (need_b) out.Take(2, std::move(db));
    }
  });
}

void CheckBias(const Shape& b, int64_t channels) {
  G2P_CHECK(b.size() == 1 && b[0] == channels, ToString(b), channels);
}

}  // namespace

template <typename T>
VarT<T> Conv2d(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, const Conv2dArgs& a) {
  G2P_CHECK(x.dim() == 4 && w.dim() == 4 && x.size(1) == w.size(1), ToString(x.shape()), ToString(w.shape()));
  if (b.defined()) CheckBias(b.shape(), w.size(0));
  const ConvGeometry g = MakeConvGeometry(x.size(1), x.size(2), x.size(3), w.size(2), w.size(3), a.stride_h, a.stride_w,
                                          a.pad_h, a.pad_w, a.dilation_h, a.dilation_w);
  const ConvCore<T> core{g, x.size(0), w.size(0)};
  return ConvImpl(Op::kConv2d, x, w, b, core, {x.size(0), w.size(0), g.ho, g.wo});
}

template <typename T>
VarT<T> Conv1d(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, int stride, int padding, int dilation) {
  G2P_CHECK(x.dim() == 3 && w.dim() == 3 && x.size(1) == w.size(1), ToString(x.shape()), ToString(w.shape()));
  if (b.defined()) CheckBias(b.shape(), w.size(0));
  const ConvGeometry g = MakeConvGeometry(x.size(1), 1, x.size(2), 1, w.size(2), 1, stride, 0, padding, 1, dilation);
  const ConvCore<T> core{g, x.size(0), w.size(0)};
  return ConvImpl(Op::kConv1d, x, w, b, core, {x.size(0), w.size(0), g.wo});
}

template <typename T>
VarT<T> ConvTranspose1d(const VarT<T>& x, const VarT<T>& w, const VarT<T>& b, int stride, int padding,
                        int output_padding, int dilation) {
  G2P_CHECK(x.dim() == 3 && w.dim() == 3 && x.size(1) == w.size(0), ToString(x.shape()), ToString(w.shape()));
  G2P_CHECK(output_padding >= 0 && (output_padding < stride || output_padding < dilation), output_padding, stride);
  const int64_t n = x.size(0), cin = w.size(0), cout = w.size(1), k = w.size(2), l = x.size(2);
  if (b.defined()) CheckBias(b.shape(), cout);
  const int64_t lout = (l - 1) * stride - 2 * padding + dilation * (k - 1) + output_padding + 1;
  G2P_CHECK(lout > 0, l, stride, padding, k);
  // The adjoint of a conv1d from [cout, lout] to [cin, l] whose weight [cin, cout·k] is w itself.
  const ConvGeometry g = MakeConvGeometry(cout, 1, lout, 1, k, 1, stride, 0, padding, 1, dilation);
  G2P_CHECK(g.wo == l, g.wo, l);
  const ConvCore<T> core{g, n, cin};
  const TensorT<T> xv = x.value().Contiguous(), wv = w.value().Contiguous();
  TensorT<T> y = TensorT<T>::Empty({n, cout, lout});
  core.BackwardData(wv.data(), xv.data(), y.data());
  if (b.defined())
    for (int64_t i = 0; i < n * cout; ++i)
      for (int64_t p = 0; p < lout; ++p) y.data()[i * lout + p] += b.value().data()[i % cout];
  std::vector<VarT<T>> inputs = {x, w};
  if (b.defined()) inputs.push_back(b);
  return MakeVar<T>(Op::kConvTranspose1d, y, inputs,
                    [core, xv, wv, n, cout, lout](const TensorT<T>& g, const In<T>& in, GradSink<T>& out) {
                      if (out.needs(0)) {  // dx = conv1d(g, w)
                        TensorT<T> dx = TensorT<T>::Empty(xv.shape());
                        core.Forward(g.data(), wv.data(), nullptr, dx.data());
                        out.Take(0, std::move(dx));
                      }
                      if (out.needs(1)) {  // dw = Σ x·unfold(g)ᵀ
                        TensorT<T> dw = TensorT<T>::Empty(wv.shape());
                        core.BackwardWeight(g.data(), xv.data(), dw.data(), nullptr);
                        out.Take(1, std::move(dw));
                      }
                      if (in.size() == 3 && out.needs(2)) {
                        TensorT<T> db = TensorT<T>::Zeros({cout});
                        for (int64_t i = 0; i < n * cout; ++i)
                          for (int64_t p = 0; p < lout; ++p) db.data()[i % cout] += g.data()[i * lout + p];
                        out.Take(2, std::move(db));
                      }
                    });
}

#define G2P_INST(T)                                                                           \
  template VarT<T> Conv2d(const VarT<T>&, const VarT<T>&, const VarT<T>&, const Conv2dArgs&); \
  template VarT<T> Conv1d(const VarT<T>&, const VarT<T>&, const VarT<T>&, int, int, int);     \
  template VarT<T> ConvTranspose1d(const VarT<T>&, const VarT<T>&, const VarT<T>&, int, int, int, int);
G2P_INSTANTIATE_FOR_FLOATS(G2P_INST)
#undef G2P_INST

}  // namespace g2p
