#include "coordinator/nn/batchnorm2d.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace privflock::nn {

template <class T>
BatchNorm2d<T>::BatchNorm2d(int channels, double eps, double momentum)
    : channels_(channels),
      eps_(eps),
      momentum_(momentum),
      weight_("weight", {channels}),
      bias_("bias", {channels}),
      running_mean_(channels, T(0)),
      running_var_(channels, T(1)),
      mean_(channels, 0.0),
      invstd_(channels, 0.0) {
  if (channels < 1) throw std::invalid_argument("BatchNorm2d: channels must be >= 1");
  std::fill(weight_.value.begin(), weight_.value.end(), T(1));
}

template <class T>
void BatchNorm2d<T>::forward(const T* x, Eigen::Index rows, Mode mode, T* y) {
  mode_ = mode;
  rows_ = rows;
  if (mode == Mode::train) {
    if (rows < 2)
      throw std::invalid_argument("BatchNorm2d: training needs more than one value per channel, got " +
                                  std::to_string(rows));
    ++num_batches_tracked_;
  }
  T* xc = x_.get(static_cast<std::size_t>(rows) * channels_);
  std::copy(x, x + static_cast<std::size_t>(rows) * channels_, xc);
  const double n = static_cast<double>(rows);
  for (int c = 0; c < channels_; ++c) {
    const T* xcol = x + static_cast<std::size_t>(c) * rows;
    T* ycol = y + static_cast<std::size_t>(c) * rows;
    double mean, invstd;
    if (mode == Mode::train) {
      double sum = 0;
      for (Eigen::Index i = 0; i < rows; ++i) sum += xcol[i];
      mean = sum / n;
      double ss = 0;
      for (Eigen::Index i = 0; i < rows; ++i) {
        const double d = xcol[i] - mean;
        ss += d * d;
      }
      const double var = ss / n;
      invstd = 1.0 / std::sqrt(var + eps_);
      running_mean_[c] = static_cast<T>((1.0 - momentum_) * running_mean_[c] + momentum_ * mean);
      running_var_[c] =
          static_cast<T>((1.0 - momentum_) * running_var_[c] + momentum_ * (ss / (n - 1.0)));
    } else {
      mean = running_mean_[c];
      invstd = 1.0 / std::sqrt(static_cast<double>(running_var_[c]) + eps_);
    }
    mean_[c] = mean;
    invstd_[c] = invstd;
    // y = x·α + β with α = γ·invstd, β = b − mean·α (PyTorch's form).
    const double alpha_d = invstd * weight_.value[c];
    const T alpha = static_cast<T>(alpha_d);
    const T beta = static_cast<T>(bias_.value[c] - mean * alpha_d);
    for (Eigen::Index i = 0; i < rows; ++i) ycol[i] = xcol[i] * alpha + beta;
  }
}

template <class T>
void BatchNorm2d<T>::backward(const T* dy, T* dx) {
  const Eigen::Index rows = rows_;
  const double n = static_cast<double>(rows);
  for (int c = 0; c < channels_; ++c) {
    const T* g = dy + static_cast<std::size_t>(c) * rows;
    T* out = dx + static_cast<std::size_t>(c) * rows;
    const double mean = mean_[c], invstd = invstd_[c], gamma = weight_.value[c];
    const T* xcol = x_.data() + static_cast<std::size_t>(c) * rows;
    double sum_g = 0, sum_gx = 0;
    for (Eigen::Index i = 0; i < rows; ++i) {
      sum_g += g[i];
      sum_gx += g[i] * (xcol[i] - mean);
    }
    weight_.grad[c] = static_cast<T>(sum_gx * invstd);
    bias_.grad[c] = static_cast<T>(sum_g);
    if (mode_ == Mode::train) {
      // dx = γ·invstd·(g − mean(g) − x̂·mean(g·x̂)), x̂ = (x − mean)·invstd.
      const double k = sum_gx * invstd * invstd / n;
      const double gm = sum_g / n;
      const double s = gamma * invstd;
      for (Eigen::Index i = 0; i < rows; ++i)
        out[i] = static_cast<T>((g[i] - gm - (xcol[i] - mean) * k) * s);
    } else {
      // Eval: the statistics are constants, so y is an affine map of x.
      const T s = static_cast<T>(gamma * invstd);
      for (Eigen::Index i = 0; i < rows; ++i) out[i] = g[i] * s;
    }
  }
}

template class BatchNorm2d<float>;
template class BatchNorm2d<double>;

}  // namespace privflock::nn
