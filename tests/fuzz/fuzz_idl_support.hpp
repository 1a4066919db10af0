// What the IDL fuzz targets share: raw bytes as a DDS sample, deserialised by
// the generated PubSubType as a reader's would be, and the one-task batch of
// a ledger with one ready worker.
#pragma once

#include <chrono>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include <fastcdr/exceptions/Exception.h>
#include <fastdds/rtps/common/SerializedPayload.h>

#include "coordinator/cluster/dispatch_ledger.hpp"
#include "coordinator/run/flight_tasks.hpp"
#include "worker/simulator.hpp"
#include "tests/fuzz/fuzz_support.hpp"

namespace privflock::fuzz {

using Payload = eprosima::fastrtps::rtps::SerializedPayload_t;

inline Payload payload_of(const std::uint8_t* data, std::size_t size) {
  Payload p(static_cast<std::uint32_t>(size));
  if (size) std::memcpy(p.data, data, size);
  p.length = static_cast<std::uint32_t>(size);
  return p;
}

// `bytes` deserialised as a T by its PubSubType; false when the type refuses
// them. The generated deserialize() turns only a too-short buffer into false:
// a bad encapsulation throws a Fast CDR exception, which Fast DDS's DataReader
// does not catch either (it reaches the caller of take()); that is Fast DDS's
// path, not the code these targets check, so it counts as refused here.
template <class PubSubType, class T>
bool deserialize(const std::uint8_t* data, std::size_t size, T& out) {
  if (size < 4) return false;  // shorter than the encapsulation: never delivered by DDS
  static PubSubType type;
  Payload p = payload_of(data, size);
  try {
    return type.deserialize(&p, &out);
  } catch (const eprosima::fastcdr::exception::Exception&) {
    return false;
  }
}

inline const std::string kRunId = "fuzzrun";
inline const std::string kWorker = "w1";
inline const std::string kParticipant = "participant-1";
// The coordinator's calibration digest in the WorkerStatus target (any nonzero value).
inline constexpr std::uint64_t kDigest = 0x066840eee9941db3ull;

// The spec of the tasks in the batch: fuzz_support.hpp's experiment's flight.
inline const EvalTask& sample_task() {
  static const EvalTask t = [] {
    const Experiment e = parse_experiment_text(kRunExperiment);
    EvalTask task;
    task.task_id = 7;
    task.generation = 1;
    task.spec.flight = e.flight;
    task.spec.observation_hz = e.discriminator.rate_hz;
    task.spec.genes = hand_tuned_genes(0.25, -0.5);
    task.spec.seed = 11;
    return task;
  }();
  return t;
}

inline int expected_samples(const FlightSpec& spec) { return make_schedule(spec).observation_samples; }

// A ledger of run kRunId whose worker kWorker (of participant kParticipant) is
// ready with `slots` free slots.
inline DispatchLedger ready_ledger(std::chrono::steady_clock::time_point now, std::uint32_t slots = 1) {
  DispatchLedger ledger(kRunId, ClusterConfig{}, expected_samples);
  ledger.task_reader_matched(kParticipant);
  ledger.result_writer_matched(kParticipant);
  WorkerReport w;
  w.worker_id = kWorker;
  w.participant = kParticipant;
  w.instance = "i1";
  w.sequence = 1;
  w.slots = w.free_slots = w.accepting = slots;
  ledger.record_status(w, now);
  return ledger;
}

}  // namespace privflock::fuzz
