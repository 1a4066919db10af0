// The adversary as the run loop sees it: the discriminator network (of
// discriminator.architecture), its optimiser, its training set (the windows
// of the K most recent qualifying flights) and every random stream it uses,
// as one object whose whole state serialises into a checkpoint. Built on
// trainer.hpp and windows.hpp.
//
// discriminator.observation_order "shuffled": every window the adversary
// judges or is tested on (judge, windows_of) has its robots in a random
// order drawn from a seed of the flight (its observations and leader) and
// the adversary's seed, so a flight's score is a function of the flight and
// the run seed; every training window (pretrain, train_generation) gets a
// fresh order each epoch from the trainer's stream. The archive keeps the
// windows in index order.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "common/config.hpp"
#include "common/flight.hpp"
#include "coordinator/adversary/trainer.hpp"  // FlightScore, EpochStats
#include "coordinator/adversary/windows.hpp"

namespace privflock {

class Adversary {
 public:
  // A fresh network with PyTorch's default initialisation from `seed`.
  Adversary(const DiscriminatorConfig& cfg, int robots, std::uint64_t seed);
  ~Adversary();
  Adversary(const Adversary&) = delete;
  Adversary& operator=(const Adversary&) = delete;

  DiscriminatorArchitecture architecture() const;
  ObservationOrder observation_order() const;

  // Replaces the weights with a weights file's; throws std::runtime_error
  // (naming both shapes, or both architectures) when the file does not fit
  // this network.
  void load_weights(const std::string& path);
  // The weights file bytes (coordinator/adversary/weights_file.hpp format).
  std::string weights_bytes() const;
  // Replaces the weights with weights-file bytes (as weights_bytes() gives);
  // throws as load_weights, naming `source`.
  void set_weights(const std::string& bytes, const std::string& source);

  // Windows of one flight (non-overlapping, centred), labelled with its leader.
  int window_count(const FlightResult& r) const;

  // Scores a flight with the current network in evaluation mode; its P
  // follows `objective` (γ).
  FlightScore judge(const FlightResult& r, const ObjectiveConfig& objective);
  // As judge, on windows already cut (and perhaps transformed: an observer's
  // noise or robot order, tools/eval) of one flight.
  FlightScore judge_windows(const WindowSet& flight_windows, const ObjectiveConfig& objective);

  // Every disjoint window of the given flights, in their order, as judge() sees them.
  WindowSet windows_of(const std::vector<const FlightResult*>& flights) const;

  // Pretraining: pc.epochs epochs on `train`, the learning rate following
  // pc.schedule (cosine: annealed per epoch from discriminator.learning_rate
  // to pc.min_learning_rate, as PyTorch's CosineAnnealingLR with T_max =
  // epochs); `on_epoch(epoch, stats)` after each (1-based). Then the
  // optimiser starts afresh: momentum zero, the constant
  // discriminator.learning_rate. Returns the last epoch's statistics.
  EpochStats pretrain(const WindowSet& train, const PretrainConfig& pc,
                      const std::function<void(int, const EpochStats&)>& on_epoch = {});
  // Accuracy of the current network on `windows` (evaluation mode); NaN for none.
  double accuracy_on(const WindowSet& windows);

  // The online training set: adds a flight's windows (the oldest flight drops
  // out beyond discriminator.train_flights).
  void archive_flight(const FlightResult& r);
  int archived_flights() const;
  // The archive's windows per leader label: N counts (entry i = robot i),
  // adding up to the windows train_generation() trains on.
  std::vector<int> archive_labels() const;
  // One or more epochs (discriminator.epochs_per_generation) on the archive.
  EpochStats train_generation();

  // Everything: weights, BatchNorm statistics, momentum, archive, RNG states.
  std::string save_state() const;
  // Throws std::runtime_error on a damaged or mismatched state.
  void restore_state(const std::string& bytes);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace privflock
