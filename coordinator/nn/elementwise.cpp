#include "coordinator/nn/elementwise.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>

namespace privflock::nn {

template <class T>
void relu_forward(T* x, std::size_t n) {
  // (x < 0) ? 0 : x keeps NaN and vectorises to a max.
  for (std::size_t i = 0; i < n; ++i) x[i] = x[i] < T(0) ? T(0) : x[i];
}

template <class T>
void relu_backward(const T* y, T* g, std::size_t n) {
  for (std::size_t i = 0; i < n; ++i) g[i] = y[i] > T(0) ? g[i] : T(0);
}

template <class T>
Dropout<T>::Dropout(double p) : p_(p) {
  if (!(p >= 0.0 && p < 1.0))
    throw std::invalid_argument("Dropout: p must be in [0, 1), got " + std::to_string(p));
}

template <class T>
void Dropout<T>::forward(const T* x, std::size_t n, Mode mode, Rng* rng, T* y) {
  active_ = mode == Mode::train && rng != nullptr && p_ > 0.0;
  if (!active_) {
    if (y != x) std::copy(x, x + n, y);
    return;
  }
  T* m = mask_.get(n);
  const T scale = static_cast<T>(1.0 / (1.0 - p_));
  // Each 64-bit draw decides two values: a value is dropped when its 32-bit
  // half is below p·2³², i.e. with probability p to within 2⁻³².
  const auto threshold = static_cast<std::uint64_t>(std::ldexp(p_, 32));
  std::size_t i = 0;
  for (; i + 1 < n; i += 2) {
    const std::uint64_t u = rng->next_u64();
    m[i] = (u >> 32) < threshold ? T(0) : scale;
    m[i + 1] = (u & 0xFFFFFFFFu) < threshold ? T(0) : scale;
  }
  if (i < n) m[i] = (rng->next_u64() >> 32) < threshold ? T(0) : scale;
  for (std::size_t k = 0; k < n; ++k) y[k] = x[k] * m[k];
}

template <class T>
void Dropout<T>::backward(const T* dy, std::size_t n, T* dx) const {
  if (!active_) {
    if (dx != dy) std::copy(dy, dy + n, dx);
    return;
  }
  const T* m = mask_.data();
  for (std::size_t i = 0; i < n; ++i) dx[i] = dy[i] * m[i];
}

template void relu_forward<float>(float*, std::size_t);
template void relu_forward<double>(double*, std::size_t);
template void relu_backward<float>(const float*, float*, std::size_t);
template void relu_backward<double>(const double*, double*, std::size_t);
template class Dropout<float>;
template class Dropout<double>;

}  // namespace privflock::nn
