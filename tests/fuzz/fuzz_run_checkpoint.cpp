// Fuzz target: a run checkpoint's restore (coordinator/run/run_checkpoint.hpp
// restore_run_checkpoint) for fuzz_support.hpp's experiment, on the decoded
// container (checksums of the container and of its adversary part repaired,
// so mutations reach the state document, the GA, the population book and the
// adversary's parts). Promises: every bad checkpoint is a std::runtime_error
// (FileFormatError and ConfigError are ones); a restored run can be
// checkpointed again, and that checkpoint restores.
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/chromosome.hpp"
#include "common/config.hpp"
#include "coordinator/run/flight_tasks.hpp"
#include "coordinator/run/run_checkpoint.hpp"
#include "tests/fuzz/fuzz_support.hpp"

using namespace privflock;

namespace {

std::vector<double> bounds(bool upper) {
  std::vector<double> b;
  for (const auto& g : kGeneSchema) b.push_back(upper ? g.upper : g.lower);
  return b;
}

// The run's parts as RunLoop makes them before a restore.
struct Parts {
  explicit Parts(const Experiment& e)
      : ga(e.ga, bounds(false), bounds(true), derive_seed(e.seed, {seed_tag::ga})),
        adversary(e.discriminator, e.flight.robots, derive_seed(e.seed, {seed_tag::adversary})),
        pretrained(e.discriminator, e.flight.robots, derive_seed(e.seed, {seed_tag::adversary})) {}
  RunState state;
  GeneticAlgorithm ga;
  PopulationBook book;
  Adversary adversary;
  Adversary pretrained;
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  fuzz::quiet_logs();
  static const Experiment e = parse_experiment_text(fuzz::kRunExperiment);
  std::string bytes = fuzz::bytes_of(data, size);
  fuzz::repair_fnv1a(bytes);
  CheckpointFile c;
  try {
    c = decode_checkpoint(bytes, "fuzz.ckpt");
  } catch (const std::runtime_error&) {
    return 0;
  }
  if (auto it = c.blobs.find("adversary"); it != c.blobs.end()) fuzz::repair_fnv1a(it->second);
  Parts p(e);
  try {
    restore_run_checkpoint(c, e, p.state, p.ga, p.book, p.adversary, p.pretrained);
    checkpoint_log_offsets(c);
    checkpoint_phase(c);
  } catch (const std::runtime_error&) {
    return 0;
  }
  const std::string again = encode_run_checkpoint(e, {p.state, p.ga, p.book, p.adversary, p.pretrained}, p.state.run_wall_s, {});
  Parts q(e);
  restore_run_checkpoint(decode_checkpoint(again, "again"), e, q.state, q.ga, q.book, q.adversary, q.pretrained);
  fuzz::require(q.ga.to_json() == p.ga.to_json(), "a restored GA checkpoints and restores to itself");
  fuzz::require(q.book.checkpoint_json() == p.book.checkpoint_json(), "a restored book checkpoints to itself");
  fuzz::require(q.adversary.save_state() == p.adversary.save_state(), "a restored adversary checkpoints to itself");
  fuzz::require(q.pretrained.weights_bytes() == p.pretrained.weights_bytes(),
                "restored pretrained weights checkpoint to themselves");
  return 0;
}
