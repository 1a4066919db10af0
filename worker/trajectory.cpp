#include "worker/trajectory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "common/det_math.hpp"

namespace privflock {

double reference_y(TrajectoryKind kind, const TrajectoryShape& shape, double x_m) {
  switch (kind) {
    case TrajectoryKind::line:
      return 0.0;
    case TrajectoryKind::sine:
      return shape.sine_amplitude_m * det::sin(x_m / shape.sine_period_ratio_m);
    case TrajectoryKind::chevron: {
      const double period = shape.chevron_period_m;
      const double w = shape.chevron_half_width_m;
      const double quarter = period / 4.0;
      const double u = x_m - period * std::floor(x_m / period);  // in [0, period)
      if (u <= quarter) return -w * (u / quarter);
      if (u <= 3.0 * quarter) return -w + 2.0 * w * ((u - quarter) / (2.0 * quarter));
      return w - w * ((u - 3.0 * quarter) / quarter);
    }
  }
  return 0.0;
}

Vec3 chevron_vertex(const TrajectoryShape& shape, long k) {
  if (k <= 0) return {};
  const long i = (k - 1) / 3;  // period index
  const long r = (k - 1) % 3;  // 0: trough, 1: crest, 2: back on the axis
  const double quarter = shape.chevron_period_m / 4.0;
  const double w = shape.chevron_half_width_m;
  const double base = static_cast<double>(4 * i);
  switch (r) {
    case 0:
      return {(base + 1.0) * quarter, -w, 0.0};
    case 1:
      return {(base + 3.0) * quarter, w, 0.0};
    default:
      return {(base + 4.0) * quarter, 0.0, 0.0};
  }
}

LeaderTracker::LeaderTracker(TrajectoryKind kind, const TrajectoryShape& shape)
    : kind_(kind), shape_(shape) {
  load_segment();
}

void LeaderTracker::anchor(const Vec3& p_W) {
  origin_ = p_W;
  segment_ = 0;
  load_segment();
}

void LeaderTracker::load_segment() {
  if (kind_ == TrajectoryKind::chevron) {
    start_ = chevron_vertex(shape_, segment_);
    const Vec3 end = chevron_vertex(shape_, segment_ + 1);
    length_m_ = norm(end - start_);
    unit_ = normalized(end - start_);
  } else {
    start_ = {};
    unit_ = {1.0, 0.0, 0.0};
    length_m_ = std::numeric_limits<double>::infinity();
  }
}

double LeaderTracker::tracking_error(const Vec3& p_W) const {
  const Vec3 rel = p_W - origin_;
  if (kind_ == TrajectoryKind::sine) {
    return std::fabs(rel.y - reference_y(kind_, shape_, rel.x));
  }
  const Vec3 from_start = rel - start_;
  const double along = dot(from_start, unit_);
  return std::sqrt(std::max(0.0, norm2(from_start) - along * along));
}

LeaderTracker::Tick LeaderTracker::tick(const Vec3& p_W) {
  const double error = tracking_error(p_W);
  const Vec3 rel = p_W - origin_;
  const double lookahead = shape_.lookahead_m;
  double along = dot(rel - start_, unit_);
  if (along + lookahead > length_m_) {
    ++segment_;
    load_segment();
    along = dot(rel - start_, unit_);
  }
  Vec3 target = start_ + unit_ * (along + lookahead);
  if (kind_ == TrajectoryKind::sine) {
    target.y +=
        shape_.sine_amplitude_m * det::sin((along + lookahead) / shape_.sine_period_ratio_m);
  }
  return {origin_ + target, error};
}

}  // namespace privflock
