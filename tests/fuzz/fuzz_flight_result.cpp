// Fuzz target: a FlightResults sample as the coordinator receives it: CDR
// bytes deserialised by the generated PubSubType, each result judged by result_problem()
// and converted by from_idl() (common/wire.hpp), then, addressed to the
// attempt a ledger planned, taken in by the DispatchLedger and, once
// accepted, scored (coordinator/run/flight_scoring.hpp) as the run would.
// Promises: no input crashes; a result result_problem() passes can be cut
// into windows and judged; only such a result finishes its task as ok.
#include <cstdint>
#include <stdexcept>
#include <string>

#include <privflock_idl/flightPubSubTypes.h>

#include "common/wire.hpp"
#include "coordinator/adversary/adversary.hpp"
#include "coordinator/adversary/windows.hpp"
#include "coordinator/run/flight_scoring.hpp"
#include "tests/fuzz/fuzz_idl_support.hpp"

using namespace privflock;

namespace {

// The ledger's view of `r`, as DdsEvaluator's result listener makes it (dds_evaluator.cpp).
ResultReport report_of(const idl::FlightResult& r) {
  ResultReport out;
  out.run_id = r.run_id();
  out.task_id = r.task_id();
  out.attempt = r.attempt();
  out.worker_id = r.worker_id();
  out.participant = fuzz::kParticipant;
  out.kind = r.status() == idl::RESULT_HANDED_BACK ? ResultKind::handed_back
             : r.status() == idl::RESULT_ERROR     ? ResultKind::error
                                                   : ResultKind::ok;
  out.error = r.error();
  out.problem = [&r](int robots, int samples) { return result_problem(r, robots, samples); };
  out.content = [&r] { return from_idl(r); };
  return out;
}

// One result of the sample: judged, converted, scored and taken in by a ledger.
void check_result(idl::FlightResult& r) {
  static const Experiment e = parse_experiment_text(fuzz::kRunExperiment);
  static Adversary adversary(e.discriminator, e.flight.robots, 5);

  const EvalTask& task = fuzz::sample_task();
  const int samples = fuzz::expected_samples(task.spec);
  const std::string problem = result_problem(r, e.flight.robots, samples);
  const FlightResult content = from_idl(r);
  if (problem.empty() && r.status() == idl::RESULT_OK) {
    try {
      make_windows(content, e.discriminator.samples_per_window());
    } catch (const std::invalid_argument& ex) {
      fuzz::require(false, "a result result_problem() passes can be cut into windows");
    }
    score_flight(content, adversary, e.objective);
  }

  // Through the ledger, as the answer to the attempt it planned.
  const auto now = std::chrono::steady_clock::now();
  DispatchLedger ledger = fuzz::ready_ledger(now);
  ledger.begin_batch({&task, 1});
  const auto attempts = ledger.plan_attempts(now);
  fuzz::require(attempts.size() == 1, "the ready worker gets the task");
  r.run_id(fuzz::kRunId);
  r.task_id(task.task_id);
  r.attempt(attempts[0].attempt);
  r.worker_id(attempts[0].worker_id);
  ledger.record_result(report_of(r));
  for (const std::size_t i : ledger.take_finished()) {
    const EvalOutcome& o = ledger.outcome(i);
    if (o.result.status == FlightStatus::ok) {
      fuzz::require(problem.empty() && r.status() == idl::RESULT_OK, "only a usable ok result finishes a task as ok");
      score_flight(o.result, adversary, e.objective);
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_logs();
  idl::FlightResults sample;
  if (!fuzz::deserialize<idl::FlightResultsPubSubType>(data, size, sample)) return 0;
  for (idl::FlightResult& r : sample.results()) check_result(r);
  return 0;
}
