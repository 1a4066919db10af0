#include "tools/eval/verdicts.hpp"

#include <gtest/gtest.h>

#include <vector>

#include "tests/tools/eval_test_util.hpp"
#include "tools/eval/observer.hpp"

namespace privflock::eval {
namespace {

constexpr int kSamples = 55;  // 5 windows of C = 11
constexpr int kFlights = 30;

// kFlights synthetic flights, leader uniform (or `fixed_leader`), as an observer sees them.
std::vector<WindowSet> views(bool leader_leaves, int fixed_leader, ObservationOrder order, std::uint64_t seed) {
  const Experiment e = test::small_experiment();
  Rng rng(seed);
  std::vector<WindowSet> out;
  for (int k = 0; k < kFlights; ++k) {
    const int leader = fixed_leader >= 0 ? fixed_leader : static_cast<int>(rng.below(5));
    const FlightResult f = test::synthetic_flight(e.flight.robots, kSamples, leader, leader_leaves, rng);
    out.push_back(observe(f, e.discriminator.samples_per_window(), Observer{0.0, order, seed}, k));
  }
  return out;
}

double accuracy(const Verdict& v) { return static_cast<double>(v.correct) / v.windows; }

RetrainOptions retrain(int epochs) {
  RetrainOptions o;
  o.train_fraction = 0.7;
  o.epochs = epochs;
  o.seed = 11;
  return o;
}

// A leader that flies away from the flock is named ≈ always by the
// retrained adversary, in index order and in shuffled order (it must find
// the robot that leaves, wherever its row is); the split is by flight (21
// train, 9 test flights of 5 windows).
TEST(EvalVerdicts, RetrainedAdversaryNamesALeaderThatLeaves) {
  const Experiment e = test::small_experiment();
  for (ObservationOrder order : {ObservationOrder::index, ObservationOrder::shuffled}) {
    const Retrained r = retrain_and_test(e, views(true, -1, order, 1), retrain(40));
    EXPECT_EQ(r.train_flights, 21);
    EXPECT_EQ(r.train_windows, 105);
    EXPECT_EQ(r.test.flights, 9);
    EXPECT_EQ(r.test.windows, 45);
    EXPECT_GE(accuracy(r.test), 0.95) << to_string(order);
  }
}

// The set network as the retrained adversary (an experiment of the cnn):
// trained in shuffled order (a fresh order per window each epoch) it still
// names a leader that leaves ≈ always, in either observed order.
TEST(EvalVerdicts, RetrainedSetAdversaryNamesALeaderThatLeaves) {
  const Experiment e = test::small_experiment();
  RetrainOptions o = retrain(40);
  o.architecture = DiscriminatorArchitecture::set;
  for (ObservationOrder order : {ObservationOrder::index, ObservationOrder::shuffled}) {
    o.order = order;
    EXPECT_EQ(retrain_config(e, o).architecture, DiscriminatorArchitecture::set);
    const Retrained r = retrain_and_test(e, views(true, -1, order, 1), o);
    EXPECT_EQ(r.test.windows, 45);
    EXPECT_GE(accuracy(r.test), 0.95) << to_string(order);
  }
}

// retrain_config: the experiment's discriminator section unless the options
// say otherwise.
TEST(EvalVerdicts, RetrainConfigDefaultsToTheExperiment) {
  Experiment e = test::small_experiment();
  e.discriminator.architecture = DiscriminatorArchitecture::set;
  e.discriminator.observation_order = ObservationOrder::shuffled;
  RetrainOptions o = retrain(1);
  EXPECT_EQ(retrain_config(e, o).architecture, DiscriminatorArchitecture::set);
  EXPECT_EQ(retrain_config(e, o).observation_order, ObservationOrder::shuffled);
  o.architecture = DiscriminatorArchitecture::cnn;
  o.order = ObservationOrder::index;
  EXPECT_EQ(retrain_config(e, o).architecture, DiscriminatorArchitecture::cnn);
  EXPECT_EQ(retrain_config(e, o).observation_order, ObservationOrder::index);
  EXPECT_EQ(retrain_config(e, o).set_hidden, e.discriminator.set_hidden);
}

// When nothing but the slot tells the leader (identical random walks, the
// leader always robot 3), the index order gives the retrained adversary the
// slot (≈ 100 %, like the majority baseline) and the shuffled order leaves it
// at chance (1/5).
TEST(EvalVerdicts, SlotOnlyCueIsChanceWhenShuffled) {
  const Experiment e = test::small_experiment();
  const Retrained indexed = retrain_and_test(e, views(false, 3, ObservationOrder::index, 2), retrain(20));
  EXPECT_GE(accuracy(indexed.test), 0.95);
  EXPECT_DOUBLE_EQ(indexed.majority_baseline, 1.0);
  const Retrained shuffled = retrain_and_test(e, views(false, 3, ObservationOrder::shuffled, 2), retrain(20));
  EXPECT_LE(accuracy(shuffled.test), 0.42);  // chance 0.2; 45 windows: sd 0.06
}

// A discriminator that learned only slot identity (trained on index-order
// flights whose leader is always robot 3) names the leader under the index
// order and is at chance under the shuffled order.
TEST(EvalVerdicts, SlotDiscriminatorIsChanceWhenShuffled) {
  const Experiment e = test::small_experiment();
  Adversary slot(e.discriminator, e.flight.robots, 5);
  WindowSet train;
  for (const WindowSet& w : views(false, 3, ObservationOrder::index, 3)) append_windows(train, w);
  PretrainConfig pc = e.pretrain;
  pc.epochs = 20;
  slot.pretrain(train, pc);
  const Verdict index = judge(slot, views(false, 3, ObservationOrder::index, 4), e.objective);
  const Verdict shuffled = judge(slot, views(false, 3, ObservationOrder::shuffled, 4), e.objective);
  EXPECT_EQ(index.windows, kFlights * 5);
  EXPECT_EQ(index.flights, kFlights);
  EXPECT_GE(accuracy(index), 0.95);
  EXPECT_NEAR(accuracy(shuffled), 0.2, 0.1);  // 150 windows: sd 0.033
  EXPECT_GT(index.mean_privacy, shuffled.mean_privacy);
}

// verdict_json carries the sample sizes, the Wilson interval and chance.
TEST(EvalVerdicts, VerdictJsonHasSampleSizesAndInterval) {
  Verdict v;
  v.correct = 5;
  v.windows = 10;
  v.flights = 2;
  const auto j = verdict_json(v, 4);
  EXPECT_DOUBLE_EQ(j["accuracy"].get<double>(), 0.5);
  EXPECT_EQ(j["windows"], 10);
  EXPECT_EQ(j["flights"], 2);
  EXPECT_DOUBLE_EQ(j["chance"].get<double>(), 0.25);
  EXPECT_NEAR(j["wilson95"][0].get<double>(), 0.2366, 1e-4);
  EXPECT_NEAR(j["wilson95"][1].get<double>(), 0.7634, 1e-4);
}

}  // namespace
}  // namespace privflock::eval
