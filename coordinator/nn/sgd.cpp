#include "coordinator/nn/sgd.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace privflock::nn {

template <class T>
Sgd<T>::Sgd(std::vector<Param<T>*> params, const SgdOptions& options)
    : params_(std::move(params)), options_(options) {
  buffers_.reserve(params_.size());
  for (const auto* p : params_) buffers_.emplace_back(p->size(), T(0));
}

template <class T>
void Sgd<T>::step() {
  // Per-parameter squared norms (vectorised, in T as torch.norm, in a fixed
  // order: lane_sum), summed in double.
  double sq = 0;
  for (const auto* p : params_)
    sq += static_cast<double>(lane_sum(p->grad.data(), p->size(), [](T g) { return g * g; }));
  last_grad_norm_ = std::sqrt(sq);
  const double coef = options_.grad_clip / (last_grad_norm_ + 1e-6);
  const bool clip = coef < 1.0;
  const T c = static_cast<T>(coef);
  const T lr = static_cast<T>(options_.learning_rate);
  const T mu = static_cast<T>(options_.momentum);
  const T wd = static_cast<T>(options_.weight_decay);
  for (std::size_t i = 0; i < params_.size(); ++i) {
    Param<T>& p = *params_[i];
    const auto n = static_cast<Eigen::Index>(p.size());
    auto g = VectorMap<T>(p.grad.data(), n).array();
    auto v = VectorMap<T>(p.value.data(), n).array();
    auto buf = VectorMap<T>(buffers_[i].data(), n).array();
    if (clip) g *= c;
    buf = mu * buf + (g + wd * v);
    v -= lr * buf;
  }
  ++steps_;
}

template <class T>
void Sgd<T>::set_state(std::vector<std::vector<T>> buffers, std::int64_t steps) {
  if (buffers.size() != params_.size())
    throw std::invalid_argument("Sgd::set_state: " + std::to_string(buffers.size()) +
                                " buffers for " + std::to_string(params_.size()) + " parameters");
  for (std::size_t i = 0; i < params_.size(); ++i)
    if (buffers[i].size() != params_[i]->size())
      throw std::invalid_argument("Sgd::set_state: buffer for " + params_[i]->name + " has " +
                                  std::to_string(buffers[i].size()) + " values, expected " +
                                  std::to_string(params_[i]->size()));
  buffers_ = std::move(buffers);
  steps_ = steps;
}

template class Sgd<float>;
template class Sgd<double>;

}  // namespace privflock::nn
