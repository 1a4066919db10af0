#include "coordinator/nn/discriminator_net.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace privflock::nn {
namespace {

void check_shape(const DiscriminatorShape& s) {
  auto positive = [](const char* what, int v) {
    if (v < 1) throw std::invalid_argument(std::string("DiscriminatorNet: ") + what + " must be >= 1, got " + std::to_string(v));
  };
  positive("robots", s.robots);
  positive("samples", s.samples);
  positive("channels", s.channels);
  positive("hidden", s.hidden);
  if (!(s.dropout >= 0.0 && s.dropout < 1.0))
    throw std::invalid_argument("DiscriminatorNet: dropout must be in [0, 1), got " + std::to_string(s.dropout));
}

const DiscriminatorShape& checked(const DiscriminatorShape& s) {
  check_shape(s);
  return s;
}

// U(−bound, bound) per element, in element order, rounded to T.
template <class T>
void fill_uniform(Param<T>& p, double bound, Rng& rng) {
  for (auto& v : p.value) v = static_cast<T>(rng.uniform(-bound, bound));
}

// PyTorch's kaiming_uniform_(w, a = √5) bound, computed as torch.nn.init does.
double kaiming_bound(double fan_in) {
  const double a = std::sqrt(5.0);
  const double gain = std::sqrt(2.0 / (1.0 + a * a));
  const double stdev = gain / std::sqrt(fan_in);
  return std::sqrt(3.0) * stdev;
}

// planes (B·P × Ch), memory [ch][b][p] → features (Ch·P × B), memory [b][ch][p].
template <class T>
void planes_to_features(const T* planes, int batch, int channels, int P, T* features) {
  for (int c = 0; c < channels; ++c)
    for (int b = 0; b < batch; ++b) {
      const T* src = planes + (static_cast<std::size_t>(c) * batch + b) * P;
      T* dst = features + (static_cast<std::size_t>(b) * channels + c) * P;
      std::copy(src, src + P, dst);
    }
}

template <class T>
void features_to_planes(const T* features, int batch, int channels, int P, T* planes) {
  for (int c = 0; c < channels; ++c)
    for (int b = 0; b < batch; ++b) {
      const T* src = features + (static_cast<std::size_t>(b) * channels + c) * P;
      T* dst = planes + (static_cast<std::size_t>(c) * batch + b) * P;
      std::copy(src, src + P, dst);
    }
}

}  // namespace

template <class T>
DiscriminatorNet<T>::DiscriminatorNet(const DiscriminatorShape& shape)
    : shape_(checked(shape)),
      conv_(shape.samples, shape.channels, shape.robots, 3),
      bn_(shape.channels),
      pool_(shape.channels, shape.robots, 3),
      dropout_(shape.dropout),
      fc1_(shape.feature_size(), shape.hidden),
      fc2_(shape.hidden, shape.robots) {
  conv_.weight().name = "conv.weight";
  conv_.bias().name = "conv.bias";
  bn_.weight().name = "bn.weight";
  bn_.bias().name = "bn.bias";
  fc1_.weight().name = "fc1.weight";
  fc1_.bias().name = "fc1.bias";
  fc2_.weight().name = "fc2.weight";
  fc2_.bias().name = "fc2.bias";
}

template <class T>
void DiscriminatorNet<T>::init_default(Rng& rng) {
  const double conv_fan = static_cast<double>(shape_.samples) * 9.0;
  fill_uniform(conv_.weight(), kaiming_bound(conv_fan), rng);
  fill_uniform(conv_.bias(), 1.0 / std::sqrt(conv_fan), rng);
  const double fc1_fan = shape_.feature_size();
  fill_uniform(fc1_.weight(), kaiming_bound(fc1_fan), rng);
  fill_uniform(fc1_.bias(), 1.0 / std::sqrt(fc1_fan), rng);
  const double fc2_fan = shape_.hidden;
  fill_uniform(fc2_.weight(), kaiming_bound(fc2_fan), rng);
  fill_uniform(fc2_.bias(), 1.0 / std::sqrt(fc2_fan), rng);
  std::fill(bn_.weight().value.begin(), bn_.weight().value.end(), T(1));
  std::fill(bn_.bias().value.begin(), bn_.bias().value.end(), T(0));
  std::fill(bn_.running_mean().begin(), bn_.running_mean().end(), T(0));
  std::fill(bn_.running_var().begin(), bn_.running_var().end(), T(1));
  bn_.num_batches_tracked() = 0;
}

