#include "worker/neighbour_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace privflock {

namespace {

// Relative margin on cell widths: far above the rounding of a cell index
// ((x - lo) * cells / extent, a few ulps of the cell count) and of a distance.
constexpr double kWidthMargin = 1e-9;
// Cells at most this narrow, so that no squared distance of points in cells
// two apart can underflow to zero.
constexpr double kMinCellM = 1e-100;
constexpr int kMaxCellsPerAxis = 1 << 12;

}  // namespace

bool NeighbourGrid::build(std::span<const Vec3> p, double min_cell_m, int max_cells, std::span<const int> members) {
  const std::size_t count = members.empty() ? p.size() : members.size();
  auto member = [&](std::size_t k) { return members.empty() ? static_cast<int>(k) : members[k]; };
  member_cells_.clear();
  member_cell_index_.clear();
  items_.clear();
  n_ = {1, 1, 1};
  start_.assign(2, 0);
  min_width_ = std::numeric_limits<double>::infinity();
  if (count == 0) return true;
  std::array<double, 3>& hi = hi_;
  for (std::size_t k = 0; k < count; ++k) {
    const Vec3& q = p[static_cast<std::size_t>(member(k))];
    if (!is_finite(q)) return false;
    const std::array<double, 3> c{q.x, q.y, q.z};
    for (int a = 0; a < 3; ++a) {
      if (k == 0 || c[a] < lo_[a]) lo_[a] = c[a];
      if (k == 0 || c[a] > hi[a]) hi[a] = c[a];
    }
  }
  std::array<double, 3> extent{};
  double max_extent = 0;
  for (int a = 0; a < 3; ++a) {
    extent[a] = hi[a] - lo_[a];
    max_extent = std::max(max_extent, extent[a]);
  }
  if (!std::isfinite(max_extent)) {  // coordinates near the double range: no grid
    member_cells_.clear();
    return false;
  }
  const int cap = std::max(max_cells, 1);
  double h = std::max(min_cell_m * (1.0 + kWidthMargin), kMinCellM);
  h = std::max(h, max_extent / static_cast<double>(std::min(cap, kMaxCellsPerAxis)));
  for (;;) {
    double total = 1;
    for (int a = 0; a < 3; ++a) {
      const double cells = std::floor(extent[a] / h);
      n_[a] = cells < 1.0 ? 1 : static_cast<int>(std::min(cells, static_cast<double>(kMaxCellsPerAxis)));
      total *= n_[a];
    }
    if (total <= cap) break;
    h *= 2.0;
  }
  for (int a = 0; a < 3; ++a) {
    inv_width_[a] = n_[a] > 1 ? static_cast<double>(n_[a]) / extent[a] : 0.0;
    if (n_[a] > 1) min_width_ = std::min(min_width_, extent[a] / static_cast<double>(n_[a]) * (1.0 - kWidthMargin));
  }
  const std::size_t cells = static_cast<std::size_t>(n_[0]) * static_cast<std::size_t>(n_[1]) *
                            static_cast<std::size_t>(n_[2]);
  start_.assign(cells + 1, 0);
  member_cells_.resize(count);
  member_cell_index_.resize(count);
  for (std::size_t k = 0; k < count; ++k) {
    const Cell c = cell_of(p[static_cast<std::size_t>(member(k))]);
    member_cells_[k] = c;
    const int idx = cell_index(c.x, c.y, c.z);
    member_cell_index_[k] = idx;
    ++start_[static_cast<std::size_t>(idx) + 1];
  }
  for (std::size_t c = 0; c < cells; ++c) start_[c + 1] += start_[c];
  // Counting sort, stable: members stay in increasing order within a cell.
  items_.resize(count);
  next_.assign(start_.begin(), start_.end() - 1);
  for (std::size_t k = 0; k < count; ++k) {
    const auto idx = static_cast<std::size_t>(member_cell_index_[k]);
    items_[static_cast<std::size_t>(next_[idx]++)] = member(k);
  }
  return true;
}

NeighbourGrid::Cell NeighbourGrid::cell_of(const Vec3& q) const {
  const std::array<double, 3> c{q.x, q.y, q.z};
  std::array<int, 3> out{};
  for (int a = 0; a < 3; ++a) {
    if (n_[a] == 1) continue;
    const double t = std::floor((c[a] - lo_[a]) * inv_width_[a]);
    out[a] = !(t > 0.0) ? 0 : t >= static_cast<double>(n_[a] - 1) ? n_[a] - 1 : static_cast<int>(t);
  }
  return {out[0], out[1], out[2]};
}

double NeighbourGrid::ring_gap2(const Vec3& q, int k) const {
  const std::array<double, 3> c{q.x, q.y, q.z};
  double out2 = 0.0;
  for (int a = 0; a < 3; ++a) {
    const double out = std::max({0.0, lo_[a] - c[a], c[a] - hi_[a]});
    out2 += out * out;
  }
  const double gap = ring_gap(k);
  return (out2 + gap * gap) * (1.0 - kWidthMargin);
}

int NeighbourGrid::last_ring(Cell c) const {
  const int x = std::max(c.x, n_[0] - 1 - c.x);
  const int y = std::max(c.y, n_[1] - 1 - c.y);
  const int z = std::max(c.z, n_[2] - 1 - c.z);
  return std::max({x, y, z});
}

long NeighbourGrid::block_pairs() const {
  long total = 0;
  for (const Cell& c : member_cells_) {
    const int z0 = std::max(c.z - 1, 0), z1 = std::min(c.z + 1, n_[2] - 1);
    const int y0 = std::max(c.y - 1, 0), y1 = std::min(c.y + 1, n_[1] - 1);
    const int x0 = std::max(c.x - 1, 0), x1 = std::min(c.x + 1, n_[0] - 1);
    for (int z = z0; z <= z1; ++z)
      for (int y = y0; y <= y1; ++y)
        total += start_[static_cast<std::size_t>(cell_index(x1, y, z)) + 1] -
                 start_[static_cast<std::size_t>(cell_index(x0, y, z))];
  }
  return total;
}

}  // namespace privflock
