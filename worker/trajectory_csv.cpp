#include "worker/trajectory_csv.hpp"

#include <cstdio>

namespace privflock {

std::string trajectory_csv(const FlightTrace& trace) {
  std::string csv = "t,robot,x,y,z,vx,vy,vz,is_leader,crashed,tracking_error\n";
  csv.reserve(csv.size() + trace.samples.size() * 120);
  char row[320];
  for (const TraceSample& s : trace.samples) {
    std::snprintf(row, sizeof row, "%.3f,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%d,%.9g\n", s.t_s, s.robot, s.p_W.x,
                  s.p_W.y, s.p_W.z, s.v_W.x, s.v_W.y, s.v_W.z, s.is_leader ? 1 : 0, s.crashed ? 1 : 0,
                  s.tracking_error_m);
    csv += row;
  }
  return csv;
}

}  // namespace privflock
