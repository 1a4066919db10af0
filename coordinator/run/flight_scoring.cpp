#include "coordinator/run/flight_scoring.hpp"

#include <cmath>

namespace privflock {

ScoredFlight score_flight(const FlightResult& r, Adversary& adversary, const ObjectiveConfig& objective) {
  ScoredFlight s;
  if (r.status != FlightStatus::ok) return s;
  const double f = flocking_loss(r.stats, objective);
  if (!std::isfinite(f)) return s;
  s.ok = true;
  s.flocking = f;
  s.adversary = adversary.judge(r, objective);
  s.genetic = genetic_loss(s.flocking, s.privacy(), objective);
  if (!std::isfinite(s.genetic)) s.genetic = kFailedLoss;
  return s;
}

ScoredFlight score_flight(const FlightResult& r, Adversary& adversary, Adversary& pretrained,
                          const ObjectiveConfig& objective) {
  ScoredFlight s = score_flight(r, adversary, objective);
  if (s.ok) s.pretrained = pretrained.judge(r, objective);
  return s;
}

ScoredFlight score_flocking_only(const FlightResult& r, const ObjectiveConfig& objective) {
  ScoredFlight s;
  if (r.status != FlightStatus::ok) return s;
  const double f = flocking_loss(r.stats, objective);
  if (!std::isfinite(f)) return s;
  s.ok = true;
  s.flocking = f;
  s.genetic = f;
  s.adversary.privacy_loss = std::nan("");
  return s;
}

}  // namespace privflock
