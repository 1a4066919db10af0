// Initial lattice and leader choice (worker/formation.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "worker/formation.hpp"

namespace privflock {
namespace {

double min_pair_distance(const std::vector<Vec3>& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t a = 0; a < p.size(); ++a)
    for (std::size_t b = a + 1; b < p.size(); ++b) best = std::min(best, norm(p[a] - p[b]));
  return best;
}

// Any N >= 2 gives N points, spacing apart, bounding box centred at the origin.
TEST(Formation, LatticeShape) {
  for (int n : {2, 3, 9, 10, 25, 50, 100}) {
    const std::vector<Vec3> p = lattice_formation(n, 4.0);
    ASSERT_EQ(static_cast<int>(p.size()), n);
    EXPECT_NEAR(min_pair_distance(p), 4.0, 1e-12) << n;
    double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
    for (const Vec3& q : p) {
      lo_x = std::min(lo_x, q.x), hi_x = std::max(hi_x, q.x);
      lo_y = std::min(lo_y, q.y), hi_y = std::max(hi_y, q.y);
      EXPECT_EQ(q.z, 0.0);
    }
    EXPECT_NEAR(lo_x + hi_x, 0.0, 1e-12) << n;
    EXPECT_NEAR(lo_y + hi_y, 0.0, 1e-12) << n;
  }
  EXPECT_TRUE(lattice_formation(1, 4.0).empty());
  EXPECT_TRUE(lattice_formation(9, 0.0).empty());
}

// N = 9 is a 3 x 3 grid; N = 10 is 4 + 4 + a centred row of 2.
TEST(Formation, GridLayout) {
  const std::vector<Vec3> nine = lattice_formation(9, 4.0);
  EXPECT_EQ(nine[0], (Vec3{-4, -4, 0}));
  EXPECT_EQ(nine[4], (Vec3{0, 0, 0}));
  EXPECT_EQ(nine[8], (Vec3{4, 4, 0}));
  const std::vector<Vec3> ten = lattice_formation(10, 2.0);
  EXPECT_EQ(ten[0], (Vec3{-3, -2, 0}));
  EXPECT_EQ(ten[8], (Vec3{-1, 2, 0}));
  EXPECT_EQ(ten[9], (Vec3{1, 2, 0}));
}

// Leader choice: (0,0) is the centre; on a 3 x 3 grid (±1,±1) are the corners and
// (1,0) the middle of an edge.
TEST(Formation, LeaderChoice) {
  const std::vector<Vec3> nine = lattice_formation(9, 4.0);
  EXPECT_EQ(choose_leader(nine, 0, 0), 4);
  EXPECT_EQ(choose_leader(nine, 1, 1), 8);
  EXPECT_EQ(choose_leader(nine, -1, -1), 0);
  EXPECT_EQ(choose_leader(nine, 1, -1), 2);
  EXPECT_EQ(choose_leader(nine, -1, 1), 6);
  EXPECT_EQ(choose_leader(nine, 1, 0), 5);

  const std::vector<Vec3> two = lattice_formation(2, 4.0);
  EXPECT_EQ(choose_leader(two, 1, 0), 1);
  EXPECT_EQ(choose_leader(two, -1, 0), 0);
  EXPECT_EQ(choose_leader(two, 0, 0), 0);  // tie: lowest index

  const std::vector<Vec3> ten = lattice_formation(10, 4.0);
  EXPECT_EQ(choose_leader(ten, -1, -1), 0);
  EXPECT_EQ(choose_leader(ten, 1, -1), 3);

  const std::vector<Vec3> grid25 = lattice_formation(25, 4.0);
  EXPECT_EQ(choose_leader(grid25, 0, 0), 12);
  // (1,1) is shrunk onto the unit circle (r / sqrt 2 along each axis), so on a
  // 5 x 5 grid it lands nearer the inner diagonal robot than the corner.
  EXPECT_EQ(choose_leader(grid25, 1, 1), 18);
  EXPECT_EQ(choose_leader(grid25, -1, 1), 16);
  EXPECT_EQ(choose_leader(grid25, 1, 0), 14);  // edge midpoints are on the circle
  EXPECT_EQ(choose_leader(grid25, 0, -1), 2);
  EXPECT_EQ(choose_leader(grid25, 0.5, 0), 13);
  EXPECT_EQ(choose_leader({}, 0, 0), -1);
}

}  // namespace
}  // namespace privflock
