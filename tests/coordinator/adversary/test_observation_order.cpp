// discriminator.observation_order "shuffled" and the set network in training:
// robot orders are permutations drawn from their seed, labels follow the
// leader, the adversary's windows are a function of the flight and its seed,
// and training either network is bit-reproducible.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numeric>

#include "coordinator/adversary/adversary.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/windows.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock {
namespace {

using test::fake_flight;

// Robot `robot`'s C × 3 values in window k of `w`.
std::vector<float> robot_track(const WindowSet& w, int k, int robot) {
  std::vector<float> out;
  const float* win = w.data.data() + static_cast<std::size_t>(k) * w.window_size();
  for (int c = 0; c < w.samples; ++c)
    for (int a = 0; a < 3; ++a) out.push_back(win[(c * w.robots + robot) * 3 + a]);
  return out;
}

// A drawn order is a permutation; the same seed draws the same order; reorder_window
// puts robot order[i] in slot i and returns the leader's slot.
TEST(ObservationOrderTest, OrdersArePermutationsAndWindowsFollowThem) {
  std::vector<int> a(9), b(9);
  Rng ra(5), rb(5);
  draw_robot_order(a, ra);
  draw_robot_order(b, rb);
  EXPECT_EQ(a, b);
  std::vector<int> sorted = a;
  std::sort(sorted.begin(), sorted.end());
  std::vector<int> iota(9);
  std::iota(iota.begin(), iota.end(), 0);
  EXPECT_EQ(sorted, iota);
  EXPECT_NE(a, iota);  // (a fixed seed; 1 in 9! to be the identity)

  const WindowSet w = make_windows(fake_flight(9, 11, 4), 11);
  WindowSet out = w;
  const std::int32_t slot = reorder_window(w.data.data(), 11, a, 4, out.data.data());
  EXPECT_EQ(a[slot], 4);
  for (int i = 0; i < 9; ++i) EXPECT_EQ(robot_track(out, 0, i), robot_track(w, 0, a[i])) << i;
  EXPECT_THROW(reorder_window(w.data.data(), 11, a, 9, out.data.data()), std::invalid_argument);
}

// The leader's slot after shuffling is uniform over the N slots.
TEST(ObservationOrderTest, ShuffledLeaderSlotIsUniform) {
  const int N = 4, draws = 8000;
  std::vector<int> counts(N, 0), order(N);
  const std::vector<float> window(static_cast<std::size_t>(N) * 3, 0.f);
  std::vector<float> out(window.size());
  Rng rng(9);
  for (int k = 0; k < draws; ++k) {
    draw_robot_order(order, rng);
    ++counts[reorder_window(window.data(), 1, order, 1, out.data())];
  }
  for (int c : counts) EXPECT_NEAR(c, draws / N, 5 * std::sqrt(draws * 0.25 * 0.75));
}

// shuffle_robot_order: each window in its own order, the label at the leader's
// new slot; the same seed gives the same bytes.
TEST(ObservationOrderTest, ShuffledWindowsKeepTheirLeaderAndAreSeeded) {
  const WindowSet w = make_windows(fake_flight(9, 55, 6), 11);
  ASSERT_EQ(w.count(), 5);
  WindowSet s1 = w, s2 = w, s3 = w;
  Rng r1(8), r2(8), r3(9);
  shuffle_robot_order(s1, r1);
  shuffle_robot_order(s2, r2);
  shuffle_robot_order(s3, r3);
  EXPECT_EQ(s1.data, s2.data);
  EXPECT_EQ(s1.labels, s2.labels);
  EXPECT_NE(s1.data, s3.data);
  for (int k = 0; k < w.count(); ++k) EXPECT_EQ(robot_track(s1, k, s1.labels[k]), robot_track(w, k, 6)) << k;
  EXPECT_NE(s1.labels, w.labels);  // 6 stays in place in every window with probability 9^-5
}

// The adversary's windows: index order is make_windows' exactly; shuffled ones
// keep their leader, depend on the flight and the seed only (two adversaries
// agree; another flight or seed differs) and judge() scores them.
TEST(ObservationOrderTest, AdversaryShufflesEachFlightFromItsSeed) {
  DiscriminatorConfig cfg;
  cfg.hidden = 16;
  const FlightResult f = fake_flight(9, 33, 2), g = fake_flight(9, 33, 2, 1.f);
  const WindowSet plain = make_windows(f, 11);
  EXPECT_EQ(Adversary(cfg, 9, 1).windows_of({&f}).data, plain.data);
  cfg.observation_order = ObservationOrder::shuffled;
  for (const auto arch : {DiscriminatorArchitecture::cnn, DiscriminatorArchitecture::set}) {
    cfg.architecture = arch;
    Adversary a(cfg, 9, 1), b(cfg, 9, 1), c(cfg, 9, 2);
    EXPECT_EQ(a.architecture(), arch);
    const WindowSet wa = a.windows_of({&f}), wb = b.windows_of({&f});
    EXPECT_EQ(wa.data, wb.data);
    EXPECT_EQ(wa.labels, wb.labels);
    EXPECT_NE(wa.data, c.windows_of({&f}).data);
    EXPECT_NE(wa.labels, a.windows_of({&g}).labels);
    for (int k = 0; k < wa.count(); ++k) EXPECT_EQ(robot_track(wa, k, wa.labels[k]), robot_track(plain, k, 2));
    ObjectiveConfig obj;
    EXPECT_EQ(a.judge(f, obj).privacy_loss, b.judge(f, obj).privacy_loss);
  }
}

template <class Shape>
std::vector<std::vector<float>> trained_values(const Shape& shape, bool shuffle_robots, std::uint64_t seed) {
  Rng data(41);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(200, 9, 11, data, x, y);
  TrainerOptions opt;
  opt.shuffle_robots = shuffle_robots;
  Discriminator d(shape, opt, seed);
  d.train_epoch(x, y);
  d.train_epoch(x, y);
  std::vector<std::vector<float>> out;
  for (const auto* p : d.model().parameter_list()) out.push_back(p->value);
  for (const auto& m : d.optimizer().momentum_buffers()) out.push_back(m);
  return out;
}

// Same seed and data → bit-identical weights and momentum for the set network
// and for either network with shuffled robots; another seed → other weights.
TEST(ObservationOrderTest, TrainingIsBitReproducible) {
  for (const bool shuffle : {false, true}) {
    const auto a = trained_values(nn::SetDiscriminatorShape{}, shuffle, 3);
    EXPECT_EQ(a, trained_values(nn::SetDiscriminatorShape{}, shuffle, 3)) << shuffle;
    EXPECT_NE(a, trained_values(nn::SetDiscriminatorShape{}, shuffle, 4)) << shuffle;
  }
  nn::DiscriminatorShape s;
  s.channels = 4;
  s.hidden = 32;
  EXPECT_EQ(trained_values(s, true, 3), trained_values(s, true, 3));
  EXPECT_NE(trained_values(s, true, 3), trained_values(s, false, 3));
}

// The set network learns the separable synthetic task, also from shuffled robots.
TEST(ObservationOrderTest, SetNetworkLearnsSeparableTask) {
  Rng data(31);
  std::vector<float> xtr, xte;
  std::vector<std::int32_t> ytr, yte;
  test::synthetic_windows(1600, 9, 11, data, xtr, ytr);
  test::synthetic_windows(400, 9, 11, data, xte, yte);
  TrainerOptions opt;
  opt.shuffle_robots = true;
  Discriminator d(nn::SetDiscriminatorShape{}, opt, 7);
  for (int e = 0; e < 6; ++e) d.train_epoch(xtr, ytr);
  EXPECT_GE(d.evaluate(xte, yte).accuracy, 0.95);
}

}  // namespace
}  // namespace privflock
