// The reference discriminator network (docs/design.md "The adversary"), for any
// robot count N and window length C:
//
//   input (B × C × N × 3)
//   conv  Conv2d(C → Ch, 3×3, stride 1, pad 1)
//   bn    BatchNorm2d(Ch), affine
//         ReLU → MaxPool2d(3×3, stride 1, pad 1) → Dropout(p) → flatten
//   fc1   Linear(Ch·N·3 → hidden) → ReLU
//   fc2   Linear(hidden → N)                       → logits (N × B)
//
// With N = 9, C = 11, Ch = 16, hidden = 512 it has 227,945 parameters, like
// proroklab/private_flocking's model.py. Templated on the scalar: float for
// training, double for gradient checks.
#pragma once

#include <array>
#include <cstdint>

#include "common/rng.hpp"
#include "coordinator/nn/batchnorm2d.hpp"
#include "coordinator/nn/conv2d.hpp"
#include "coordinator/nn/elementwise.hpp"
#include "coordinator/nn/linear.hpp"
#include "coordinator/nn/max_pool.hpp"
#include "coordinator/nn/network.hpp"
#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

struct DiscriminatorShape {
  int robots = 9;       // N: classes, and the input's height
  int samples = 11;     // C: samples per window, the input's channels
  int channels = 16;    // Ch: convolution output channels
  int hidden = 512;     // fc1 width
  double dropout = 0.5; // p of the Dropout before fc1, [0, 1)

  int input_size() const { return samples * robots * 3; }       // values per window
  int feature_size() const { return channels * robots * 3; }    // fc1 inputs
  friend bool operator==(const DiscriminatorShape&, const DiscriminatorShape&) = default;
};

template <class T>
class DiscriminatorNet final : public Network<T> {
 public:
  // Throws std::invalid_argument for sizes < 1 or dropout outside [0, 1).
  // Conv and fc parameters are zero until init_default() (or a weights file)
  // sets them; BatchNorm starts at γ = 1, β = 0.
  explicit DiscriminatorNet(const DiscriminatorShape& shape);

  // PyTorch's default initialisation from `rng`: conv/fc weights
  // kaiming_uniform_(a = √5), biases U(±1/√fan_in); BatchNorm γ = 1, β = 0,
  // running mean 0, running var 1, num_batches_tracked 0. Draw order:
  // conv.weight, conv.bias, fc1.weight, fc1.bias, fc2.weight, fc2.bias.
  void init_default(Rng& rng);

  // x: (batch × C × N × 3), batch >= 1. In Mode::train, BatchNorm uses and
  // updates batch statistics and dropout draws its mask from `dropout_rng`
  // (nullptr = no dropout). Returns the logits (N × batch, column per window),
  // valid until the next forward call.
  const T* forward(const T* x, int batch, Mode mode, Rng* dropout_rng = nullptr) override;
  // dlogits: (N × batch) for the last forward call. Sets every parameter's
  // gradient; if dx is not null writes dL/dx (batch × C × N × 3).
  void backward(const T* dlogits, T* dx = nullptr) override;

  // Trainable parameters in PyTorch state_dict order: conv.weight, conv.bias,
  // bn.weight, bn.bias, fc1.weight, fc1.bias, fc2.weight, fc2.bias.
  std::array<Param<T>*, 8> parameters();
  std::array<const Param<T>*, 8> parameters() const;
  std::vector<Param<T>*> parameter_list() override;
  std::vector<const Param<T>*> parameter_list() const override;

  DiscriminatorArchitecture architecture() const override { return DiscriminatorArchitecture::cnn; }
  int robots() const override { return shape_.robots; }
  int samples() const override { return shape_.samples; }

  BatchNorm2d<T>& batchnorm() { return bn_; }
  const BatchNorm2d<T>& batchnorm() const { return bn_; }
  const DiscriminatorShape& shape() const { return shape_; }

 private:
  DiscriminatorShape shape_;
  Conv2d3x3<T> conv_;
  BatchNorm2d<T> bn_;
  MaxPool3x3<T> pool_;
  Dropout<T> dropout_;
  Linear<T> fc1_, fc2_;
  int batch_ = 0;
  // Activations (see nn_types.hpp for layouts).
  Buffer<T> conv_out_, bn_out_, pool_out_, features_, dropped_, hidden_, logits_;
  // Gradients.
  Buffer<T> d_hidden_, d_dropped_, d_features_, d_pool_, d_bn_, d_conv_;
};

}  // namespace privflock::nn
