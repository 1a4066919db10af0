// Flocking controllers (paper eqs. 6-9), as pure functions on the positions and
// velocities the robots observe. Semantics follow the reference implementation:
//
//   separation_i = s * unit( mean_{j : 0 < d_ij < cut-off} (p_i - p_j) / d_ij ),  0 if none
//   alignment_i  = ( sum_{j : d_ij <= r_a} v_j + v_i ) / (n_a + 1)
//                  where the sum and n_a include robot i itself (d_ii = 0), so
//                  i's own velocity counts twice, exactly as the reference does
//   cohesion_i   = s * unit( mean_{j : d_ij <= r_c} p_j - p_i )  (i included; 0 if alone)
//   follower:  v_cmd = w_s sep + w_a ali + w_c coh
//   leader:    v_cmd = omega * unit(target - p) + w_s sep + w_a ali + w_c coh
//              with the leader's own weights and radii (a zero weight skips its term)
//
// where s = pos2v_scale (0.5 in the reference) and unit(0) = 0. Distances are
// Euclidean in 3-D, compared squared against the squared cut-off / radii (equal
// to the reference's comparisons except within an ulp of the boundary). Neighbour sums run in
// increasing robot index, so results are deterministic and the batch and single-robot functions
// agree bit for bit.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "common/chromosome.hpp"
#include "worker/neighbour_grid.hpp"
#include "worker/vec3.hpp"

namespace privflock {

// The reference's scale from a unit position term to a velocity (m/s).
inline constexpr double kPos2VelocityScale = 0.5;

// One robot class's Reynolds parameters.
struct ReynoldsParams {
  double sep_weight = 0;
  double ali_weight = 0;
  double coh_weight = 0;
  double sep_cutoff_m = 0;  // separation acts on neighbours closer than this
  double ali_radius_m = 0;  // alignment neighbourhood (inclusive)
  double coh_radius_m = 0;  // cohesion neighbourhood (inclusive)
  double pos2v_scale = kPos2VelocityScale;
};

ReynoldsParams follower_params(const Genes& g);
ReynoldsParams leader_params(const Genes& g);

// The three terms for robot i (m/s). p and v have one entry per robot.
Vec3 separation_term(std::span<const Vec3> p, int i, const ReynoldsParams& prm);
Vec3 alignment_term(std::span<const Vec3> p, std::span<const Vec3> v, int i,
                    const ReynoldsParams& prm);
Vec3 cohesion_term(std::span<const Vec3> p, int i, const ReynoldsParams& prm);

// A follower's commanded velocity (before speed clamping).
Vec3 follower_command(std::span<const Vec3> p, std::span<const Vec3> v, int i,
                      const ReynoldsParams& prm);
// The leader's commanded velocity towards look-ahead point target_W.
Vec3 leader_command(std::span<const Vec3> p, std::span<const Vec3> v, int leader,
                    const ReynoldsParams& prm, const Vec3& target_W, double omega);

// All robots' commands, equal bit for bit to calling follower_command /
// leader_command per robot; no allocation after the first call for a given N.
// The all-pairs path makes one pass over the robot pairs (N (N - 1) / 2
// distances). The grid path (NeighbourSearch::grid, and automatic for large
// flocks where it prunes) visits each robot's 3x3x3 block of cells of width
// >= the largest radius it still has to test, in increasing robot index; an
// alignment or cohesion radius that covers the flock's bounding box covers
// every pair, so that term is the flock-wide sum in index order, computed once.
class FlockController {
 public:
  FlockController(const ReynoldsParams& follower, const ReynoldsParams& leader, double omega,
                  NeighbourSearch search = NeighbourSearch::automatic);

  // cmd[i] = commanded velocity of robot i; leader < 0 means no leader.
  void commands(std::span<const Vec3> p, std::span<const Vec3> v, int leader,
                const Vec3& leader_target_W, std::span<Vec3> cmd);

 private:
  void commands_all_pairs(std::span<const Vec3> p, std::span<const Vec3> v, int leader, const Vec3& leader_target_W,
                          std::span<Vec3> cmd);
  // false: the grid would not prune (automatic only) or a position is not finite.
  bool commands_grid(std::span<const Vec3> p, std::span<const Vec3> v, int leader, const Vec3& leader_target_W,
                     std::span<Vec3> cmd);
  // A class's squared cut-off and radii; *_all: that term covers every pair.
  struct Terms {
    double sep2, ali2, coh2;
    bool ali_all, coh_all;
  };
  static Terms terms_of(const ReynoldsParams& prm);
  template <bool kMayCover, class Partners>
  void pair_pass(std::span<const Vec3> p, std::span<const Vec3> v, int leader, const Terms& follower,
                 const Terms& lead, Partners&& partners);
  Vec3 finish(int i, int leader, const Vec3& leader_target_W, std::span<const Vec3> p, std::span<const Vec3> v,
              const Vec3& sep, int sep_n, const Vec3& ali, int ali_n, const Vec3& coh, int coh_n) const;

  struct Accum {
    Vec3 sep;
    int sep_n = 0;
    Vec3 ali;
    int ali_n = 0;
    Vec3 coh;
    int coh_n = 0;
  };
  ReynoldsParams follower_;
  ReynoldsParams leader_;
  double omega_;
  NeighbourSearch search_;
  std::vector<Accum> acc_;
  NeighbourGrid grid_;
  std::vector<std::uint64_t> bits_;  // a bit per robot: block candidates
};

}  // namespace privflock
