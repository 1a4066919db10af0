// Reynolds parameters for controller tests: the hand-tuned follower weights
// with the given cut-off and radii.
#pragma once

#include "worker/controllers.hpp"

namespace privflock {

inline ReynoldsParams test_reynolds_params(double cutoff, double ali_radius, double coh_radius) {
  ReynoldsParams p;
  p.sep_weight = 1.25;
  p.ali_weight = 1.0;
  p.coh_weight = 0.75;
  p.sep_cutoff_m = cutoff;
  p.ali_radius_m = ali_radius;
  p.coh_radius_m = coh_radius;
  return p;
}

}  // namespace privflock
