#include "coordinator/run/run_status.hpp"

#include <stdexcept>
#include <string>

namespace privflock {

const char* to_string(RunPhase phase) {
  switch (phase) {
    case RunPhase::pretrain: return "pretrain";
    case RunPhase::initial: return "initial";
    case RunPhase::evolve: return "evolve";
    case RunPhase::finished: return "finished";
  }
  return "?";
}

RunPhase run_phase_from(std::string_view name) {
  for (RunPhase p : {RunPhase::pretrain, RunPhase::initial, RunPhase::evolve, RunPhase::finished})
    if (name == to_string(p)) return p;
  throw std::runtime_error("unknown run phase \"" + std::string(name) + "\"");
}

}  // namespace privflock
