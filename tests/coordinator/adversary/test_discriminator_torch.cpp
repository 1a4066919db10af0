// Our discriminator against PyTorch's (tools/torch_reference.py, Debian's
// /usr/bin/python3 with python3-torch): same weights → same logits; one
// no-shuffle, no-dropout epoch → same weights. Skipped when torch is missing.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>

#include "coordinator/files/npy.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock {
namespace {

const std::string kPython = "/usr/bin/python3";
const std::string kTools = std::string(PRIVFLOCK_SOURCE_DIR) + "/tools/";

bool torch_available() {
  static const bool ok =
      std::system((kPython + " -c 'import torch, numpy' >/dev/null 2>&1").c_str()) == 0;
  return ok;
}

int run(const std::string& cmd) { return std::system((cmd + " >/dev/null").c_str()); }

double max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  EXPECT_EQ(a.size(), b.size());
  double m = 0;
  for (std::size_t i = 0; i < std::min(a.size(), b.size()); ++i)
    m = std::max(m, static_cast<double>(std::abs(a[i] - b[i])));
  return m;
}

// Random positions like centred windows (metres), and random labels.
void random_data(int count, Rng& rng, std::vector<float>& x, std::vector<std::int32_t>& y) {
  x.resize(static_cast<std::size_t>(count) * 11 * 9 * 3);
  for (auto& v : x) v = static_cast<float>(rng.normal(0, 3));
  y.resize(count);
  for (auto& l : y) l = static_cast<std::int32_t>(rng.below(9));
}

// Same initial weights and data: eval-mode logits, then after one epoch (150 windows,
// batches 64/64/22, no shuffle, no dropout) every tensor and the eval logits agree with PyTorch.
TEST(DiscriminatorTorchTest, LogitsAndOneEpochMatchPyTorch) {
  if (!torch_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import torch (install python3-torch)";
  test::TempDir dir("torch_compare");
  Rng data(71);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  random_data(150, data, x, y);
  write_npy(dir.file("x.npy"), {150, 11, 9, 3}, x);
  write_npy(dir.file("y.npy"), {150}, y);
  TrainerOptions opt;
  opt.shuffle = false;
  opt.dropout = false;
  Discriminator d(nn::DiscriminatorShape{}, opt, 5);
  save_weights(d.network(), dir.file("w0.bin"));

  ASSERT_EQ(run(kPython + " " + kTools + "torch_reference.py forward --weights " + dir.file("w0.bin") +
                " --windows " + dir.file("x.npy") + " --out-logits " + dir.file("l0.npy")),
            0);
  std::vector<float> ours;
  d.logits(x, ours);
  const double logit_diff = max_abs_diff(ours, read_npy_f32(dir.file("l0.npy")).data);
  EXPECT_LT(logit_diff, 1e-4);

  ASSERT_EQ(run(kPython + " " + kTools + "torch_reference.py train --weights " + dir.file("w0.bin") +
                " --windows " + dir.file("x.npy") + " --labels " + dir.file("y.npy") + " --out-weights " +
                dir.file("w1.bin") + " --out-logits " + dir.file("l1.npy")),
            0);
  d.train_epoch(x, y);
  const auto theirs = load_weights(dir.file("w1.bin"));
  double weight_diff = 0;
  for (int i = 0; i < 8; ++i) {
    const double m = max_abs_diff(d.network().parameters()[i]->value, theirs.parameters()[i]->value);
    EXPECT_LT(m, 1e-4) << d.network().parameters()[i]->name;
    weight_diff = std::max(weight_diff, m);
  }
  const double rm = max_abs_diff(d.network().batchnorm().running_mean(), theirs.batchnorm().running_mean());
  const double rv = max_abs_diff(d.network().batchnorm().running_var(), theirs.batchnorm().running_var());
  EXPECT_LT(rm, 1e-4);
  EXPECT_LT(rv, 1e-3);
  EXPECT_EQ(d.network().batchnorm().num_batches_tracked(), theirs.batchnorm().num_batches_tracked());
  d.logits(x, ours);
  const double after_diff = max_abs_diff(ours, read_npy_f32(dir.file("l1.npy")).data);
  EXPECT_LT(after_diff, 1e-3);
  std::printf("[ torch    ] max |Δ| logits before %.3g, weights after epoch %.3g, running mean %.3g, "
              "running var %.3g, logits after %.3g\n",
              logit_diff, weight_diff, rm, rv, after_diff);
}

// The published pretrained weights (PyTorch state_dict, input [11, 9, 3]) import and give PyTorch's logits.
TEST(DiscriminatorTorchTest, ImportsPublishedPretrainWeights) {
  const std::string pt = std::string(PRIVFLOCK_SOURCE_DIR) + "/../shared/data/pretrain-weights.pt";
  if (!std::filesystem::exists(pt)) GTEST_SKIP() << pt << " not present";
  if (!torch_available()) GTEST_SKIP() << "/usr/bin/python3 cannot import torch (install python3-torch)";
  test::TempDir dir("torch_pretrain");
  ASSERT_EQ(run(kPython + " " + kTools + "import_torch_weights.py " + pt + " " + dir.file("pre.bin")), 0);
  auto net = load_weights(dir.file("pre.bin"));
  EXPECT_EQ(net.shape().robots, 9);
  EXPECT_EQ(net.shape().samples, 11);
  EXPECT_EQ(net.parameter_count(), 227945);
  Rng data(81);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  random_data(40, data, x, y);
  write_npy(dir.file("x.npy"), {40, 11, 9, 3}, x);
  ASSERT_EQ(run(kPython + " " + kTools + "torch_reference.py forward --weights " + pt + " --windows " +
                dir.file("x.npy") + " --out-logits " + dir.file("l.npy")),
            0);
  Discriminator d(std::move(net), TrainerOptions{}, 1);
  std::vector<float> ours;
  d.logits(x, ours);
  const double diff = max_abs_diff(ours, read_npy_f32(dir.file("l.npy")).data);
  EXPECT_LT(diff, 1e-4);
  std::printf("[ torch    ] pretrain-weights.pt logits max |Δ| %.3g\n", diff);
}

}  // namespace
}  // namespace privflock
