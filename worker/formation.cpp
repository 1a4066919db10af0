#include "worker/formation.hpp"

#include <algorithm>
#include <cmath>

namespace privflock {

std::vector<Vec3> lattice_formation(int n, double spacing_m) {
  std::vector<Vec3> out;
  if (n < 2 || !(spacing_m > 0.0)) return out;
  int cols = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  while (cols * cols < n) ++cols;  // guard against sqrt rounding
  while ((cols - 1) * (cols - 1) >= n) --cols;
  const int rows = (n + cols - 1) / cols;
  out.reserve(static_cast<std::size_t>(n));
  const double half_width = 0.5 * (cols - 1) * spacing_m;
  const double half_height = 0.5 * (rows - 1) * spacing_m;
  for (int i = 0; i < n; ++i) {
    const int row = i / cols;
    const int col = i % cols;
    const int in_row = std::min(cols, n - row * cols);
    const double row_offset = 0.5 * (cols - in_row) * spacing_m;  // centres a short row
    out.push_back({col * spacing_m + row_offset - half_width, row * spacing_m - half_height, 0.0});
  }
  return out;
}

int choose_leader(const std::vector<Vec3>& formation, double leader_x, double leader_y) {
  if (formation.empty()) return -1;
  double min_x = formation[0].x, max_x = formation[0].x;
  double min_y = formation[0].y, max_y = formation[0].y;
  for (const Vec3& p : formation) {
    min_x = std::min(min_x, p.x);
    max_x = std::max(max_x, p.x);
    min_y = std::min(min_y, p.y);
    max_y = std::max(max_y, p.y);
  }
  const double cx = min_x + 0.5 * (max_x - min_x);
  const double cy = min_y + 0.5 * (max_y - min_y);
  const double r = 0.5 * std::max(max_x - min_x, max_y - min_y);
  double tx = leader_x;
  double ty = leader_y;
  const double t_norm = std::sqrt(tx * tx + ty * ty);
  if (t_norm > 1.0) {
    tx /= t_norm;
    ty /= t_norm;
  }
  tx = cx + r * tx;
  ty = cy + r * ty;
  int best = 0;
  double best_d = INFINITY;
  for (int i = 0; i < static_cast<int>(formation.size()); ++i) {
    const double dx = formation[i].x - tx;
    const double dy = formation[i].y - ty;
    const double d = std::sqrt(dx * dx + dy * dy);
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}

}  // namespace privflock
