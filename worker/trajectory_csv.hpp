// The trajectory CSV of a full-rate flight trace, as the run's champions/*.csv
// and `flock-sim --csv` write it: a header line
//   t,robot,x,y,z,vx,vy,vz,is_leader,crashed,tracking_error
// then one row per robot per sample (time in s, positions in m, velocities in
// m/s, is_leader and crashed 0/1, the leader's tracking error in m), ordered by time then
// robot. Values are printed with 9 significant digits, t with 3 decimals.
#pragma once

#include <string>

#include "worker/simulator.hpp"

namespace privflock {

std::string trajectory_csv(const FlightTrace& trace);

}  // namespace privflock
