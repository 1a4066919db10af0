// The initial formation (docs/design.md "Flight model") and the leader choice.
#pragma once

#include <vector>

#include "worker/vec3.hpp"

namespace privflock {

// A near-square lattice of n >= 2 robots in the z = 0 plane: cols = ceil(sqrt n)
// columns along x, rows = ceil(n / cols) rows along y, spacing_m apart, filled
// row by row (robot index = row * cols + col); a short last row is centred on
// the column axis. The lattice's bounding box is centred at the origin.
// Returns n points (z = 0). n < 2 or spacing_m <= 0 gives an empty vector.
std::vector<Vec3> lattice_formation(int n, double spacing_m);

// The reference's leader choice: target = centre + r * t, where the centre and
// r = max(width, height) / 2 come from the formation's x-y bounding box and
// t = (leader_x, leader_y) shrunk onto the unit disc when |t| > 1. Returns the
// index of the robot nearest (x-y distance) to the target; ties go to the lowest
// index. -1 for an empty formation.
int choose_leader(const std::vector<Vec3>& formation, double leader_x, double leader_y);

}  // namespace privflock
