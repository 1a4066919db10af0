#include "coordinator/nn/linear.hpp"

#include <algorithm>
#include <cstdint>
#include <stdexcept>
#include <type_traits>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#define PRIVFLOCK_LINEAR_AVX2 1
#endif

namespace privflock::nn {

#ifdef PRIVFLOCK_LINEAR_AVX2
namespace {

// Horizontal sums of eight 8-float accumulators: lane i of the result is
// ((a_i[0]+a_i[1]) + (a_i[2]+a_i[3])) + ((a_i[4]+a_i[5]) + (a_i[6]+a_i[7])).
inline __m256 reduce8(__m256 a0, __m256 a1, __m256 a2, __m256 a3, __m256 a4, __m256 a5, __m256 a6,
                      __m256 a7) {
  const __m256 u0 = _mm256_hadd_ps(_mm256_hadd_ps(a0, a1), _mm256_hadd_ps(a2, a3));
  const __m256 u1 = _mm256_hadd_ps(_mm256_hadd_ps(a4, a5), _mm256_hadd_ps(a6, a7));
  return _mm256_add_ps(_mm256_permute2f128_ps(u0, u1, 0x20), _mm256_permute2f128_ps(u0, u1, 0x31));
}

// y(o, b) = Σ_k W[o][k] x[b][k] + bias[o] for row-major W (out × in), x and y
// column-major (in × B) and (out × B). W is read in place (no packing: for
// inference batches the packing of fc1's 0.9 MB weight would cost as much as
// the product). Tiles of 4 outputs × 2 samples, 8 FMA lanes along k, a
// masked tail, then reduce8(); a tile that overhangs the matrix repeats its
// last row / column and stores only the valid part, so every y(o, b) is
// computed by exactly the same operations wherever it lies: the result does
// not depend on the batch size, a sample's position in the batch, or any
// buffer's alignment.
void linear_forward_avx2(const float* W, const float* bias, int in, int out, const float* x, int batch,
                         float* y) {
  alignas(32) static constexpr std::int32_t kMask[16] = {-1, -1, -1, -1, -1, -1, -1, -1, 0, 0, 0, 0, 0, 0, 0, 0};
  const int kmain = in / 8 * 8;
  const __m256i tail = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(kMask + 8 - (in - kmain)));
  for (int o0 = 0; o0 < out; o0 += 4) {
    const float* const wr0 = W + static_cast<std::size_t>(o0) * in;
    const float* const wr1 = W + static_cast<std::size_t>(std::min(o0 + 1, out - 1)) * in;
    const float* const wr2 = W + static_cast<std::size_t>(std::min(o0 + 2, out - 1)) * in;
    const float* const wr3 = W + static_cast<std::size_t>(std::min(o0 + 3, out - 1)) * in;
    float b4[4];
    for (int i = 0; i < 4; ++i) b4[i] = bias[std::min(o0 + i, out - 1)];
    const __m256 bv = _mm256_setr_ps(b4[0], b4[1], b4[2], b4[3], b4[0], b4[1], b4[2], b4[3]);
    for (int b0 = 0; b0 < batch; b0 += 2) {
      const float* x0 = x + static_cast<std::size_t>(b0) * in;
      const float* x1 = x + static_cast<std::size_t>(std::min(b0 + 1, batch - 1)) * in;
      __m256 a00 = _mm256_setzero_ps(), a10 = a00, a20 = a00, a30 = a00;
      __m256 a01 = a00, a11 = a00, a21 = a00, a31 = a00;
      for (int k = 0; k < kmain; k += 8) {
        const __m256 v0 = _mm256_loadu_ps(x0 + k), v1 = _mm256_loadu_ps(x1 + k);
        const __m256 w0 = _mm256_loadu_ps(wr0 + k), w1 = _mm256_loadu_ps(wr1 + k);
        a00 = _mm256_fmadd_ps(w0, v0, a00);
        a01 = _mm256_fmadd_ps(w0, v1, a01);
        a10 = _mm256_fmadd_ps(w1, v0, a10);
        a11 = _mm256_fmadd_ps(w1, v1, a11);
        const __m256 w2 = _mm256_loadu_ps(wr2 + k), w3 = _mm256_loadu_ps(wr3 + k);
        a20 = _mm256_fmadd_ps(w2, v0, a20);
        a21 = _mm256_fmadd_ps(w2, v1, a21);
        a30 = _mm256_fmadd_ps(w3, v0, a30);
        a31 = _mm256_fmadd_ps(w3, v1, a31);
      }
      if (kmain < in) {
        const __m256 v0 = _mm256_maskload_ps(x0 + kmain, tail), v1 = _mm256_maskload_ps(x1 + kmain, tail);
        const __m256 w0 = _mm256_maskload_ps(wr0 + kmain, tail), w1 = _mm256_maskload_ps(wr1 + kmain, tail);
        const __m256 w2 = _mm256_maskload_ps(wr2 + kmain, tail), w3 = _mm256_maskload_ps(wr3 + kmain, tail);
        a00 = _mm256_fmadd_ps(w0, v0, a00);
        a01 = _mm256_fmadd_ps(w0, v1, a01);
        a10 = _mm256_fmadd_ps(w1, v0, a10);
        a11 = _mm256_fmadd_ps(w1, v1, a11);
        a20 = _mm256_fmadd_ps(w2, v0, a20);
        a21 = _mm256_fmadd_ps(w2, v1, a21);
        a30 = _mm256_fmadd_ps(w3, v0, a30);
        a31 = _mm256_fmadd_ps(w3, v1, a31);
      }
      // Lanes 0–3: outputs o0…o0+3 of sample b0; lanes 4–7: of sample b0+1.
      const __m256 r = _mm256_add_ps(reduce8(a00, a10, a20, a30, a01, a11, a21, a31), bv);
      alignas(32) float rv[8];
      _mm256_store_ps(rv, r);
      const int no = std::min(4, out - o0), nb = std::min(2, batch - b0);
      for (int j = 0; j < nb; ++j) {
        float* yc = y + static_cast<std::size_t>(b0 + j) * out + o0;
        for (int i = 0; i < no; ++i) yc[i] = rv[4 * j + i];
      }
    }
  }
}

}  // namespace
#endif

