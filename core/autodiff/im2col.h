// im2col / col2im: unfold a [C, H, W] image into [C·kh·kw, Ho·Wo] columns so a convolution is
// one GEMM, and fold columns back (accumulating) for its input gradient.
#pragma once

#include <cstdint>

namespace g2p {

struct ConvGeometry {
  int64_t c, h, w;  // input channels and size
  int64_t kh, kw;   // kernel
  int64_t sh, sw, ph, pw, dh, dw;
  int64_t ho, wo;  // output size
  int64_t rows() const { return c * kh * kw; }
  int64_t cols() const { return ho * wo; }
  bool identity() const {  // a 1×1, stride-1, unpadded conv: the image already is the column matrix
    return kh == 1 && kw == 1 && sh == 1 && sw == 1 && ph == 0 && pw == 0 && ho == h && wo == w;
  }
};

ConvGeometry MakeConvGeometry(int64_t c, int64_t h, int64_t w, int64_t kh, int64_t kw, int64_t sh, int64_t sw,
                              int64_t ph, int64_t pw, int64_t dh, int64_t dw);

// Column row r starts at columns + r·ld: ld = cols() for a matrix of its own, wider to write one
// sample's columns straight into a matrix of several samples side by side.
template <typename T>
void Im2Col(const T* image, const ConvGeometry& g, T* columns, int64_t ld);
template <typename T>
void Col2ImAdd(const T* columns, const ConvGeometry& g, T* image, int64_t ld);  // image += fold(columns)

}  // namespace g2p
