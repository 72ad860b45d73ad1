// im2col / col2im for strided, padded, dilated 2-D convolution (1-D uses h = 1).
#include "core/autodiff/im2col.h"

#include <cstring>

#include "core/util/check.h"

namespace g2p {

ConvGeometry MakeConvGeometry(int64_t c, int64_t h, int64_t w, int64_t kh, int64_t kw, int64_t sh, int64_t sw,
                              int64_t ph, int64_t pw, int64_t dh, int64_t dw) {
  ConvGeometry g{c, h, w, kh, kw, sh, sw, ph, pw, dh, dw, 0, 0};
  G2P_CHECK(sh > 0 && sw > 0 && dh > 0 && dw > 0 && ph >= 0 && pw >= 0, sh, sw, dh, dw, ph, pw);
  g.ho = (h + 2 * ph - dh * (kh - 1) - 1) / sh + 1;
  g.wo = (w + 2 * pw - dw * (kw - 1) - 1) / sw + 1;
  G2P_CHECK(g.ho > 0 && g.wo > 0, "kernel larger than padded input", h, w, kh, kw);
  return g;
}

template <typename T>
void Im2Col(const T* image, const ConvGeometry& g, T* columns, int64_t ld) {
  for (int64_t ch = 0; ch < g.c; ++ch)
    for (int64_t ki = 0; ki < g.kh; ++ki)
      for (int64_t kj = 0; kj < g.kw; ++kj) {
        T* row = columns + ((ch * g.kh + ki) * g.kw + kj) * ld;
        for (int64_t oy = 0; oy < g.ho; ++oy) {
          const int64_t iy = oy * g.sh - g.ph + ki * g.dh;
          T* out = row + oy * g.wo;
          if (iy < 0 || iy >= g.h) {
            std::memset(out, 0, g.wo * sizeof(T));
            continue;
          }
          const T* in = image + (ch * g.h + iy) * g.w;
          const int64_t x0 = -g.pw + kj * g.dw;
          if (g.sw == 1 && x0 >= 0 && x0 + g.wo <= g.w) {  // the common interior case
            std::memcpy(out, in + x0, g.wo * sizeof(T));
            continue;
          }
          for (int64_t ox = 0; ox < g.wo; ++ox) {
            const int64_t ix = x0 + ox * g.sw;
            out[ox] = (ix >= 0 && ix < g.w) ? in[ix] : T(0);
          }
        }
      }
}

template <typename T>
void Col2ImAdd(const T* columns, const ConvGeometry& g, T* image, int64_t ld) {
  for (int64_t ch = 0; ch < g.c; ++ch)
    for (int64_t ki = 0; ki < g.kh; ++ki)
      for (int64_t kj = 0; kj < g.kw; ++kj) {
        const T* row = columns + ((ch * g.kh + ki) * g.kw + kj) * ld;
        for (int64_t oy = 0; oy < g.ho; ++oy) {
          const int64_t iy = oy * g.sh - g.ph + ki * g.dh;
          if (iy < 0 || iy >= g.h) continue;
          T* in = image + (ch * g.h + iy) * g.w;
          const T* col = row + oy * g.wo;
          for (int64_t ox = 0; ox < g.wo; ++ox) {
            const int64_t ix = ox * g.sw - g.pw + kj * g.dw;
            if (ix >= 0 && ix < g.w) in[ix] += col[ox];
          }
        }
      }
}

template void Im2Col(const float*, const ConvGeometry&, float*, int64_t);
template void Im2Col(const double*, const ConvGeometry&, double*, int64_t);
template void Col2ImAdd(const float*, const ConvGeometry&, float*, int64_t);
template void Col2ImAdd(const double*, const ConvGeometry&, double*, int64_t);

}  // namespace g2p
