// Discriminator data: window slicing, the training set, weights and optimiser
// files, .npy — round trips and clear errors for bad files.
#include <gtest/gtest.h>

#include <cstring>

#include "coordinator/files/npy.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/weights_file.hpp"
#include "coordinator/adversary/windows.hpp"
#include "disc_test_util.hpp"

namespace privflock {
namespace {

FlightResult fake_flight(int robots, int samples, int leader, float base = 0) {
  FlightResult f;
  f.robots = robots;
  f.observation_samples = samples;
  f.leader_id = leader;
  f.observations.resize(static_cast<std::size_t>(samples) * robots * 3);
  for (int t = 0; t < samples; ++t)
    for (int r = 0; r < robots; ++r)
      for (int a = 0; a < 3; ++a) f.observations[(t * robots + r) * 3 + a] = base + t * 10.f + r + a * 0.25f;
  return f;
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "(no FileFormatError)";
}

// Windows are disjoint blocks [k·C, k·C + C), centred on the first sample's mean position; leftovers dropped.
TEST(WindowsTest, DisjointBlocksCentredOnFirstSample) {
  const auto f = fake_flight(3, 25, 2);
  const auto w = make_windows(f, 11);
  ASSERT_EQ(w.count(), 2);  // 25 samples → 2 windows, 3 left over
  EXPECT_EQ(w.labels, (std::vector<std::int32_t>{2, 2}));
  // Window 1 starts at sample 11; the mean over robots of sample 11 is (111, 111.25, 111.5) − … per axis.
  const float* w1 = w.data.data() + w.window_size();
  for (int a = 0; a < 3; ++a) {
    double mean = 0;
    for (int r = 0; r < 3; ++r) mean += w1[r * 3 + a] / 3.0;
    EXPECT_NEAR(mean, 0.0, 1e-6);
  }
  // Sample 11 + 4 of robot 2, x: (15·10 + 2) − (11·10 + 1) = 41.
  EXPECT_FLOAT_EQ(w1[(4 * 3 + 2) * 3 + 0], 41.f);
  FlightResult failed = f;
  failed.status = FlightStatus::error;
  EXPECT_EQ(make_windows(failed, 11).count(), 0);
  EXPECT_EQ(make_windows(fake_flight(3, 10, 0), 11).count(), 0);
  FlightResult bad = f;
  bad.observations.pop_back();
  EXPECT_THROW(make_windows(bad, 11), std::invalid_argument);
}

// The training set keeps only qualifying flights (F ≤ threshold), the K most recent, and round-trips.
TEST(TrainingSetTest, KeepsRecentQualifyingFlightsAndRoundTrips) {
  TrainingSet s(3, 11, 2, 500.0);
  EXPECT_TRUE(s.add_flight(fake_flight(3, 22, 0, 0), 10.0));
  EXPECT_FALSE(s.add_flight(fake_flight(3, 22, 1, 0), 501.0));
  EXPECT_FALSE(s.add_flight(fake_flight(3, 22, 1, 0), std::nan("")));
  EXPECT_TRUE(s.add_flight(fake_flight(3, 33, 1, 0), 500.0));
  EXPECT_TRUE(s.add_flight(fake_flight(3, 11, 2, 0), -3.0));
  EXPECT_EQ(s.flight_count(), 2);
  EXPECT_EQ(s.window_count(), 4);
  EXPECT_EQ(std::vector<std::int32_t>(s.labels().begin(), s.labels().end()),
            (std::vector<std::int32_t>{1, 1, 1, 2}));
  const auto back = TrainingSet::decode(s.encode(), "<memory>");
  EXPECT_TRUE(back == s);
  EXPECT_THROW(s.add_flight(fake_flight(4, 11, 0), 0.0), std::invalid_argument);
  std::string bytes = s.encode();
  bytes[bytes.size() / 2] ^= 0x40;
  EXPECT_NE(error_of([&] { TrainingSet::decode(bytes, "set.bin"); }).find("CRC"), std::string::npos);
}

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

// .npy: float32 [S,C,N,3] and int32 [S] round-trip; NumPy header rules (64-byte alignment, v1.0).
TEST(NpyTest, RoundTrip) {
  test::TempDir dir("npy_roundtrip");
  std::vector<float> x(2 * 11 * 9 * 3);
  for (std::size_t i = 0; i < x.size(); ++i) x[i] = static_cast<float>(i) * 0.1f - 3.f;
  write_npy(dir.file("x.npy"), {2, 11, 9, 3}, x);
  const auto bx = read_npy_f32(dir.file("x.npy"));
  EXPECT_EQ(bx.shape, (std::vector<std::int64_t>{2, 11, 9, 3}));
  EXPECT_EQ(bx.data, x);
  const std::vector<std::int32_t> y{3, 1, 8};
  write_npy(dir.file("y.npy"), {3}, y);
  const auto by = read_npy_i32(dir.file("y.npy"));
  EXPECT_EQ(by.shape, (std::vector<std::int64_t>{3}));
  EXPECT_EQ(by.data, y);
  const std::string bytes = encode_npy({3}, y);
  EXPECT_EQ((bytes.size() - 12) % 64, 0u);
  EXPECT_EQ(bytes[6], '\x01');
  EXPECT_NE(bytes.find("'shape': (3,)"), std::string::npos);
}

std::string npy_with_header(const std::string& dict, std::size_t payload) {
  std::string h = dict;
  while ((10 + h.size() + 1) % 64) h += ' ';
  h += '\n';
  std::string out("\x93NUMPY\x01\x00", 8);
  out += static_cast<char>(h.size() & 0xFF);
  out += static_cast<char>(h.size() >> 8);
  return out + h + std::string(payload, '\0');
}

// .npy errors: fortran_order, wrong dtype, truncated payload, bad magic — each a clear FileFormatError.
TEST(NpyTest, RejectsUnsupportedFiles) {
  const auto fortran = npy_with_header("{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", 16);
  EXPECT_NE(error_of([&] { decode_npy_f32(fortran, "a.npy"); }).find("fortran_order"), std::string::npos);
  const auto f8 = npy_with_header("{'descr': '<f8', 'fortran_order': False, 'shape': (2,), }", 16);
  const auto msg = error_of([&] { decode_npy_f32(f8, "a.npy"); });
  EXPECT_NE(msg.find("dtype '<f8', expected '<f4'"), std::string::npos) << msg;
  const auto i8 = npy_with_header("{'descr': '<i8', 'fortran_order': False, 'shape': (2,), }", 16);
  EXPECT_NE(error_of([&] { decode_npy_i32(i8, "y.npy"); }).find("astype(np.int32)"), std::string::npos);
  const auto shortp = npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", 20);
  EXPECT_NE(error_of([&] { decode_npy_f32(shortp, "a.npy"); }).find("truncated"), std::string::npos);
  EXPECT_NE(error_of([&] { decode_npy_f32("hello", "a.npy"); }).find("not a .npy"), std::string::npos);
  const auto ok = npy_with_header("{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", 24);
  EXPECT_EQ(decode_npy_f32(ok, "a.npy").data.size(), 6u);
}

}  // namespace
}  // namespace privflock