template <class T>
Linear<T>::Linear(int in_features, int out_features)
    : in_(in_features),
      out_(out_features),
      weight_("weight", {out_features, in_features}),
      bias_("bias", {out_features}) {
  if (in_features < 1 || out_features < 1) throw std::invalid_argument("Linear: sizes must be >= 1");
}

template <class T>
void Linear<T>::forward(const T* x, int batch, T* y) {
  x_ = x;
  batch_ = batch;
#ifdef PRIVFLOCK_LINEAR_AVX2
  if constexpr (std::is_same_v<T, float>) {
    linear_forward_avx2(weight_.value.data(), bias_.value.data(), in_, out_, x, batch, y);
    return;
  }
#endif
  // Row-major W (out × in) is column-major Wᵀ (in × out).
  ConstMatrixMap<T> Wt(weight_.value.data(), in_, out_);
  ConstMatrixMap<T> X(x, in_, batch);
  MatrixMap<T> Y(y, out_, batch);
  ConstVectorMap<T> b(bias_.value.data(), out_);
  Y.noalias() = Wt.transpose() * X;
  Y.colwise() += b;
}

template <class T>
void Linear<T>::backward(const T* dy, T* dx) {
  ConstMatrixMap<T> X(x_, in_, batch_);
  ConstMatrixMap<T> dY(dy, out_, batch_);
  MatrixMap<T> dWt(weight_.grad.data(), in_, out_);
  dWt.noalias() = X * dY.transpose();
  // db = Σ_b dY(:, b), column by column in batch order (not Eigen's
  // rowwise().sum(), whose rounding depends on db's alignment).
  T* db = bias_.grad.data();
  std::copy(dy, dy + out_, db);
  for (int b = 1; b < batch_; ++b) {
    const T* col = dy + static_cast<std::size_t>(b) * out_;
    for (int o = 0; o < out_; ++o) db[o] += col[o];
  }
  if (dx != nullptr) {
    ConstMatrixMap<T> Wt(weight_.value.data(), in_, out_);
    MatrixMap<T> dX(dx, in_, batch_);
    dX.noalias() = Wt * dY;
  }
}

template class Linear<float>;
template class Linear<double>;

}  // namespace privflock::nn
