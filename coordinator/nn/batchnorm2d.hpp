// BatchNorm2d with affine weight and bias, PyTorch semantics: training mode
// normalises by the batch's biased variance and updates the running mean and
// the running (unbiased) variance with `momentum`; eval mode uses the running
// statistics. Batch statistics accumulate in double, as PyTorch's CPU kernel.
#pragma once

#include <cstdint>

#include "coordinator/nn/nn_types.hpp"

namespace privflock::nn {

template <class T>
class BatchNorm2d {
 public:
  explicit BatchNorm2d(int channels, double eps = 1e-5, double momentum = 0.1);

  Param<T>& weight() { return weight_; }  // [Ch], γ, initialised to 1
  Param<T>& bias() { return bias_; }      // [Ch], β, initialised to 0
  const Param<T>& weight() const { return weight_; }
  const Param<T>& bias() const { return bias_; }
  std::vector<T>& running_mean() { return running_mean_; }  // [Ch], starts 0
  std::vector<T>& running_var() { return running_var_; }    // [Ch], starts 1
  const std::vector<T>& running_mean() const { return running_mean_; }
  const std::vector<T>& running_var() const { return running_var_; }
  std::int64_t& num_batches_tracked() { return num_batches_tracked_; }
  std::int64_t num_batches_tracked() const { return num_batches_tracked_; }

  // x, y: planes (rows × Ch) with rows = B·H·W >= 2 in training mode.
  void forward(const T* x, Eigen::Index rows, Mode mode, T* y);
  // dy, dx: planes, as forward's. Sets weight/bias gradients for the mode of
  // the last forward call.
  void backward(const T* dy, T* dx);

  int channels() const { return channels_; }

 private:
  int channels_;
  double eps_, momentum_;
  Param<T> weight_, bias_;
  std::vector<T> running_mean_, running_var_;
  std::int64_t num_batches_tracked_ = 0;
  // Cache of the last forward pass.
  Mode mode_ = Mode::eval;
  Eigen::Index rows_ = 0;
  Buffer<T> x_;
  std::vector<double> mean_, invstd_;
};

}  // namespace privflock::nn
