// Linear (nn.Linear(in, out)): y = W x + b on features (F × B) matrices.
#pragma once

#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

template <class T>
class Linear {
 public:
  Linear(int in_features, int out_features);

  Param<T>& weight() { return weight_; }  // [out, in], row-major as PyTorch
  Param<T>& bias() { return bias_; }      // [out]
  const Param<T>& weight() const { return weight_; }
  const Param<T>& bias() const { return bias_; }

  // x: (in × B), y: (out × B). Remembers x (not copied: it must stay valid
  // and unchanged until backward()). In AVX2+FMA builds the float product is
  // a kernel reading W in place (no per-call packing), with every output
  // computed by the same operations wherever it lies in the batch.
  void forward(const T* x, int batch, T* y);
  // dy: (out × B). Sets weight/bias gradients; if dx is not null writes (in × B).
  void backward(const T* dy, T* dx);

  int in_features() const { return in_; }
  int out_features() const { return out_; }

 private:
  int in_, out_;
  int batch_ = 0;
  const T* x_ = nullptr;
  Param<T> weight_, bias_;
};

}  // namespace privflock::nn
