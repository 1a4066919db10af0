// The adversary: the discriminator network with its optimiser and random
// stream, trained on windows and asked to name the leader (docs/design.md
// "The adversary", "One generation, as data" steps 4 and 6).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config.hpp"
#include "common/rng.hpp"
#include "coordinator/nn/discriminator_net.hpp"
#include "coordinator/nn/network.hpp"
#include "coordinator/nn/set_discriminator.hpp"
#include "coordinator/nn/sgd.hpp"
#include "coordinator/adversary/windows.hpp"

namespace privflock {

// Thrown by Discriminator::train_epoch when training diverges: a batch's loss,
// or a parameter after the epoch, is not finite (a learning rate far too high,
// or non-finite windows). The network's values are unusable then.
class TrainingDiverged : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrainerOptions {
  nn::SgdOptions sgd;       // lr, momentum, weight decay, clip
  int batch_size = 64;      // windows per SGD step, >= 1; the last batch may be smaller
  bool shuffle = true;      // reshuffle the windows every epoch (else in order)
  bool dropout = true;      // false: no dropout even in training (comparison runs)
  // Every training window's robots in a fresh random order each epoch, its
  // label moved with the leader (discriminator.observation_order "shuffled").
  bool shuffle_robots = false;

  // Optimiser, batch and observation-order settings of an experiment's discriminator section.
  static TrainerOptions from_config(const DiscriminatorConfig& cfg);
};

// The network shape an experiment implies: N from flight.robots, C from
// samples_per_window(), channels/hidden/dropout from the discriminator section.
nn::DiscriminatorShape discriminator_shape(const Experiment& e);
nn::DiscriminatorShape discriminator_shape(const DiscriminatorConfig& cfg, int robots);
// The set network's shape: N, C, H = set_hidden, dropout.
nn::SetDiscriminatorShape set_discriminator_shape(const DiscriminatorConfig& cfg, int robots);

// A network of `cfg.architecture` and its shape, PyTorch-default initialised
// from `init` (the network's own draw order).
std::unique_ptr<nn::Network<float>> make_network(const DiscriminatorConfig& cfg, int robots, Rng& init);

struct EpochStats {
  double mean_loss = 0;  // mean over windows of the training-mode cross-entropy
  double accuracy = 0;   // share of windows whose argmax was the label, [0, 1]
  int windows = 0;
  int batches = 0;
};

struct WindowEvaluation {
  std::vector<float> probabilities;  // (count × N), softmax in eval mode
  std::vector<double> cross_entropy; // (count), −log p(label)
  double mean_cross_entropy = 0;
  double accuracy = 0;               // [0, 1]
  double mean_confidence = 0;        // mean p(label)
  int count = 0;
};

// The adversary's verdict on one flight's windows (evaluation mode).
struct FlightScore {
  double mean_cross_entropy = 0;  // over the flight's windows; log N if it has none
  double privacy_loss = 0;        // P = 1 / (mean CE + γ)
  double accuracy = 0;            // share of windows where the leader was named
  double confidence = 0;          // mean probability given to the true leader
  int windows = 0;
};

class Discriminator {
 public:
  // A fresh network, PyTorch-default initialised from Rng(derive_seed(seed, {0}));
  // shuffling (of windows and of robots) and dropout draw from Rng(derive_seed(seed, {1})).
  Discriminator(const nn::DiscriminatorShape& shape, const TrainerOptions& options, std::uint64_t seed);
  Discriminator(const nn::SetDiscriminatorShape& shape, const TrainerOptions& options, std::uint64_t seed);
  // Takes over `net` (e.g. loaded from a weights file); the same streams.
  Discriminator(nn::DiscriminatorNet<float> net, const TrainerOptions& options, std::uint64_t seed);
  Discriminator(nn::SetDiscriminatorNet<float> net, const TrainerOptions& options, std::uint64_t seed);
  Discriminator(std::unique_ptr<nn::Network<float>> net, const TrainerOptions& options, std::uint64_t seed);
  Discriminator(const Discriminator&) = delete;
  Discriminator& operator=(const Discriminator&) = delete;

  // One epoch of SGD over all windows ((count × C × N × 3) and (count)
  // labels in [0, N)), the windows in a fresh random order (options.shuffle)
  // and each window's robots too (options.shuffle_robots). Throws
  // std::invalid_argument on a size mismatch or no windows, TrainingDiverged
  // when a batch's loss or a parameter after the epoch is not finite (a batch
  // with a non-finite loss is not applied). Allocation-free once a full batch
  // has been seen.
  EpochStats train_epoch(std::span<const float> windows, std::span<const std::int32_t> labels);

  // Eval-mode logits of every window: out = (count × N), window-major.
  void logits(std::span<const float> windows, std::vector<float>& out);
  // Eval-mode probabilities and losses against `labels`.
  WindowEvaluation evaluate(std::span<const float> windows, std::span<const std::int32_t> labels);
  // A flight's P (docs/design.md "Objective") from its windows.
  FlightScore score_flight(const WindowSet& flight_windows, const ObjectiveConfig& objective);

  // The network, whatever its architecture.
  nn::Network<float>& model() { return *net_; }
  const nn::Network<float>& model() const { return *net_; }
  DiscriminatorArchitecture architecture() const { return net_->architecture(); }
  // The network as the CNN / the set network; throw std::logic_error for the other architecture.
  nn::DiscriminatorNet<float>& network();
  const nn::DiscriminatorNet<float>& network() const;
  nn::SetDiscriminatorNet<float>& set_network();
  const nn::SetDiscriminatorNet<float>& set_network() const;
  nn::Sgd<float>& optimizer() { return sgd_; }
  const nn::Sgd<float>& optimizer() const { return sgd_; }
  TrainerOptions& options() { return options_; }
  // The shuffle/dropout stream (its state belongs in a checkpoint).
  Rng& rng() { return rng_; }

 private:
  int check_windows(std::span<const float> windows, std::size_t labels) const;
  [[noreturn]] void diverged(const std::string& what) const;
  int classes() const { return net_->robots(); }

  std::unique_ptr<nn::Network<float>> net_;
  TrainerOptions options_;
  nn::Sgd<float> sgd_;
  Rng rng_;
  std::vector<int> order_, robot_order_;
  nn::Buffer<float> batch_x_, dlogits_;
  nn::Buffer<std::int32_t> batch_y_;
  nn::Buffer<double> batch_loss_;
};

}  // namespace privflock
