#include "coordinator/nn/conv2d.hpp"

#include <algorithm>
#include <stdexcept>

namespace privflock::nn {

template <class T>
Conv2d3x3<T>::Conv2d3x3(int in_channels, int out_channels, int height, int width)
    : cin_(in_channels),
      cout_(out_channels),
      h_(height),
      w_(width),
      weight_("weight", {out_channels, in_channels, 3, 3}),
      bias_("bias", {out_channels}) {
  if (in_channels < 1 || out_channels < 1 || height < 1 || width < 1)
    throw std::invalid_argument("Conv2d3x3: sizes must be >= 1");
  const int P = h_ * w_;
  mask_.assign(static_cast<std::size_t>(9) * P, 0);
  for (int kh = 0; kh < 3; ++kh)
    for (int kw = 0; kw < 3; ++kw) {
      const int t = kh * 3 + kw;
      offset_[t] = (kh - 1) * w_ + (kw - 1);
      for (int hh = 0; hh < h_; ++hh)
        for (int ww = 0; ww < w_; ++ww) {
          const int sh = hh + kh - 1, sw = ww + kw - 1;
          mask_[static_cast<std::size_t>(t) * P + hh * w_ + ww] = (sh >= 0 && sh < h_ && sw >= 0 && sw < w_) ? -1 : 0;
        }
    }
}

template <class T>
void Conv2d3x3<T>::forward(const T* x, int batch, T* y) {
  batch_ = batch;
  const int P = h_ * w_;
  const Eigen::Index rows = static_cast<Eigen::Index>(batch) * P;
  const int K = cin_ * 9;
  T* cols = cols_.get(static_cast<std::size_t>(rows) * K);
  // im2col: cols(b·P + h·W + w, c·9 + kh·3 + kw) = x[b][c][h+kh-1][w+kw-1] or 0.
  // Reads go through a copy padded by w + 1 values either side, so that a
  // tap's shifted read of the first or last plane stays in bounds; reads
  // outside the image are masked to 0 (a select, so the compiler vectorises).
  const std::size_t pad = static_cast<std::size_t>(w_) + 1;
  const std::size_t n = static_cast<std::size_t>(rows) * cin_;
  T* xp = padded_.get(n + 2 * pad);
  std::fill(xp, xp + pad, T(0));
  std::copy(x, x + n, xp + pad);
  std::fill(xp + pad + n, xp + n + 2 * pad, T(0));
  for (int c = 0; c < cin_; ++c) {
    for (int t = 0; t < 9; ++t) {
      T* col = cols + static_cast<std::size_t>(c * 9 + t) * rows;
      const std::int32_t* __restrict m = mask_.data() + static_cast<std::size_t>(t) * P;
      for (int b = 0; b < batch; ++b) {
        const T* src = xp + pad + (static_cast<std::size_t>(b) * cin_ + c) * P + offset_[t];
        T* __restrict out = col + static_cast<std::size_t>(b) * P;
        for (int o = 0; o < P; ++o) {
          const T v = src[o];  // always in bounds (padding), so read unconditionally
          out[o] = m[o] != 0 ? v : T(0);
        }
      }
    }
  }
  ConstMatrixMap<T> C(cols, rows, K);
  // weight is row-major [Cout][K], i.e. column-major (K × Cout) = Wᵀ.
  ConstMatrixMap<T> Wt(weight_.value.data(), K, cout_);
  MatrixMap<T> Y(y, rows, cout_);
  Y.noalias() = C * Wt;
  for (int o = 0; o < cout_; ++o) Y.col(o).array() += bias_.value[o];
}

template <class T>
void Conv2d3x3<T>::backward(const T* dy, T* dx) {
  const int P = h_ * w_;
  const Eigen::Index rows = static_cast<Eigen::Index>(batch_) * P;
  const int K = cin_ * 9;
  ConstMatrixMap<T> C(cols_.data(), rows, K);
  ConstMatrixMap<T> dY(dy, rows, cout_);
  MatrixMap<T> dWt(weight_.grad.data(), K, cout_);
  dWt.noalias() = C.transpose() * dY;
  for (int o = 0; o < cout_; ++o) bias_.grad[o] = lane_sum(dy + static_cast<std::size_t>(o) * rows, static_cast<std::size_t>(rows));
  if (dx == nullptr) return;
  T* dcols = dcols_.get(static_cast<std::size_t>(rows) * K);
  MatrixMap<T> dC(dcols, rows, K);
  ConstMatrixMap<T> Wt(weight_.value.data(), K, cout_);
  dC.noalias() = dY * Wt.transpose();
  // col2im: scatter-add each column entry back to the input pixel it came from.
  std::fill(dx, dx + static_cast<std::size_t>(batch_) * cin_ * P, T(0));
  for (int c = 0; c < cin_; ++c) {
    for (int kh = 0; kh < 3; ++kh) {
      for (int kw = 0; kw < 3; ++kw) {
        const T* col = dcols + static_cast<std::size_t>(c * 9 + kh * 3 + kw) * rows;
        for (int b = 0; b < batch_; ++b) {
          T* plane = dx + (static_cast<std::size_t>(b) * cin_ + c) * P;
          const T* in = col + static_cast<std::size_t>(b) * P;
          for (int hh = 0; hh < h_; ++hh) {
            const int sh = hh + kh - 1;
            if (sh < 0 || sh >= h_) continue;
            for (int ww = 0; ww < w_; ++ww) {
              const int sw = ww + kw - 1;
              if (sw >= 0 && sw < w_) plane[sh * w_ + sw] += in[hh * w_ + ww];
            }
          }
        }
      }
    }
  }
}

template class Conv2d3x3<float>;
template class Conv2d3x3<double>;

}  // namespace privflock::nn
