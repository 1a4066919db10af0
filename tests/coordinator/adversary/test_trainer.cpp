// Training the discriminator: learning, determinism, flight scores, bad inputs.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "coordinator/nn/cross_entropy.hpp"
#include "coordinator/nn/discriminator_net.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock {
namespace {

using test::small_shape;

using nn::DiscriminatorShape;

// A separable task (the leader pulls ahead of the flock) reaches ≥ 95% held-out accuracy in a few epochs.
TEST(DiscriminatorTrainingTest, LearnsSeparableSyntheticTask) {
  Rng data(31);
  std::vector<float> xtr, xte;
  std::vector<std::int32_t> ytr, yte;
  test::synthetic_windows(1600, 9, 11, data, xtr, ytr);
  test::synthetic_windows(400, 9, 11, data, xte, yte);
  Discriminator d(DiscriminatorShape{}, TrainerOptions{}, 7);
  EpochStats st;
  for (int e = 0; e < 6; ++e) st = d.train_epoch(xtr, ytr);
  const auto ev = d.evaluate(xte, yte);
  EXPECT_GE(ev.accuracy, 0.95) << "train loss " << st.mean_loss << " acc " << st.accuracy;
  EXPECT_LT(ev.mean_cross_entropy, st.mean_loss + 0.5);
  EXPECT_GT(ev.mean_confidence, 0.8);
}

// Same seed and data → bit-identical weights, BN buffers and momentum after an epoch
// (shuffling and dropout on); a different seed → different weights.
TEST(DiscriminatorTrainingTest, SameSeedSameWeights) {
  Rng data(41);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(200, 9, 11, data, x, y);
  Discriminator a(DiscriminatorShape{}, TrainerOptions{}, 3), b(DiscriminatorShape{}, TrainerOptions{}, 3),
      c(DiscriminatorShape{}, TrainerOptions{}, 4);
  const auto sa = a.train_epoch(x, y), sb = b.train_epoch(x, y);
  c.train_epoch(x, y);
  EXPECT_EQ(sa.mean_loss, sb.mean_loss);
  for (int i = 0; i < 8; ++i) {
    const auto& pa = a.network().parameters()[i]->value;
    const auto& pb = b.network().parameters()[i]->value;
    ASSERT_EQ(pa.size(), pb.size());
    EXPECT_EQ(std::memcmp(pa.data(), pb.data(), pa.size() * sizeof(float)), 0) << i;
    const auto& ma = a.optimizer().momentum_buffers()[i];
    const auto& mb = b.optimizer().momentum_buffers()[i];
    EXPECT_EQ(std::memcmp(ma.data(), mb.data(), ma.size() * sizeof(float)), 0) << i;
  }
  EXPECT_EQ(a.network().batchnorm().running_var(), b.network().batchnorm().running_var());
  EXPECT_NE(a.network().parameters()[4]->value, c.network().parameters()[4]->value);
}

// Flight score: P = 1 / (mean CE + γ) from eval-mode windows; a flight without windows scores chance (log N).
TEST(DiscriminatorTrainingTest, ScoreFlightUsesPrivacyLoss) {
  Discriminator d(DiscriminatorShape{}, TrainerOptions{}, 9);
  Rng data(51);
  WindowSet w;
  w.samples = 11;
  w.robots = 9;
  test::synthetic_windows(24, 9, 11, data, w.data, w.labels);
  ObjectiveConfig obj;
  const auto s = d.score_flight(w, obj);
  const auto ev = d.evaluate(w.data, w.labels);
  EXPECT_EQ(s.windows, 24);
  EXPECT_DOUBLE_EQ(s.mean_cross_entropy, ev.mean_cross_entropy);
  EXPECT_NEAR(s.privacy_loss, 1.0 / (ev.mean_cross_entropy + obj.gamma), 1e-12);
  WindowSet empty;
  empty.samples = 11;
  empty.robots = 9;
  EXPECT_NEAR(d.score_flight(empty, obj).mean_cross_entropy, std::log(9.0), 1e-12);
}

// Bad inputs to the trainer are std::invalid_argument naming the sizes.
TEST(DiscriminatorTrainingTest, RejectsMismatchedInputs) {
  Discriminator d(small_shape(), TrainerOptions{}, 1);
  std::vector<float> x(36 * 2 + 1);
  std::vector<std::int32_t> y(2);
  EXPECT_THROW(d.train_epoch(x, y), std::invalid_argument);
  x.resize(72);
  y.resize(3);
  EXPECT_THROW(d.train_epoch(x, y), std::invalid_argument);
}

// A non-finite window makes its batch's loss non-finite: training stops with TrainingDiverged before that
// batch changes the network.
TEST(DiscriminatorTrainingTest, NonFiniteLossStopsTraining) {
  TrainerOptions opt;
  opt.shuffle = false;
  Discriminator d(small_shape(), opt, 1);
  Rng data(61);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(10, 4, 3, data, x, y);
  x[7] = std::nanf("");
  const auto before = d.network().parameters()[4]->value;
  try {
    d.train_epoch(x, y);
    FAIL() << "no TrainingDiverged";
  } catch (const TrainingDiverged& e) {
    EXPECT_NE(std::string(e.what()).find("the loss of batch 1 is nan"), std::string::npos) << e.what();
  }
  EXPECT_EQ(d.network().parameters()[4]->value, before);
}

// A learning rate that blows the weights up stops training within a few epochs instead of going on with NaN.
TEST(DiscriminatorTrainingTest, DivergingLearningRateStopsTraining) {
  TrainerOptions opt;
  opt.sgd.learning_rate = 1e30;
  opt.sgd.grad_clip = 1e30;
  Discriminator d(small_shape(), opt, 1);
  Rng data(62);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(200, 4, 3, data, x, y);
  EXPECT_THROW(
      for (int e = 0; e < 5; ++e) d.train_epoch(x, y), TrainingDiverged);
}

}  // namespace
}  // namespace privflock
