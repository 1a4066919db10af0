// A permutation-equivariant discriminator (docs/design.md "The adversary"):
// every robot is scored by the same function of its own motion and of the
// team's, so the robots' order in the input carries no information.
//
//   input (B × C × N × 3), windows centred as windows.hpp makes them
//   per robot n of a window: u_n = [p_n(0..C−1), p_n(c) − m(c) for c < C]   (6C)
//         where m(c) is the team's mean position at sample c
//   enc1   Linear(6C → H) → ReLU
//   enc2   Linear(H → H)  → ReLU                      → h_n
//   context g = mean over the window's robots of h_n   (H)
//   score1 Linear(2H → H) on [h_n, g] → ReLU → Dropout(p)
//   score2 Linear(H → 1)                               → logit of robot n
//   logits (N × B): column b holds window b's N robot logits, in input order.
//
// The shared layers see one robot per column (B·N columns). Permuting a
// window's robots permutes its logits the same way, bit for bit: the two
// means over robots (m and g) add their N terms in ascending order of value
// (a canonical order, whatever order the robots come in), and every Linear
// output is computed by the same operations wherever its column lies (the
// AVX2 float kernel in linear.cpp; Eigen's GEMM for double and baseline
// builds, checked by tests/coordinator/nn/test_set_discriminator.cpp).
//
// With N = 9, C = 11, H = 64 it has 16,769 parameters. Templated on the
// scalar: float for training, double for gradient checks.
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "common/rng.hpp"
#include "coordinator/nn/elementwise.hpp"
#include "coordinator/nn/linear.hpp"
#include "coordinator/nn/network.hpp"
#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

struct SetDiscriminatorShape {
  int robots = 9;        // N: classes
  int samples = 11;      // C: samples per window
  int hidden = 64;       // H: encoder and score widths
  double dropout = 0.5;  // p of the Dropout before score2, [0, 1)

  int input_size() const { return samples * robots * 3; }  // values per window
  int robot_inputs() const { return samples * 6; }         // enc1 inputs per robot
  friend bool operator==(const SetDiscriminatorShape&, const SetDiscriminatorShape&) = default;
};

template <class T>
class SetDiscriminatorNet final : public Network<T> {
 public:
  // Throws std::invalid_argument for sizes < 1 or dropout outside [0, 1).
  // Parameters are zero until init_default() (or a weights file) sets them.
  explicit SetDiscriminatorNet(const SetDiscriminatorShape& shape);

  // PyTorch's default initialisation of every Linear from `rng`: weights
  // kaiming_uniform_(a = √5), i.e. U(±1/√fan_in), biases U(±1/√fan_in). Draw
  // order: enc1.weight, enc1.bias, enc2.weight, enc2.bias, score1.weight,
  // score1.bias, score2.weight, score2.bias.
  void init_default(Rng& rng);

  const T* forward(const T* x, int batch, Mode mode, Rng* dropout_rng = nullptr) override;
  void backward(const T* dlogits, T* dx = nullptr) override;

  // Trainable parameters in state-dict order (init_default's order).
  std::array<Param<T>*, 8> parameters();
  std::array<const Param<T>*, 8> parameters() const;
  std::vector<Param<T>*> parameter_list() override;
  std::vector<const Param<T>*> parameter_list() const override;

  DiscriminatorArchitecture architecture() const override { return DiscriminatorArchitecture::set; }
  int robots() const override { return shape_.robots; }
  int samples() const override { return shape_.samples; }
  const SetDiscriminatorShape& shape() const { return shape_; }

 private:
  // The steps of forward() and backward() (see the .cpp), for the last batch.
  void robot_inputs(const T* x, T* u);
  void with_team_context(const T* h, T* z);
  void team_context_backward(const T* dz, T* dh);
  void robot_inputs_backward(const T* du, T* dx) const;

  SetDiscriminatorShape shape_;
  Linear<T> enc1_, enc2_, score1_, score2_;
  Dropout<T> dropout_;
  int batch_ = 0;
  // Activations, "features" layout: a column per robot of each window,
  // window-major, then zero columns up to a multiple of 8 (see the .cpp).
  Buffer<T> u_, a1_, a2_, z_, a3_, a4_, logits_;
  // Gradients.
  Buffer<T> d_logits_, d_a4_, d_a3_, d_z_, d_a2_, d_a1_, d_u_;
  Buffer<T> sort_;     // N values being summed in canonical order
  Buffer<T> context_;  // H: one window's team context g, or its gradient
};

}  // namespace privflock::nn
