// Independent jobs on a few threads (flock-eval's retraining and judging).
// Each job writes only its own result slot, so results do not depend on the
// thread count.
#pragma once

#include <functional>

namespace privflock::eval {

// Calls job(i) for i in [0, n) on `threads` threads (<= 0: one per core).
// The first exception a job throws is rethrown once every thread has stopped.
void parallel_for(int n, int threads, const std::function<void(int)>& job);

}  // namespace privflock::eval