template <class T>
const T* DiscriminatorNet<T>::forward(const T* x, int batch, Mode mode, Rng* dropout_rng) {
  if (batch < 1) throw std::invalid_argument("DiscriminatorNet::forward: batch must be >= 1");
  batch_ = batch;
  const int P = shape_.robots * 3;
  const int Ch = shape_.channels;
  const std::size_t map_size = static_cast<std::size_t>(batch) * P * Ch;
  T* a1 = conv_out_.get(map_size);
  T* a2 = bn_out_.get(map_size);
  T* a3 = pool_out_.get(map_size);
  T* f0 = features_.get(map_size);
  T* f1 = dropped_.get(map_size);
  T* h = hidden_.get(static_cast<std::size_t>(batch) * shape_.hidden);
  T* z = logits_.get(static_cast<std::size_t>(batch) * shape_.robots);
  conv_.forward(x, batch, a1);
  bn_.forward(a1, static_cast<Eigen::Index>(batch) * P, mode, a2);
  relu_forward(a2, map_size);
  pool_.forward(a2, batch, a3);
  planes_to_features(a3, batch, Ch, P, f0);
  dropout_.forward(f0, map_size, mode, dropout_rng, f1);
  fc1_.forward(f1, batch, h);
  relu_forward(h, static_cast<std::size_t>(batch) * shape_.hidden);
  fc2_.forward(h, batch, z);
  return z;
}

template <class T>
void DiscriminatorNet<T>::backward(const T* dlogits, T* dx) {
  const int batch = batch_;
  const int P = shape_.robots * 3;
  const int Ch = shape_.channels;
  const std::size_t map_size = static_cast<std::size_t>(batch) * P * Ch;
  const std::size_t hidden_size = static_cast<std::size_t>(batch) * shape_.hidden;
  T* dh = d_hidden_.get(hidden_size);
  T* df1 = d_dropped_.get(map_size);
  T* df0 = d_features_.get(map_size);
  T* da3 = d_pool_.get(map_size);
  T* da2 = d_bn_.get(map_size);
  T* da1 = d_conv_.get(map_size);
  fc2_.backward(dlogits, dh);
  relu_backward(hidden_.data(), dh, hidden_size);
  fc1_.backward(dh, df1);
  dropout_.backward(df1, map_size, df0);
  features_to_planes(df0, batch, Ch, P, da3);
  pool_.backward(da3, da2);
  relu_backward(bn_out_.data(), da2, map_size);
  bn_.backward(da2, da1);
  conv_.backward(da1, dx);
}

template <class T>
std::array<Param<T>*, 8> DiscriminatorNet<T>::parameters() {
  return {&conv_.weight(), &conv_.bias(), &bn_.weight(), &bn_.bias(),
          &fc1_.weight(),  &fc1_.bias(),  &fc2_.weight(), &fc2_.bias()};
}

template <class T>
std::array<const Param<T>*, 8> DiscriminatorNet<T>::parameters() const {
  return {&conv_.weight(), &conv_.bias(), &bn_.weight(), &bn_.bias(),
          &fc1_.weight(),  &fc1_.bias(),  &fc2_.weight(), &fc2_.bias()};
}

template <class T>
std::vector<Param<T>*> DiscriminatorNet<T>::parameter_list() {
  return parameter_vector(parameters());
}

template <class T>
std::vector<const Param<T>*> DiscriminatorNet<T>::parameter_list() const {
  return parameter_vector(parameters());
}

template class DiscriminatorNet<float>;
template class DiscriminatorNet<double>;

}  // namespace privflock::nn
