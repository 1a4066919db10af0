// MaxPool2d(kernel 3, stride 1, padding 1), PyTorch semantics: padding never
// wins, each output takes the first maximum in row-major scan order of its
// window (ties go to the earliest element), a NaN wins and propagates.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

template <class T>
class MaxPool3x3 {
 public:
  MaxPool3x3(int channels, int height, int width);

  // x, y: planes (B·H·W × Ch). Keeps the argmax of each output for backward().
  void forward(const T* x, int batch, T* y);
  // dy, dx: planes. dx gets each output's gradient at its argmax (summed).
  void backward(const T* dy, T* dx) const;

 private:
  int channels_, h_, w_;
  int batch_ = 0;
  // Window slot k = (dh + 1)·3 + (dw + 1), row-major scan order, reads the
  // input at output offset + offset_[k]; mask_[k·P + o] is −1 where that
  // input exists for output o (else 0), source_[k·P + o] = o + offset_[k].
  std::array<std::int32_t, 9> offset_{};
  std::vector<std::int32_t> mask_, source_;
  std::vector<std::int32_t> first_;  // per output, its window's first input
  Buffer<T> padded_;             // the input with pad() values either side
  Buffer<std::int32_t> argmax_;  // per output, the input's offset in its plane
  std::size_t pad() const { return static_cast<std::size_t>(w_) + 1; }
};

}  // namespace privflock::nn
