// The adversary: the discriminator network with its optimiser and random
// stream, trained on windows and asked to name the leader (docs/design.md
// "The adversary", "One generation, as data" steps 4 and 6).
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/config.hpp"
#include "common/rng.hpp"
#include "coordinator/nn/discriminator_net.hpp"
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

  // Optimiser and batch settings of an experiment's discriminator section.
  static TrainerOptions from_config(const DiscriminatorConfig& cfg);
};

// The network shape an experiment implies: N from flight.robots, C from
// samples_per_window(), channels/hidden/dropout from the discriminator section.
nn::DiscriminatorShape discriminator_shape(const Experiment& e);
nn::DiscriminatorShape discriminator_shape(const DiscriminatorConfig& cfg, int robots);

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
  // shuffling and dropout draw from Rng(derive_seed(seed, {1})).
  Discriminator(const nn::DiscriminatorShape& shape, const TrainerOptions& options, std::uint64_t seed);
  // Takes over `net` (e.g. loaded from a weights file); the same streams.
  Discriminator(nn::DiscriminatorNet<float> net, const TrainerOptions& options, std::uint64_t seed);
  Discriminator(const Discriminator&) = delete;
  Discriminator& operator=(const Discriminator&) = delete;

  // One epoch of SGD over all windows ((count × C × N × 3) and (count)
  // labels in [0, N)). Throws std::invalid_argument on a size mismatch or no
  // windows, TrainingDiverged when a batch's loss or a parameter after the
  // epoch is not finite (a batch with a non-finite loss is not applied).
  // Allocation-free once a full batch has been seen.
  EpochStats train_epoch(std::span<const float> windows, std::span<const std::int32_t> labels);

  // Eval-mode logits of every window: out = (count × N), window-major.
  void logits(std::span<const float> windows, std::vector<float>& out);
  // Eval-mode probabilities and losses against `labels`.
  WindowEvaluation evaluate(std::span<const float> windows, std::span<const std::int32_t> labels);
  // A flight's P (docs/design.md "Objective") from its windows.
  FlightScore score_flight(const WindowSet& flight_windows, const ObjectiveConfig& objective);

  nn::DiscriminatorNet<float>& network() { return net_; }
  const nn::DiscriminatorNet<float>& network() const { return net_; }
  nn::Sgd<float>& optimizer() { return sgd_; }
  const nn::Sgd<float>& optimizer() const { return sgd_; }
  TrainerOptions& options() { return options_; }
  // The shuffle/dropout stream (its state belongs in a checkpoint).
  Rng& rng() { return rng_; }

 private:
  int check_windows(std::span<const float> windows, std::size_t labels) const;
  [[noreturn]] void diverged(const std::string& what) const;
  std::vector<nn::Param<float>*> param_list();

  nn::DiscriminatorNet<float> net_;
  TrainerOptions options_;
  nn::Sgd<float> sgd_;
  Rng rng_;
  std::vector<int> order_;
  nn::Buffer<float> batch_x_, dlogits_;
  nn::Buffer<std::int32_t> batch_y_;
  nn::Buffer<double> batch_loss_;
};

}  // namespace privflock
