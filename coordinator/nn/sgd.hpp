// SGD with momentum and weight decay, torch.optim.SGD semantics, preceded by
// torch.nn.utils.clip_grad_norm_ — the order of the reference's training loop
// (backward → clip → step, and step adds weight decay to the clipped gradient):
//
//   c = max_norm / (‖g‖₂ + 1e-6), global norm over all parameters
//   g ← g · min(c, 1)
//   d = g + weight_decay · p
//   buf ← momentum · buf + d          (buf starts at 0, so buf₁ = d₁)
//   p ← p − lr · buf
#pragma once

#include <cstdint>
#include <vector>

#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

struct SgdOptions {
  double learning_rate = 0.025;  // lr, > 0
  double momentum = 0.9;         // μ, [0, 1)
  double weight_decay = 3e-4;    // λ, >= 0
  double grad_clip = 5.0;        // max global L2 norm of the gradient, > 0
};

template <class T>
class Sgd {
 public:
  // `params` must outlive the optimiser; one momentum buffer per parameter.
  Sgd(std::vector<Param<T>*> params, const SgdOptions& options);

  // One update from the parameters' current gradients (which are clipped in place).
  void step();

  // Global gradient norm before clipping, from the last step().
  double last_grad_norm() const { return last_grad_norm_; }
  std::int64_t steps() const { return steps_; }
  // The parameters it updates, in the order given.
  const std::vector<Param<T>*>& params() const { return params_; }

  SgdOptions& options() { return options_; }
  const SgdOptions& options() const { return options_; }

  // Momentum buffers, in the order of the parameters (for checkpoints).
  const std::vector<std::vector<T>>& momentum_buffers() const { return buffers_; }
  // Replaces the buffers and step count; throws std::invalid_argument if the
  // count or any size differs from the parameters'.
  void set_state(std::vector<std::vector<T>> buffers, std::int64_t steps);

 private:
  std::vector<Param<T>*> params_;
  SgdOptions options_;
  std::vector<std::vector<T>> buffers_;
  std::int64_t steps_ = 0;
  double last_grad_norm_ = 0;
};

}  // namespace privflock::nn
