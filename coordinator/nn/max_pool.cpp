#include "coordinator/nn/max_pool.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace privflock::nn {

template <class T>
MaxPool3x3<T>::MaxPool3x3(int channels, int height, int width)
    : channels_(channels), h_(height), w_(width) {
  if (channels < 1 || height < 1 || width < 1)
    throw std::invalid_argument("MaxPool3x3: sizes must be >= 1");
  const int P = h_ * w_;
  mask_.assign(static_cast<std::size_t>(9) * P, 0);
  source_.assign(static_cast<std::size_t>(9) * P, 0);
  for (int dh = -1; dh <= 1; ++dh)
    for (int dw = -1; dw <= 1; ++dw) {
      const int k = (dh + 1) * 3 + (dw + 1);
      offset_[k] = dh * w_ + dw;
      for (int oh = 0; oh < h_; ++oh)
        for (int ow = 0; ow < w_; ++ow) {
          const int o = oh * w_ + ow, ih = oh + dh, iw = ow + dw;
          const bool inside = ih >= 0 && ih < h_ && iw >= 0 && iw < w_;
          mask_[static_cast<std::size_t>(k) * P + o] = inside ? -1 : 0;
          source_[static_cast<std::size_t>(k) * P + o] = inside ? ih * w_ + iw : 0;
        }
    }
  // The window's first input in scan order: slot (−1, −1) clipped to the image.
  first_.resize(P);
  for (int oh = 0; oh < h_; ++oh)
    for (int ow = 0; ow < w_; ++ow) first_[oh * w_ + ow] = std::max(oh - 1, 0) * w_ + std::max(ow - 1, 0);
}

template <class T>
void MaxPool3x3<T>::forward(const T* x, int batch, T* y) {
  batch_ = batch;
  const int P = h_ * w_;
  const std::size_t planes = static_cast<std::size_t>(batch) * channels_;
  const std::size_t n = planes * P;
  std::int32_t* arg = argmax_.get(n);
  // A copy with pad() extra values at both ends, so that every slot's read is
  // in bounds; reads outside a window are masked off, whatever they hold.
  T* xp = padded_.get(n + 2 * pad());
  std::fill(xp, xp + pad(), T(0));
  std::copy(x, x + n, xp + pad());
  std::fill(xp + pad() + n, xp + n + 2 * pad(), T(0));
  // Planes layout is [ch][b][h][w]: every (ch, b) image is P contiguous values.
  // Each output folds its window's inputs in row-major scan order: a value
  // replaces the best so far if strictly greater (ties keep the earliest) or
  // NaN (a NaN always wins); the best starts at −∞ with the window's first
  // input, as a scan over the window alone. Slot by slot over a whole plane,
  // so the compiler vectorises across outputs.
  for (std::size_t q = 0; q < planes; ++q) {
    const T* in = xp + pad() + q * P;
    T* __restrict out = y + q * P;
    std::int32_t* __restrict a = arg + q * P;
    for (int o = 0; o < P; ++o) {
      out[o] = -std::numeric_limits<T>::infinity();
      a[o] = first_[o];
    }
    for (int k = 0; k < 9; ++k) {
      const T* src = in + offset_[k];
      const std::int32_t* __restrict m = mask_.data() + static_cast<std::size_t>(k) * P;
      const std::int32_t* __restrict s = source_.data() + static_cast<std::size_t>(k) * P;
      for (int o = 0; o < P; ++o) {
        const T v = src[o];
        const T cur = out[o];
        const bool take = (m[o] != 0) & ((v > cur) | (v != v));  // v != v is isnan
        out[o] = take ? v : cur;
        a[o] = take ? s[o] : a[o];
      }
    }
  }
}

template <class T>
void MaxPool3x3<T>::backward(const T* dy, T* dx) const {
  const int P = h_ * w_;
  const std::size_t planes = static_cast<std::size_t>(batch_) * channels_;
  std::fill(dx, dx + planes * P, T(0));
  const std::int32_t* arg = argmax_.data();
  for (std::size_t q = 0; q < planes; ++q) {
    const T* g = dy + q * P;
    T* out = dx + q * P;
    const std::int32_t* a = arg + q * P;
    for (int i = 0; i < P; ++i) out[a[i]] += g[i];
  }
}

template class MaxPool3x3<float>;
template class MaxPool3x3<double>;

}  // namespace privflock::nn
