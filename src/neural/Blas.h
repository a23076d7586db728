#pragma once
// CBLAS from the system BLAS (OpenBLAS through Debian's alternatives), called directly by the
// fast CPU decoders: a decoding step is a handful of small products, and LibTorch's per-call
// dispatch would cost more than the arithmetic. Declared here because Debian ships no cblas.h
// with libblas-dev.

extern "C" void cblas_sgemv(int order, int trans, int m, int n, float alpha, const float* a, int lda, const float* x,
                            int incX, float beta, float* y, int incY);

namespace autowpt::neural::blas {

inline constexpr int kRowMajor = 101, kNoTrans = 111, kTrans = 112;

/// y = A·x for a row-major A (rows × cols, rows lda apart).
inline void matVec(const float* a, int rows, int cols, int lda, const float* x, float* y) {
  cblas_sgemv(kRowMajor, kNoTrans, rows, cols, 1.0f, a, lda, x, 1, 0.0f, y, 1);
}
/// y = A·x + y.
inline void matVecAdd(const float* a, int rows, int cols, int lda, const float* x, float* y) {
  cblas_sgemv(kRowMajor, kNoTrans, rows, cols, 1.0f, a, lda, x, 1, 1.0f, y, 1);
}
/// y = Aᵀ·x.
inline void matTVec(const float* a, int rows, int cols, int lda, const float* x, float* y) {
  cblas_sgemv(kRowMajor, kTrans, rows, cols, 1.0f, a, lda, x, 1, 0.0f, y, 1);
}

}  // namespace autowpt::neural::blas
