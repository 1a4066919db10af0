#include "coordinator/adversary/trainer.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>
#include <string>
#include <utility>

#include "common/objective.hpp"
#include "coordinator/nn/cross_entropy.hpp"

namespace privflock {

TrainerOptions TrainerOptions::from_config(const DiscriminatorConfig& cfg) {
  TrainerOptions o;
  o.sgd.learning_rate = cfg.learning_rate;
  o.sgd.momentum = cfg.momentum;
  o.sgd.weight_decay = cfg.weight_decay;
  o.sgd.grad_clip = cfg.grad_clip;
  o.batch_size = cfg.batch_size;
  o.shuffle_robots = cfg.observation_order == ObservationOrder::shuffled;
  return o;
}

nn::DiscriminatorShape discriminator_shape(const DiscriminatorConfig& cfg, int robots) {
  nn::DiscriminatorShape s;
  s.robots = robots;
  s.samples = cfg.samples_per_window();
  s.channels = cfg.conv_channels;
  s.hidden = cfg.hidden;
  s.dropout = cfg.dropout;
  return s;
}

nn::DiscriminatorShape discriminator_shape(const Experiment& e) {
  return discriminator_shape(e.discriminator, e.flight.robots);
}

nn::SetDiscriminatorShape set_discriminator_shape(const DiscriminatorConfig& cfg, int robots) {
  nn::SetDiscriminatorShape s;
  s.robots = robots;
  s.samples = cfg.samples_per_window();
  s.hidden = cfg.set_hidden;
  s.dropout = cfg.dropout;
  return s;
}

std::unique_ptr<nn::Network<float>> make_network(const DiscriminatorConfig& cfg, int robots, Rng& init) {
  if (cfg.architecture == DiscriminatorArchitecture::set) {
    auto net = std::make_unique<nn::SetDiscriminatorNet<float>>(set_discriminator_shape(cfg, robots));
    net->init_default(init);
    return net;
  }
  auto net = std::make_unique<nn::DiscriminatorNet<float>>(discriminator_shape(cfg, robots));
  net->init_default(init);
  return net;
}

namespace {
template <class Net, class Shape>
std::unique_ptr<nn::Network<float>> fresh(const Shape& shape, std::uint64_t seed) {
  auto net = std::make_unique<Net>(shape);
  Rng init(derive_seed(seed, {0}));
  net->init_default(init);
  return net;
}

// `net` as the network of architecture `a`; std::logic_error `what` if it is another.
template <class Net>
const Net& checked_as(const nn::Network<float>& net, DiscriminatorArchitecture a, const char* what) {
  if (net.architecture() != a) throw std::logic_error(what);
  return static_cast<const Net&>(net);
}
}  // namespace

Discriminator::Discriminator(const nn::DiscriminatorShape& shape, const TrainerOptions& options,
                             std::uint64_t seed)
    : Discriminator(fresh<nn::DiscriminatorNet<float>>(shape, seed), options, seed) {}

Discriminator::Discriminator(const nn::SetDiscriminatorShape& shape, const TrainerOptions& options,
                             std::uint64_t seed)
    : Discriminator(fresh<nn::SetDiscriminatorNet<float>>(shape, seed), options, seed) {}

Discriminator::Discriminator(nn::DiscriminatorNet<float> net, const TrainerOptions& options, std::uint64_t seed)
    : Discriminator(std::make_unique<nn::DiscriminatorNet<float>>(std::move(net)), options, seed) {}

Discriminator::Discriminator(nn::SetDiscriminatorNet<float> net, const TrainerOptions& options, std::uint64_t seed)
    : Discriminator(std::make_unique<nn::SetDiscriminatorNet<float>>(std::move(net)), options, seed) {}

Discriminator::Discriminator(std::unique_ptr<nn::Network<float>> net, const TrainerOptions& options,
                             std::uint64_t seed)
    : net_(std::move(net)), options_(options), sgd_(net_->parameter_list(), options.sgd), rng_(derive_seed(seed, {1})) {
  if (options.batch_size < 1)
    throw std::invalid_argument("Discriminator: batch_size must be >= 1, got " + std::to_string(options.batch_size));
  robot_order_.resize(static_cast<std::size_t>(net_->robots()));
}

nn::DiscriminatorNet<float>& Discriminator::network() {
  return const_cast<nn::DiscriminatorNet<float>&>(std::as_const(*this).network());
}

const nn::DiscriminatorNet<float>& Discriminator::network() const {
  return checked_as<nn::DiscriminatorNet<float>>(*net_, DiscriminatorArchitecture::cnn,
                                                 "Discriminator::network: the network is not the cnn");
}

nn::SetDiscriminatorNet<float>& Discriminator::set_network() {
  return const_cast<nn::SetDiscriminatorNet<float>&>(std::as_const(*this).set_network());
}

const nn::SetDiscriminatorNet<float>& Discriminator::set_network() const {
  return checked_as<nn::SetDiscriminatorNet<float>>(*net_, DiscriminatorArchitecture::set,
                                                    "Discriminator::set_network: the network is not the set network");
}

void Discriminator::diverged(const std::string& what) const {
  throw TrainingDiverged("discriminator training diverged: " + what + " (learning rate " +
                         std::to_string(options_.sgd.learning_rate) +
                         "; a lower learning rate or gradient clip, or finite windows, avoid this)");
}

int Discriminator::check_windows(std::span<const float> windows, std::size_t labels) const {
  const std::size_t per = static_cast<std::size_t>(net_->input_size());
  if (windows.size() % per != 0)
    throw std::invalid_argument("Discriminator: " + std::to_string(windows.size()) +
                                " values is not a whole number of windows of C·N·3 = " + std::to_string(per));
  const std::size_t count = windows.size() / per;
  if (count != labels)
    throw std::invalid_argument("Discriminator: " + std::to_string(count) + " windows but " +
                                std::to_string(labels) + " labels");
  return static_cast<int>(count);
}

EpochStats Discriminator::train_epoch(std::span<const float> windows, std::span<const std::int32_t> labels) {
  const int count = check_windows(windows, labels.size());
  if (count == 0) throw std::invalid_argument("Discriminator::train_epoch: no windows");
  sgd_.options() = options_.sgd;
  const std::size_t per = static_cast<std::size_t>(net_->input_size());
  const int classes = this->classes();
  const int samples = net_->samples();
  const int max_batch = std::min(options_.batch_size, count);
  order_.resize(count);  // no allocation once the largest set has been seen
  std::iota(order_.begin(), order_.end(), 0);
  if (options_.shuffle) {
    // Fisher–Yates, from the back.
    for (int i = count - 1; i > 0; --i)
      std::swap(order_[i], order_[static_cast<int>(rng_.below(static_cast<std::uint64_t>(i) + 1))]);
  }
  float* x = batch_x_.get(per * max_batch);
  std::int32_t* y = batch_y_.get(max_batch);
  float* dz = dlogits_.get(static_cast<std::size_t>(classes) * max_batch);
  EpochStats st;
  double loss_sum = 0;
  int correct = 0;
  for (int start = 0; start < count; start += max_batch) {
    const int b = std::min(max_batch, count - start);
    for (int i = 0; i < b; ++i) {
      const int w = order_[start + i];
      if (options_.shuffle_robots) {
        draw_robot_order(robot_order_, rng_);
        y[i] = reorder_window(windows.data() + per * w, samples, robot_order_, labels[w], x + per * i);
      } else {
        std::copy_n(windows.data() + per * w, per, x + per * i);
        y[i] = labels[w];
      }
    }
    const float* z = net_->forward(x, b, nn::Mode::train, options_.dropout ? &rng_ : nullptr);
    const auto r = nn::softmax_cross_entropy(z, y, classes, b, dz);
    if (!std::isfinite(r.mean_loss)) diverged("the loss of batch " + std::to_string(st.batches + 1) + " is " +
                                              std::to_string(r.mean_loss));
    net_->backward(dz);
    sgd_.step();
    loss_sum += r.mean_loss * b;
    correct += r.correct;
    ++st.batches;
  }
  for (const auto* p : sgd_.params())  // no allocation: the trainer allocates nothing after warm-up
    for (std::size_t i = 0; i < p->value.size(); ++i)
      if (!std::isfinite(p->value[i]))
        diverged("after the epoch " + p->name + "[" + std::to_string(i) + "] is " + std::to_string(p->value[i]));
  st.windows = count;
  st.mean_loss = loss_sum / count;
  st.accuracy = static_cast<double>(correct) / count;
  return st;
}

void Discriminator::logits(std::span<const float> windows, std::vector<float>& out) {
  const std::size_t per = static_cast<std::size_t>(net_->input_size());
  if (windows.size() % per != 0)
    throw std::invalid_argument("Discriminator::logits: " + std::to_string(windows.size()) +
                                " values is not a whole number of windows of " + std::to_string(per));
  const int count = static_cast<int>(windows.size() / per);
  const int classes = this->classes();
  out.resize(static_cast<std::size_t>(count) * classes);
  const int max_batch = std::max(1, options_.batch_size);
  for (int start = 0; start < count; start += max_batch) {
    const int b = std::min(max_batch, count - start);
    const float* z = net_->forward(windows.data() + per * start, b, nn::Mode::eval);
    std::copy_n(z, static_cast<std::size_t>(b) * classes, out.data() + static_cast<std::size_t>(start) * classes);
  }
}

WindowEvaluation Discriminator::evaluate(std::span<const float> windows, std::span<const std::int32_t> labels) {
  const int count = check_windows(windows, labels.size());
  const int classes = this->classes();
  WindowEvaluation ev;
  ev.count = count;
  std::vector<float> z;
  logits(windows, z);
  ev.probabilities.resize(z.size());
  ev.cross_entropy.resize(count);
  if (count == 0) return ev;
  const auto r = nn::softmax_cross_entropy<float>(z.data(), labels.data(), classes, count, nullptr,
                                           ev.cross_entropy.data());
  nn::softmax(z.data(), classes, count, ev.probabilities.data());
  double conf = 0;
  for (int i = 0; i < count; ++i) conf += ev.probabilities[static_cast<std::size_t>(i) * classes + labels[i]];
  ev.mean_cross_entropy = r.mean_loss;
  ev.accuracy = static_cast<double>(r.correct) / count;
  ev.mean_confidence = conf / count;
  return ev;
}

FlightScore Discriminator::score_flight(const WindowSet& w, const ObjectiveConfig& objective) {
  FlightScore s;
  s.windows = w.count();
  if (s.windows == 0) {
    s.mean_cross_entropy = std::log(static_cast<double>(classes()));
  } else {
    const auto ev = evaluate(w.data, w.labels);
    s.mean_cross_entropy = ev.mean_cross_entropy;
    s.accuracy = ev.accuracy;
    s.confidence = ev.mean_confidence;
  }
  s.privacy_loss = privacy_loss(s.mean_cross_entropy, objective);
  return s;
}

}  // namespace privflock
