// Initial formation and leader choice (worker/formation.hpp).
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

void expect_near(const Vec3& a, const Vec3& b) {
  EXPECT_NEAR(a.x, b.x, 1e-12);
  EXPECT_NEAR(a.y, b.y, 1e-12);
  EXPECT_EQ(a.z, b.z);
}

// Any N >= 2 gives N points, spacing apart, bounding box centred at the origin.
TEST(Formation, DiamondShape) {
  for (int n : {2, 3, 9, 10, 25, 50, 100}) {
    const std::vector<Vec3> p = diamond_formation(n, 4.0);
    ASSERT_EQ(static_cast<int>(p.size()), n);
    // Two robots take the diagonal's first two points, sqrt 2 spacings apart.
    EXPECT_NEAR(min_pair_distance(p), n == 2 ? 4.0 * std::sqrt(2.0) : 4.0, 1e-12) << n;
    double lo_x = 1e9, hi_x = -1e9, lo_y = 1e9, hi_y = -1e9;
    for (const Vec3& q : p) {
      lo_x = std::min(lo_x, q.x), hi_x = std::max(hi_x, q.x);
      lo_y = std::min(lo_y, q.y), hi_y = std::max(hi_y, q.y);
      EXPECT_EQ(q.z, 0.0);
    }
    EXPECT_NEAR(lo_x + hi_x, 0.0, 1e-12) << n;
    EXPECT_NEAR(lo_y + hi_y, 0.0, 1e-12) << n;
  }
  EXPECT_TRUE(diamond_formation(1, 4.0).empty());
  EXPECT_TRUE(diamond_formation(9, 0.0).empty());
}

// N = 9 is the reference's layout (classes.py): with s = sqrt 2 d, robots 0, 1,
// 2 at x = 0, s, 2s on the axis; 3, 4 at (s/2, s/2), (3s/2, s/2); 5, 6 at
// (s/2, -s/2), (3s/2, -s/2); 7 at (s, s); 8 at (s, -s) — shifted by -s in x
// here to centre the box.
TEST(Formation, NineIsTheReferenceDiamond) {
  const double d = 4.0, s = std::sqrt(2.0) * d;
  const std::vector<Vec3> p = diamond_formation(9, d);
  const Vec3 want[9] = {{0, 0, 0},          {s, 0, 0},           {2 * s, 0, 0},
                        {s / 2, s / 2, 0},  {3 * s / 2, s / 2, 0}, {s / 2, -s / 2, 0},
                        {3 * s / 2, -s / 2, 0}, {s, s, 0},       {s, -s, 0}};
  for (int i = 0; i < 9; ++i) expect_near(p[static_cast<std::size_t>(i)], want[i] - Vec3{s, 0, 0});
}

// Leader choice, as the reference: the target is the box centre plus r (half
// the larger side) times (leader_x, leader_y), shrunk onto the unit disc.
TEST(Formation, LeaderChoice) {
  const std::vector<Vec3> nine = diamond_formation(9, 4.0);
  EXPECT_EQ(choose_leader(nine, 0, 0), 1);    // the centre
  EXPECT_EQ(choose_leader(nine, 1, 0), 2);    // the front tip (x: direction of travel)
  EXPECT_EQ(choose_leader(nine, -1, 0), 0);   // the rear tip
  EXPECT_EQ(choose_leader(nine, 0, 1), 7);    // the left corner
  EXPECT_EQ(choose_leader(nine, 0, -1), 8);   // the right corner
  EXPECT_EQ(choose_leader(nine, 0.7, 0.7), 4);  // front left

  const std::vector<Vec3> two = diamond_formation(2, 4.0);
  EXPECT_EQ(choose_leader(two, 1, 0), 1);
  EXPECT_EQ(choose_leader(two, -1, 0), 0);
  EXPECT_EQ(choose_leader(two, 0, 0), 0);  // tie: lowest index
  EXPECT_EQ(choose_leader({}, 0, 0), -1);
}

}  // namespace
}  // namespace privflock
