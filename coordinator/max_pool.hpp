// MaxPool2d(kernel 3, stride 1, padding 1), PyTorch semantics: padding never
// wins, each output takes the first maximum in row-major scan order of its
// window (ties go to the earliest element), a NaN wins and propagates.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "coordinator/nn_types.hpp"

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
  // For each output position, its window's input offsets in row-major scan
  // order (up to 9; unused slots −1).
  std::vector<std::array<std::int32_t, 9>> windows_;
  Buffer<std::int32_t> argmax_;  // per output, the input's offset in its plane
};

}  // namespace privflock::nn
