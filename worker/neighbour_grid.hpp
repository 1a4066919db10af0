// A uniform cell list over robot positions (docs/design.md "Flight model",
// neighbourhoods): the worker's neighbourhood loops (controllers, metrics, the
// physics world's contact bound) visit the robots in nearby cells instead of
// every robot. Rebuilt from the positions at every use; no allocation once the
// buffers have grown to the flock.
//
// Guarantees, with w_a = the cell width on axis a (extent_a / cells_a):
//   - build(p, r, ...): on every axis with more than one cell, w_a >= r (with
//     a relative margin of 1e-9 for rounding). Two points whose cells differ by
//     2 or more on some axis are more than r apart, so every pair within r lies
//     in each other's 3x3x3 block of cells, and a distance test that passes for
//     d <= r (or d < r) never fails to see a pair the all-pairs loop sees.
//   - members in cells at Chebyshev ring distance > k from q's cell are farther
//     than ring_gap(k) from q (q may lie outside the grid: its cell is clamped).
// Members are kept in increasing index order within each cell; callers that
// sum over neighbours sort the candidates by index and accumulate in that
// order, so sums equal the all-pairs loop's bit for bit.
#pragma once

#include <algorithm>
#include <array>
#include <cstddef>
#include <span>
#include <vector>

#include "worker/vec3.hpp"

namespace privflock {

// How the neighbourhood loops search: `automatic` uses the grid where it prunes
// (large flocks) and the all-pairs loop otherwise; `all_pairs` is the O(N²)
// reference; `grid` always uses the grid (tests). All three give identical results.
enum class NeighbourSearch { automatic, all_pairs, grid };

class NeighbourGrid {
 public:
  struct Cell {
    int x = 0, y = 0, z = 0;
  };

  // Bins p[members[k]] (all of p when `members` is empty; members ascending)
  // into cells at least min_cell_m wide on every axis with more than one cell,
  // at most max_cells cells in all (cells grow to fit). false, and an empty
  // grid, when a position is not finite.
  bool build(std::span<const Vec3> p, double min_cell_m, int max_cells, std::span<const int> members = {});

  // The cell of q, clamped to the grid.
  Cell cell_of(const Vec3& q) const;
  // The cell member k (k-th member given to build) lies in.
  Cell member_cell(int k) const { return member_cells_[static_cast<std::size_t>(k)]; }
  // Calls f(j) for every member j in the cells within one cell of c on every
  // axis (the 3x3x3 block), cell rows in order, indices ascending within a cell.
  template <class F>
  void for_block(Cell c, F&& f) const {
    for_ring_range(c, 1, true, f);
  }
  // Calls f(j) for every member j in the cells at Chebyshev distance exactly k from c.
  template <class F>
  void for_ring(Cell c, int k, F&& f) const {
    for_ring_range(c, k, false, f);
  }
  // The largest ring around c that still holds cells.
  int last_ring(Cell c) const;
  // Members in rings beyond k are farther than this from any point whose
  // (clamped) cell is the ring's centre.
  double ring_gap(int k) const { return k == 0 ? 0.0 : static_cast<double>(k) * min_width_; }
  // A lower bound on the squared distance from q to any member in a ring
  // beyond k around cell_of(q): ring_gap(k)² plus q's squared distance to the
  // members' bounding box (for q outside it, on the differing axis the gap
  // adds to q's distance outside the box), less a rounding margin.
  double ring_gap2(const Vec3& q, int k) const;
  // Sum over members of the members in their 3x3x3 block (the grid's work for
  // a radius query from every member), for choosing it over the all-pairs loop.
  long block_pairs() const;
  int members() const { return static_cast<int>(member_cells_.size()); }

 private:
  int cell_index(int x, int y, int z) const { return (z * n_[1] + y) * n_[0] + x; }
  template <class F>
  void for_ring_range(Cell c, int k, bool filled, F& f) const {
    const int z0 = std::max(c.z - k, 0), z1 = std::min(c.z + k, n_[2] - 1);
    const int y0 = std::max(c.y - k, 0), y1 = std::min(c.y + k, n_[1] - 1);
    const int x0 = std::max(c.x - k, 0), x1 = std::min(c.x + k, n_[0] - 1);
    for (int z = z0; z <= z1; ++z) {
      for (int y = y0; y <= y1; ++y) {
        const bool shell = filled || z == c.z - k || z == c.z + k || y == c.y - k || y == c.y + k;
        if (shell) {
          row(cell_index(x0, y, z), cell_index(x1, y, z), f);
        } else {
          if (c.x - k >= 0) row(cell_index(c.x - k, y, z), cell_index(c.x - k, y, z), f);
          if (c.x + k < n_[0] && k > 0) row(cell_index(c.x + k, y, z), cell_index(c.x + k, y, z), f);
        }
      }
    }
  }
  template <class F>
  void row(int first_cell, int last_cell, F& f) const {
    const int end = start_[static_cast<std::size_t>(last_cell) + 1];
    for (int k = start_[static_cast<std::size_t>(first_cell)]; k < end; ++k) f(items_[static_cast<std::size_t>(k)]);
  }

  std::array<double, 3> lo_{}, hi_{};
  std::array<double, 3> inv_width_{};  // cells per metre (0 on a one-cell axis of zero extent)
  std::array<int, 3> n_{1, 1, 1};
  double min_width_ = 0;  // over axes with more than one cell, less a rounding margin; +inf when there is none
  std::vector<int> start_;  // per cell: first item; one past the last cell: the item count
  std::vector<int> items_;  // member indices by cell, ascending within a cell
  std::vector<Cell> member_cells_;
  std::vector<int> member_cell_index_;  // per member: its cell
  std::vector<int> next_;               // counting-sort scratch: per cell, the next free item
};

}  // namespace privflock
