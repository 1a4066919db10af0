// The weights and optimiser-state files: round trips and clear errors for bad files.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <functional>

#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "coordinator/adversary/windows.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock {
namespace {

using test::error_of;

nn::DiscriminatorNet<float> trained_net() {
  Discriminator d(nn::DiscriminatorShape{}, TrainerOptions{}, 17);
  Rng data(3);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(70, 9, 11, data, x, y);
  d.train_epoch(x, y);
  return std::move(d.network());
}

// Weights file: write → read gives identical parameters, BN running stats and counter.
TEST(WeightsFileTest, RoundTripIsExact) {
  test::TempDir dir("weights_roundtrip");
  const auto net = trained_net();
  save_weights(net, dir.file("w.bin"));
  const auto back = load_weights(dir.file("w.bin"));
  EXPECT_TRUE(back.shape() == net.shape());
  for (int i = 0; i < 8; ++i) EXPECT_EQ(back.parameters()[i]->value, net.parameters()[i]->value);
  EXPECT_EQ(back.batchnorm().running_mean(), net.batchnorm().running_mean());
  EXPECT_EQ(back.batchnorm().running_var(), net.batchnorm().running_var());
  EXPECT_EQ(back.batchnorm().num_batches_tracked(), 2);
  EXPECT_EQ(encode_weights(back), encode_weights(net));
}

// Weights file errors: truncation, corruption, wrong magic, version, and shape
// mismatch (naming both shapes) are FileFormatErrors with a message; the target is untouched.
TEST(WeightsFileTest, BadFilesGiveClearErrors) {
  const auto net = trained_net();
  const std::string good = encode_weights(net);
  for (std::size_t cut : {std::size_t{0}, std::size_t{5}, std::size_t{20}, std::size_t{100}, good.size() / 2,
                          good.size() - 1}) {
    const auto msg = error_of([&] { decode_weights(std::string_view(good).substr(0, cut), "w.bin"); });
    EXPECT_NE(msg.find("w.bin"), std::string::npos) << cut << ": " << msg;
    EXPECT_TRUE(msg.find("truncated") != std::string::npos || msg.find("not a") != std::string::npos ||
                msg.find("corrupt") != std::string::npos)
        << cut << ": " << msg;
  }
  std::string flipped = good;
  flipped[good.size() - 100] ^= 1;
  EXPECT_NE(error_of([&] { decode_weights(flipped, "w.bin"); }).find("CRC mismatch"), std::string::npos);
  std::string magic = good;
  magic[0] = 'X';
  EXPECT_NE(error_of([&] { decode_weights(magic, "w.bin"); }).find("not a 'PFLKDISC' file"), std::string::npos);
  std::string version = good;
  version[8] = 9;
  std::uint32_t crc = crc32(std::string_view(version).substr(0, version.size() - 4));
  std::memcpy(version.data() + version.size() - 4, &crc, 4);
  EXPECT_NE(error_of([&] { decode_weights(version, "w.bin"); }).find("version 9"), std::string::npos);

  nn::DiscriminatorShape other;
  other.robots = 5;
  nn::DiscriminatorNet<float> target(other);
  const auto before = target.parameters()[0]->value;
  const auto msg = error_of([&] { decode_weights_into(target, good, "w.bin"); });
  EXPECT_NE(msg.find("N=9 C=11 channels=16 hidden=512"), std::string::npos) << msg;
  EXPECT_NE(msg.find("N=5 C=11 channels=16 hidden=512"), std::string::npos) << msg;
  EXPECT_EQ(target.parameters()[0]->value, before);
  EXPECT_NE(error_of([] { load_weights("/nonexistent/w.bin"); }).find("cannot open"), std::string::npos);
}

// A tensor whose shape disagrees with the header names both shapes.
TEST(WeightsFileTest, TensorShapeMismatchNamesBothShapes) {
  const auto net = trained_net();
  TensorFile f = decode_tensor_file(encode_weights(net), {'P', 'F', 'L', 'K', 'D', 'I', 'S', 'C'}, "m");
  for (auto& t : f.tensors)
    if (t.name == "fc2.bias") {
      t.shape = {3, 3};
    }
  const auto msg = error_of([&] { decode_weights(encode_tensor_file(f), "w.bin"); });
  EXPECT_NE(msg.find("'fc2.bias' has shape [3, 3] in the file but the network expects [9]"), std::string::npos)
      << msg;
}

// A weights file with a non-finite parameter or BN statistic, or a negative running variance, is refused
// naming the tensor and index, and the target network keeps its values.
TEST(WeightsFileTest, NonFiniteValuesAreRefusedNamingTensor) {
  const auto good = trained_net();
  auto refused = [&](const std::function<void(nn::DiscriminatorNet<float>&)>& damage) {
    nn::DiscriminatorNet<float> bad = decode_weights(encode_weights(good), "copy");
    damage(bad);
    nn::DiscriminatorNet<float> target = decode_weights(encode_weights(good), "copy");
    const std::string msg = error_of([&] { decode_weights_into(target, encode_weights(bad), "w.bin"); });
    EXPECT_EQ(encode_weights(target), encode_weights(good)) << msg;
    EXPECT_NE(error_of([&] { decode_weights(encode_weights(bad), "w.bin"); }), "(no FileFormatError)");
    return msg;
  };
  EXPECT_NE(refused([](auto& n) { n.parameters()[4]->value[5] = std::nanf(""); })
                .find("w.bin: tensor 'fc1.weight' holds nan at index 5"),
            std::string::npos);
  EXPECT_NE(refused([](auto& n) { n.parameters()[7]->value[8] = -INFINITY; }).find("'fc2.bias' holds -inf at index 8"),
            std::string::npos);
  EXPECT_NE(refused([](auto& n) { n.batchnorm().running_mean()[2] = INFINITY; }).find("'bn.running_mean'"),
            std::string::npos);
  EXPECT_NE(refused([](auto& n) { n.batchnorm().running_var()[1] = -1.0f; })
                .find("'bn.running_var' holds -1.000000 at index 1; its values must be finite and >= 0"),
            std::string::npos);
}

// A header promising a network larger than the file holds is refused before any network is made
// (fuzzing found int overflow and huge allocations from such headers).
TEST(WeightsFileTest, HeaderLargerThanFileIsRefused) {
  auto header_only = [](std::vector<std::int64_t> header) {
    TensorFile f;
    f.magic = {'P', 'F', 'L', 'K', 'D', 'I', 'S', 'C'};
    f.header = std::move(header);
    return encode_tensor_file(f);
  };
  EXPECT_NE(error_of([&] { decode_weights(header_only({1 << 20, 1 << 20, 1 << 20, 1 << 20}), "w.bin"); })
                .find("w.bin: corrupt header [1048576, 1048576, 1048576, 1048576] (a network too large to hold)"),
            std::string::npos);
  // 65536 × 3,000,000 fc1 weights would be 786 GB: the missing tensor is named instead.
  EXPECT_NE(error_of([&] { decode_weights(header_only({1000, 1000, 1000, 65536}), "w.bin"); })
                .find("w.bin: missing tensor 'conv.weight'"),
            std::string::npos);
}

// Optimiser state with a non-finite momentum value is refused naming the tensor.
TEST(OptimizerStateTest, NonFiniteMomentumIsRefused) {
  Discriminator a(nn::DiscriminatorShape{}, TrainerOptions{}, 2);
  const std::string good = encode_optimizer_state(a.optimizer(), a.network());
  TensorFile f = decode_tensor_file(good, {'P', 'F', 'L', 'K', 'S', 'G', 'D', '\0'}, "m");
  Tensor& t = f.tensors.at(3);
  std::vector<float> v = t.to_f32();
  v.at(0) = std::nanf("");
  t = Tensor::from_f32(t.name, t.shape, v.data());
  const std::string msg =
      error_of([&] { decode_optimizer_state(a.optimizer(), a.network(), encode_tensor_file(f), "m.bin"); });
  EXPECT_NE(msg.find("m.bin: tensor 'momentum.bn.bias' holds nan at index 0"), std::string::npos) << msg;
  EXPECT_NO_THROW(decode_optimizer_state(a.optimizer(), a.network(), good, "m.bin"));
}

// Optimiser state: momentum buffers and step count round-trip; training continues identically.
TEST(OptimizerStateTest, RoundTripContinuesIdentically) {
  Rng data(4);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(100, 9, 11, data, x, y);
  TrainerOptions opt;
  opt.shuffle = false;
  opt.dropout = false;
  Discriminator a(nn::DiscriminatorShape{}, opt, 2);
  a.train_epoch(x, y);
  const std::string w = encode_weights(a.network()), m = encode_optimizer_state(a.optimizer(), a.network());
  Discriminator b(decode_weights(w, "w"), opt, 2);
  decode_optimizer_state(b.optimizer(), b.network(), m, "m");
  EXPECT_EQ(b.optimizer().steps(), a.optimizer().steps());
  a.train_epoch(x, y);
  b.train_epoch(x, y);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(a.network().parameters()[i]->value, b.network().parameters()[i]->value);
  Discriminator c(nn::DiscriminatorShape{.robots = 5}, opt, 2);
  EXPECT_NE(error_of([&] { decode_optimizer_state(c.optimizer(), c.network(), m, "m"); }).find("does not match"),
            std::string::npos);
}

nn::SetDiscriminatorNet<float> trained_set_net() {
  TrainerOptions opt;
  opt.shuffle_robots = true;
  Discriminator d(nn::SetDiscriminatorShape{}, opt, 17);
  Rng data(3);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(70, 9, 11, data, x, y);
  d.train_epoch(x, y);
  return std::move(d.set_network());
}

// Set-network weights file: write → read (by type or by the file's
// architecture) gives identical parameters and bytes; the magic says "set".
TEST(WeightsFileTest, SetNetworkRoundTripIsExact) {
  test::TempDir dir("set_weights_roundtrip");
  const auto net = trained_set_net();
  save_weights(net, dir.file("w.bin"));
  const std::string bytes = read_file_bytes(dir.file("w.bin"));
  EXPECT_EQ(bytes.substr(0, 8), "PFLKDSET");
  EXPECT_EQ(weights_architecture(bytes, "w.bin"), DiscriminatorArchitecture::set);
  const auto any = load_any_weights(dir.file("w.bin"));
  ASSERT_EQ(any->architecture(), DiscriminatorArchitecture::set);
  const auto& back = static_cast<const nn::SetDiscriminatorNet<float>&>(*any);
  EXPECT_TRUE(back.shape() == net.shape());
  for (int i = 0; i < 8; ++i) EXPECT_EQ(back.parameters()[i]->value, net.parameters()[i]->value);
  EXPECT_EQ(encode_weights(back), bytes);
  nn::SetDiscriminatorNet<float> into(nn::SetDiscriminatorShape{});
  load_weights_into(into, dir.file("w.bin"));
  EXPECT_EQ(encode_weights(into), bytes);
  // The CNN loads by its architecture too.
  const auto cnn = trained_net();
  const auto cnn_any = decode_any_weights(encode_weights(cnn), "c.bin");
  EXPECT_EQ(cnn_any->architecture(), DiscriminatorArchitecture::cnn);
  EXPECT_EQ(encode_weights(*cnn_any), encode_weights(cnn));
}

// A file of the other architecture is refused naming both; shapes are checked
// as for the CNN; the target is untouched.
TEST(WeightsFileTest, ArchitectureMismatchNamesBoth) {
  const std::string set_bytes = encode_weights(trained_set_net());
  const std::string cnn_bytes = encode_weights(trained_net());
  nn::DiscriminatorNet<float> cnn(nn::DiscriminatorShape{});
  const auto before = cnn.parameters()[0]->value;
  auto msg = error_of([&] { decode_weights_into(cnn, set_bytes, "w.bin"); });
  EXPECT_NE(msg.find("w.bin: weights are for the set network but the network is the cnn network"), std::string::npos)
      << msg;
  EXPECT_EQ(cnn.parameters()[0]->value, before);
  EXPECT_NE(error_of([&] { decode_weights(set_bytes, "w.bin"); }).find("not the cnn network"), std::string::npos);
  nn::SetDiscriminatorNet<float> set(nn::SetDiscriminatorShape{});
  msg = error_of([&] { decode_weights_into(set, cnn_bytes, "w.bin"); });
  EXPECT_NE(msg.find("weights are for the cnn network but the network is the set network"), std::string::npos)
      << msg;
  nn::SetDiscriminatorNet<float> narrow(nn::SetDiscriminatorShape{.hidden = 32});
  msg = error_of([&] { decode_weights_into(narrow, set_bytes, "w.bin"); });
  EXPECT_NE(msg.find("N=9 C=11 hidden=64"), std::string::npos) << msg;
  EXPECT_NE(msg.find("N=9 C=11 hidden=32"), std::string::npos) << msg;
  std::string magic = set_bytes;
  magic[0] = 'X';
  EXPECT_NE(error_of([&] { decode_any_weights(magic, "w.bin"); }).find("w.bin"), std::string::npos);
}

// tests/data/cnn_weights_v1.bin was written by the code before the set network
// (commit 628cb93: N = 3, C = 2, channels 2, hidden 4, init_default(Rng(42)),
// BN running mean 0.25 + c, var 1.5 + c, 7 batches). It loads as the CNN with
// those values, and today's writer produces the same bytes.
TEST(WeightsFileTest, CnnFileOfTheOldCodeStillLoads) {
  const std::string path = PRIVFLOCK_SOURCE_DIR "/tests/data/cnn_weights_v1.bin";
  const std::string old_bytes = read_file_bytes(path);
  EXPECT_EQ(weights_architecture(old_bytes, path), DiscriminatorArchitecture::cnn);
  nn::DiscriminatorShape s;
  s.robots = 3;
  s.samples = 2;
  s.channels = 2;
  s.hidden = 4;
  nn::DiscriminatorNet<float> want(s);
  Rng rng(42);
  want.init_default(rng);
  for (int c = 0; c < 2; ++c) {
    want.batchnorm().running_mean()[c] = 0.25f + static_cast<float>(c);
    want.batchnorm().running_var()[c] = 1.5f + static_cast<float>(c);
  }
  want.batchnorm().num_batches_tracked() = 7;
  const auto loaded = load_weights(path);
  EXPECT_TRUE(loaded.shape() == s);
  for (int i = 0; i < 8; ++i) EXPECT_EQ(loaded.parameters()[i]->value, want.parameters()[i]->value);
  EXPECT_EQ(loaded.batchnorm().num_batches_tracked(), 7);
  EXPECT_EQ(encode_weights(want), old_bytes);
  EXPECT_EQ(load_any_weights(path)->architecture(), DiscriminatorArchitecture::cnn);
}

// Set-network optimiser state round-trips (header N, C, H, steps); training continues identically.
TEST(OptimizerStateTest, SetNetworkRoundTripContinuesIdentically) {
  Rng data(4);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(100, 9, 11, data, x, y);
  TrainerOptions opt;
  opt.shuffle_robots = true;
  Discriminator a(nn::SetDiscriminatorShape{}, opt, 2);
  a.train_epoch(x, y);
  const std::string w = encode_weights(a.model()), m = encode_optimizer_state(a.optimizer(), a.model());
  Discriminator b(decode_any_weights(w, "w"), opt, 2);
  decode_optimizer_state(b.optimizer(), b.model(), m, "m");
  b.rng() = a.rng();
  a.train_epoch(x, y);
  b.train_epoch(x, y);
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(a.set_network().parameters()[i]->value, b.set_network().parameters()[i]->value);
  Discriminator c(nn::DiscriminatorShape{}, opt, 2);
  EXPECT_NE(error_of([&] { decode_optimizer_state(c.optimizer(), c.model(), m, "m"); }).find("does not match"),
            std::string::npos);
}

}  // namespace
}  // namespace privflock
