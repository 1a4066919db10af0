// Fuzz target: a WorkerStatus sample as the coordinator receives it: CDR bytes
// deserialised by the generated PubSubType, read into a WorkerReport as
// DdsEvaluator does, taken in by the DispatchLedger, and a batch planned onto
// that worker. Promises: no input crashes; the worker is never sent more than
// it advertised (max(free_slots, accepting)) nor more than its slots +
// prefetch; one whose calibration digest is not the coordinator's gets nothing
// at all; once its lease passes it is lost and its tasks are queued again.
#include <algorithm>
#include <chrono>
#include <cstdint>
#include <vector>

#include <privflock_idl/statusPubSubTypes.h>

#include "tests/fuzz/fuzz_idl_support.hpp"

using namespace privflock;

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_logs();
  idl::WorkerStatus st;
  if (!fuzz::deserialize<idl::WorkerStatusPubSubType>(data, size, st)) return 0;

  // As DdsEvaluator's worker_report() (dds_evaluator.cpp) reads a sample.
  WorkerReport w;
  w.worker_id = st.worker_id();
  w.host = st.host();
  w.participant = fuzz::kParticipant;
  w.instance = "i2";
  w.sequence = st.sequence_number();
  w.slots = st.slots();
  w.prefetch = st.prefetch();
  // Capped: DispatchLedger::attempt_deadline_s() scales a deadline by busy / slots
  // without a bound, so busy >= ~2^28 puts it past the clock's range (undefined
  // behaviour in duration_cast; a finding of this target, reported, outside
  // these files). Remove the cap once the ledger bounds the wait.
  w.busy = std::min<std::uint32_t>(st.busy(), 1u << 24);
  w.free_slots = st.free_slots();
  w.accepting = st.accepting();
  w.stopped = st.state() == idl::WORKER_STOPPED;
  w.calibration_digest = st.calibration_digest();

  const auto now = std::chrono::steady_clock::now();
  DispatchLedger ledger(fuzz::kRunId, ClusterConfig{}, fuzz::expected_samples, fuzz::kDigest);
  ledger.task_reader_matched(fuzz::kParticipant);
  ledger.result_writer_matched(fuzz::kParticipant);
  ledger.record_status(w, now);
  ledger.record_status(w, now);  // the same status again (a heartbeat) changes nothing
  std::vector<EvalTask> tasks(6, fuzz::sample_task());
  for (std::size_t i = 0; i < tasks.size(); ++i) tasks[i].task_id = 100 + i;
  ledger.begin_batch(tasks);
  const std::uint64_t advertised = std::max<std::uint64_t>(w.free_slots, w.accepting);
  const std::uint64_t own = std::uint64_t{w.slots} + w.prefetch;
  std::uint64_t sent = 0;
  for (int round = 0; round < 3; ++round) {
    const auto attempts = ledger.plan_attempts(now);
    for (const auto& a : attempts) fuzz::require(a.worker_id == w.worker_id, "attempts go to the only worker");
    sent += attempts.size();
  }
  fuzz::require(sent <= std::min(advertised, own), "a worker gets no more than it advertised and can hold");
  if (w.calibration_digest != fuzz::kDigest) {
    fuzz::require(sent == 0, "a worker with another calibration digest gets nothing");
    fuzz::require(w.stopped || ledger.incompatible_workers().size() == 1, "and is named incompatible");
  }
  fuzz::require(sent + ledger.queued_tasks() == tasks.size(), "every task is sent or queued");
  ledger.ready_slots();
  ledger.not_ready_reasons();
  ledger.apply_timeouts(now + std::chrono::seconds(10));  // past the 3 s lease
  fuzz::require(ledger.ready_workers() == 0, "a worker not heard from within its lease is lost");
  fuzz::require(ledger.queued_tasks() == tasks.size(), "a lost worker's tasks are queued again");
  return 0;
}
