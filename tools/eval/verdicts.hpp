// What discriminators make of an observer's view of a set of flights
// (flock-eval): a trained discriminator's verdict, and a retrained adversary
// (a fresh discriminator of the experiment's architecture trained on some of
// the flights and tested on the others, split by flight).
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <nlohmann/json.hpp>

#include "common/config.hpp"
#include "coordinator/adversary/adversary.hpp"
#include "coordinator/adversary/windows.hpp"

namespace privflock::eval {

// A discriminator's verdict on flights' windows.
struct Verdict {
  int correct = 0;   // windows whose leader it named
  int windows = 0;
  int flights = 0;   // flights with at least one window
  double mean_privacy = 0;     // mean over those flights of P = 1 / (mean CE + γ)
  double mean_confidence = 0;  // mean over windows of p(true leader)
};

// Judges every flight's windows (one WindowSet per flight) in evaluation mode.
Verdict judge(Adversary& adversary, std::span<const WindowSet> flights, const ObjectiveConfig& objective);

// accuracy, correct, windows, flights, wilson95 [lo, hi], chance 1/N, mean_P,
// mean_confidence (accuracy null for no windows).
nlohmann::json verdict_json(const Verdict& v, int robots);

struct RetrainOptions {
  double train_fraction = 0.7;  // of the flights with windows, rounded, at least 1, leaving at least 1
  int epochs = 0;               // pretraining epochs (with the experiment's pretrain schedule)
  std::uint64_t seed = 0;       // the split, the initial weights, shuffles and dropout
  // The network (default: discriminator.architecture) and the robot order it
  // trains on (default: discriminator.observation_order): shuffled gives
  // every training window a fresh random order each epoch (the trainer's
  // shuffle_robots), index trains on the windows as given.
  std::optional<DiscriminatorArchitecture> architecture;
  std::optional<ObservationOrder> order;
};

// e's discriminator section with o's architecture and order where o gives them.
DiscriminatorConfig retrain_config(const Experiment& e, const RetrainOptions& o);

struct Retrained {
  Verdict test;                  // on the held-out flights
  int train_flights = 0;
  int train_windows = 0;
  double train_accuracy = 0;     // last epoch's
  double majority_baseline = 0;  // share of test windows whose label is the training set's commonest
};

// A fresh adversary of retrain_config(e, o), pretrained (Adversary::pretrain,
// e.pretrain's schedule, `epochs` epochs) on the windows of a seeded
// 70 % of `flights` and tested on the rest. Fewer than 2 flights with
// windows: nullopt-like, test.windows = 0 and train_flights = 0.
Retrained retrain_and_test(const Experiment& e, std::span<const WindowSet> flights, const RetrainOptions& o);

nlohmann::json retrained_json(const Retrained& r, int robots);

}  // namespace privflock::eval
