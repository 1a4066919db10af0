// Conv2d with a 3×3 kernel, stride 1, zero padding 1 (PyTorch nn.Conv2d(Cin,
// Cout, 3, 1, 1)), by im2col + one GEMM.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

template <class T>
class Conv2d3x3 {
 public:
  // in_channels Cin, out_channels Cout, spatial height H and width W (>= 1).
  Conv2d3x3(int in_channels, int out_channels, int height, int width);

  Param<T>& weight() { return weight_; }  // [Cout, Cin, 3, 3]
  Param<T>& bias() { return bias_; }      // [Cout]
  const Param<T>& weight() const { return weight_; }
  const Param<T>& bias() const { return bias_; }

  // x: NCHW (B × Cin × H × W). y: planes (B·H·W × Cout). Keeps the im2col
  // matrix for backward().
  void forward(const T* x, int batch, T* y);
  // dy: planes, as forward's y. Sets weight/bias gradients; if dx is not
  // null, writes dL/dx in NCHW (B × Cin × H × W).
  void backward(const T* dy, T* dx);

  int in_channels() const { return cin_; }
  int out_channels() const { return cout_; }

 private:
  int cin_, cout_, h_, w_;
  int batch_ = 0;
  Param<T> weight_, bias_;
  Buffer<T> cols_;   // (B·H·W × Cin·9), column k = c·9 + kh·3 + kw
  Buffer<T> dcols_;
  // im2col: tap t = kh·3 + kw reads input offset o + offset_[t] for output
  // pixel o where mask_[t·P + o] is −1 (inside the image), else writes 0.
  std::array<std::int32_t, 9> offset_{};
  std::vector<std::int32_t> mask_;
  Buffer<T> padded_;  // the input with w + 1 values either side
};

}  // namespace privflock::nn
