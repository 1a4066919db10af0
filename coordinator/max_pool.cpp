#include "coordinator/max_pool.hpp"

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
  windows_.resize(static_cast<std::size_t>(height) * width);
  for (int oh = 0; oh < h_; ++oh)
    for (int ow = 0; ow < w_; ++ow) {
      auto& win = windows_[oh * w_ + ow];
      win.fill(-1);
      int k = 0;
      for (int ih = std::max(oh - 1, 0); ih < std::min(oh + 2, h_); ++ih)
        for (int iw = std::max(ow - 1, 0); iw < std::min(ow + 2, w_); ++iw) win[k++] = ih * w_ + iw;
    }
}

template <class T>
void MaxPool3x3<T>::forward(const T* x, int batch, T* y) {
  batch_ = batch;
  const int P = h_ * w_;
  const std::size_t planes = static_cast<std::size_t>(batch) * channels_;
  std::int32_t* arg = argmax_.get(planes * P);
  // Planes layout is [ch][b][h][w]: every (ch, b) image is P contiguous values.
  for (std::size_t q = 0; q < planes; ++q) {
    const T* in = x + q * P;
    T* out = y + q * P;
    std::int32_t* a = arg + q * P;
    for (int o = 0; o < P; ++o) {
      const auto& win = windows_[o];
      // Strictly greater: ties keep the earliest element; a NaN always wins.
      int best = win[0];
      T best_val = -std::numeric_limits<T>::infinity();
      for (int k = 0; k < 9 && win[k] >= 0; ++k) {
        const T v = in[win[k]];
        const bool take = (v > best_val) | (v != v);  // branch-free; v != v is isnan
        best_val = take ? v : best_val;
        best = take ? win[k] : best;
      }
      out[o] = best_val;
      a[o] = best;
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
