// Element-wise layers: ReLU (in place) and inverted Dropout.
#pragma once

#include <cstddef>

#include "common/rng.hpp"
#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

// x ← max(x, 0) over n values. (NaN stays NaN, as torch.relu.)
template <class T>
void relu_forward(T* x, std::size_t n);
// g ← g where y > 0, else 0; y is relu_forward's output.
template <class T>
void relu_backward(const T* y, T* g, std::size_t n);

// Inverted dropout: in training each value is zeroed with probability p and
// the survivors are scaled by 1/(1−p); in eval (or p = 0) it is the identity.
// The mask comes from the caller's Rng: one 64-bit draw per two values.
template <class T>
class Dropout {
 public:
  explicit Dropout(double p);
  double p() const { return p_; }

  // y = mask ⊙ x over n values. rng == nullptr turns dropout off for this call.
  void forward(const T* x, std::size_t n, Mode mode, Rng* rng, T* y);
  // dx = mask ⊙ dy, for the mask of the last forward call.
  void backward(const T* dy, std::size_t n, T* dx) const;

 private:
  double p_;
  bool active_ = false;
  Buffer<T> mask_;  // 0 or 1/(1−p)
};

}  // namespace privflock::nn
