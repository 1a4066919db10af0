// Fuzz target: a FlightTasks sample as a worker receives it: the content
// filter (common/task_filter.hpp) on the raw CDR bytes, the generated
// PubSubType's deserialisation, and from_idl() (common/wire.hpp) with the
// flight's schedule (worker/simulator.hpp) for each task, as the worker does
// before flying. Promises: no input crashes; bad specs are ConfigErrors; the
// filter passes a sample that deserialises exactly when it is addressed to
// the filtering worker.
#include <cstdint>
#include <string>

#include <privflock_idl/flightPubSubTypes.h>

#include "common/task_filter.hpp"
#include "common/wire.hpp"
#include "tests/fuzz/fuzz_idl_support.hpp"

using namespace privflock;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_logs();
  static const dds::WorkerIdFilter filter(fuzz::kWorker);
  const fuzz::Payload raw = fuzz::payload_of(data, size);
  const bool passes = filter.evaluate(raw, {}, {});
  idl::FlightTasks sample;
  if (!fuzz::deserialize<idl::FlightTasksPubSubType>(data, size, sample)) return 0;
  fuzz::require(passes == (sample.worker_id() == fuzz::kWorker), "the filter passes exactly the tasks for its worker");
  for (const idl::FlightTask& t : sample.tasks()) {
    try {
      const FlightSpec spec = from_idl(t.spec());
      make_schedule(spec);
    } catch (const ConfigError&) {
    }
  }
  return 0;
}
