// How a coordinator starts: a new run in a new or empty directory, or the
// continuation of the run a directory holds. Everything is checked before
// anything in the directory changes, so a refused start or resume leaves the
// directory exactly as it was.
#pragma once

#include <ctime>
#include <optional>
#include <stdexcept>
#include <string>

#include "common/config.hpp"
#include "coordinator/app/coordinator_options.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/run/run_directory.hpp"

namespace privflock {

// A start the user asked for that cannot be done as asked (exit 2): a new run
// over an existing one or over someone's files, a resume of no run.
struct StartRefused : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct RunStart {
  std::string dir;
  std::optional<CheckpointFile> checkpoint;  // resuming from it (none: from the beginning)
  LogOffsets logs;                           // what the logs are cut back to (empty for a new run)
  bool fresh_start_in_place = false;         // --resume of a run that never reached its first checkpoint
};

// Decides where and how the run starts. Throws StartRefused (exit 2), or
// std::runtime_error for a damaged checkpoint, a checkpoint of another
// experiment or logs that no longer match it (exit 1).
RunStart plan_run_start(const CoordinatorOptions& o, const Experiment& exp);

// runs/NAME-YYYYmmdd-HHMMSS (local time `now`), NAME made safe as one path
// component: letters, digits, '.', '_', '-' and '+' kept, anything else '_',
// no leading '.' or '-', at most 64 characters.
std::string default_run_dir(const Experiment& exp, std::time_t now);

}  // namespace privflock
