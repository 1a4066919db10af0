// What the trainer needs of a discriminator network, whatever its
// architecture: windows (B × C × N × 3) in, logits (N × B) out, one gradient
// pass, and the trainable parameters in a fixed order.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "common/config.hpp"
#include "common/rng.hpp"
#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

template <class T>
class Network {
 public:
  virtual ~Network() = default;

  virtual DiscriminatorArchitecture architecture() const = 0;
  virtual int robots() const = 0;      // N: classes
  virtual int samples() const = 0;     // C: samples per window
  int input_size() const { return samples() * robots() * 3; }  // values per window

  // x: (batch × C × N × 3), batch >= 1. Mode::train turns on dropout (drawn
  // from `dropout_rng`; nullptr = none) and any batch statistics. Returns the
  // logits (N × batch, a column per window), valid until the next forward.
  virtual const T* forward(const T* x, int batch, Mode mode, Rng* dropout_rng = nullptr) = 0;
  // dlogits: (N × batch) for the last forward call. Sets every parameter's
  // gradient; if dx is not null writes dL/dx (batch × C × N × 3).
  virtual void backward(const T* dlogits, T* dx = nullptr) = 0;

  // Trainable parameters, in the network's state-dict order.
  virtual std::vector<Param<T>*> parameter_list() = 0;
  virtual std::vector<const Param<T>*> parameter_list() const = 0;
  std::int64_t parameter_count() const {
    std::int64_t n = 0;
    for (const auto* p : parameter_list()) n += static_cast<std::int64_t>(p->size());
    return n;
  }

 protected:
  Network() = default;
  Network(const Network&) = default;
  Network(Network&&) noexcept = default;
  Network& operator=(const Network&) = default;
  Network& operator=(Network&&) noexcept = default;
};

// A network's fixed parameters() array as its parameter_list().
template <class P, std::size_t K>
std::vector<P*> parameter_vector(const std::array<P*, K>& params) {
  return {params.begin(), params.end()};
}

}  // namespace privflock::nn
