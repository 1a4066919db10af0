// The leader's reference trajectories (docs/design.md "Flight model") and the
// look-ahead tracker the leader controller follows them with.
//
// Trajectories live in a frame anchored at the leader's position when
// flocking starts (the reference shifts its way-points by that position), so
// they start at the anchor and run along +x at the anchor's altitude:
//   line:    y = 0
//   sine:    y = A sin(x / R)             (A = 5 m, R = 10 m by default)
//   chevron: zig-zag through (0,0), (P/4,-W), (3P/4,W), (P,0), ... repeating
//            with period P = 60 m and half-width W = 5 m.
#pragma once

#include "common/config.hpp"
#include "worker/vec3.hpp"

namespace privflock {

// y of the reference curve at x, both relative to the anchor (metres).
double reference_y(TrajectoryKind kind, const TrajectoryShape& shape, double x_m);

// The k-th way-point of the chevron (k >= 0), relative to the anchor, z = 0.
Vec3 chevron_vertex(const TrajectoryShape& shape, long k);

// Follows a trajectory the way the reference's leader controller does: the
// trajectory is a sequence of straight segments (line and sine: one segment
// along +x, never ending; chevron: its zig-zag legs). Each tick projects the
// leader onto the current segment (distance d along it), moves to the next
// segment when d + lookahead passes the segment's end, and aims at the point
// lookahead metres further along the segment (for the sine, lifted onto the
// curve: y += A sin((d + lookahead) / R)).
//
// Tracking error, as in the reference: line and chevron, the distance (3-D)
// from the leader to the current segment's line; sine, |y - A sin(x / R)| in
// the anchored frame (the z offset does not count).
//
// Not thread-safe; one per leader per flight.
class LeaderTracker {
 public:
  LeaderTracker(TrajectoryKind kind, const TrajectoryShape& shape);

  // Anchors the trajectory at p_W (the leader's position when flocking starts)
  // and rewinds to the first segment.
  void anchor(const Vec3& p_W);
  const Vec3& origin() const { return origin_; }
  long segment() const { return segment_; }

  struct Tick {
    Vec3 target_W;            // look-ahead point to steer towards (world frame)
    double tracking_error_m;  // error before any segment change this tick
  };
  // One controller tick at leader position p_W: may advance the segment.
  Tick tick(const Vec3& p_W);

  // The tracking error at p_W against the current segment, without advancing.
  double tracking_error(const Vec3& p_W) const;

 private:
  void load_segment();

  TrajectoryKind kind_;
  TrajectoryShape shape_;
  Vec3 origin_;
  long segment_ = 0;
  Vec3 start_;           // current segment start, anchored frame
  Vec3 unit_;            // its unit direction
  double length_m_ = 0;  // its length (infinite for line / sine)
};

}  // namespace privflock
