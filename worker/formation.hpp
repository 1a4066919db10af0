// The initial formation (docs/design.md "Flight model") and the leader choice.
#pragma once

#include <vector>

#include "worker/vec3.hpp"

namespace privflock {

// The reference's diamond: a k x k square grid of spacing_m (k = ceil(sqrt n))
// turned 45 degrees, so that one diagonal lies along +x, the direction of
// travel. Grid point (a, b) sits at x = (a + b) spacing_m / sqrt 2,
// y = (b - a) spacing_m / sqrt 2. Robots take the grid points in the
// reference's order: by diagonal offset |a - b| = 0, 1, ..., each offset's
// b > a points (left of the axis, +y) first, then its a > b points, each by
// increasing a + b; for n = 9 that is the reference's layout exactly (0, 1, 2
// along the axis from the rear tip, 3-4 left, 5-6 right, 7 the left corner,
// 8 the right). For n < k² the outermost offsets are left out. The bounding
// box is centred at the origin; z = 0. n < 2 or spacing_m <= 0 gives an
// empty vector.
std::vector<Vec3> diamond_formation(int n, double spacing_m);

// The reference's leader choice: target = centre + r * t, where the centre and
// r = max(width, height) / 2 come from the formation's x-y bounding box and
// t = (leader_x, leader_y) shrunk onto the unit disc when |t| > 1. Returns the
// index of the robot nearest (x-y distance) to the target; ties go to the lowest
// index. -1 for an empty formation.
int choose_leader(const std::vector<Vec3>& formation, double leader_x, double leader_y);

}  // namespace privflock
