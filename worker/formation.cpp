#include "worker/formation.hpp"

#include <algorithm>
#include <cmath>

namespace privflock {

std::vector<Vec3> diamond_formation(int n, double spacing_m) {
  std::vector<Vec3> out;
  if (n < 2 || !(spacing_m > 0.0)) return out;
  int k = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(n))));
  while (k * k < n) ++k;  // guard against sqrt rounding
  while ((k - 1) * (k - 1) >= n) --k;
  const double h = spacing_m / std::sqrt(2.0);
  auto place = [&](int a, int b) { out.push_back({(a + b) * h, (b - a) * h, 0.0}); };
  for (int offset = 0; offset < k && static_cast<int>(out.size()) < n; ++offset) {
    for (int a = 0; a + offset < k && static_cast<int>(out.size()) < n; ++a) place(a, a + offset);
    if (offset == 0) continue;
    for (int b = 0; b + offset < k && static_cast<int>(out.size()) < n; ++b) place(b + offset, b);
  }
  double lo_x = out[0].x, hi_x = out[0].x, lo_y = out[0].y, hi_y = out[0].y;
  for (const Vec3& p : out) {
    lo_x = std::min(lo_x, p.x), hi_x = std::max(hi_x, p.x);
    lo_y = std::min(lo_y, p.y), hi_y = std::max(hi_y, p.y);
  }
  const double cx = lo_x + 0.5 * (hi_x - lo_x), cy = lo_y + 0.5 * (hi_y - lo_y);
  for (Vec3& p : out) {
    p.x -= cx;
    p.y -= cy;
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
