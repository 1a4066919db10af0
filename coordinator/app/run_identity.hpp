// How a run shows itself over DDS: its run id, and its status as a
// privflock/progress sample (idl/status.idl).
#pragma once

#include <string>

#include <privflock_idl/status.h>

#include "common/config.hpp"
#include "coordinator/run/run_status.hpp"

namespace privflock {

// The run's id on DDS: the run directory's name and a hash of its absolute
// path, so a resumed run keeps its id and two directories never share one.
std::string run_id_for(const std::string& dir);

// `st` as a progress sample (the publisher sets the run id).
idl::RunProgress to_progress(const RunStatus& st, const Experiment& exp, const std::string& host);

// The sample of a run that has not started (phase starting, e.g. while it
// waits for workers): a monitor shows it, and the workers it refuses.
idl::RunProgress starting_progress(const Experiment& exp, const std::string& host);

}  // namespace privflock
