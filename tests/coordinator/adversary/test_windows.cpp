// Observation windows and the training set: slicing, centring, the K most
// recent qualifying flights, round trips.
#include <gtest/gtest.h>

#include <cstring>

#include "coordinator/adversary/trainer.hpp"
#include "coordinator/adversary/windows.hpp"
#include "coordinator/files/byte_io.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace privflock {
namespace {

using test::fake_flight;
using test::error_of;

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

// The label histogram has N entries counting the archive's windows per leader, evicted flights excluded.
TEST(TrainingSetTest, LabelCountsFollowTheArchive) {
  TrainingSet s(4, 11, 2, 500.0);
  EXPECT_EQ(s.label_counts(), (std::vector<int>{0, 0, 0, 0}));
  s.add_flight(fake_flight(4, 22, 0), 1.0);  // 2 windows of leader 0, evicted below
  s.add_flight(fake_flight(4, 33, 3), 1.0);  // 3 windows of leader 3
  EXPECT_EQ(s.label_counts(), (std::vector<int>{2, 0, 0, 3}));
  s.add_flight(fake_flight(4, 11, 1), 1.0);  // 1 window of leader 1; the leader-0 flight drops out
  EXPECT_EQ(s.label_counts(), (std::vector<int>{0, 1, 0, 3}));
  EXPECT_EQ(TrainingSet::decode(s.encode(), "<memory>").label_counts(), s.label_counts());
}

}  // namespace
}  // namespace privflock
