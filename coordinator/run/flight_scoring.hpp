// A flight's scores in the run (docs/design.md "Objective"): F from its
// metrics, the adversary's verdict on its windows and P from it, and Υ.
#pragma once

#include <optional>

#include "common/config.hpp"
#include "common/flight.hpp"
#include "common/objective.hpp"
#include "coordinator/adversary/adversary.hpp"

namespace privflock {

struct ScoredFlight {
  bool ok = false;                // the flight flew and F is finite
  double flocking = kFailedLoss;  // F
  double genetic = kFailedLoss;   // Υ
  FlightScore adversary;          // the discriminator's verdict (P = adversary.privacy_loss)
  std::optional<FlightScore> pretrained;  // the pretrained discriminator's verdict (reported, not scored)

  double privacy() const { return adversary.privacy_loss; }  // P
};

// Scores `r` against the adversary as it is now. A failed flight, or one whose
// F is not finite, is not ok and scores worst (F = Υ = kFailedLoss, P = 0).
ScoredFlight score_flight(const FlightResult& r, Adversary& adversary, const ObjectiveConfig& objective);
// As above, and the verdict of the pretrained discriminator too (for ok flights).
ScoredFlight score_flight(const FlightResult& r, Adversary& adversary, Adversary& pretrained,
                          const ObjectiveConfig& objective);

// F only (pretraining flights are not judged): ok with Υ = F and P = NaN, or
// not ok as above.
ScoredFlight score_flocking_only(const FlightResult& r, const ObjectiveConfig& objective);

}  // namespace privflock
