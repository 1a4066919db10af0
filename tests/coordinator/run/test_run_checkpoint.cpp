// The run checkpoint in-process: save → load → continue equals not stopping,
// byte for byte, and a checkpoint's state survives a decode → restore →
// encode round trip.
#include "coordinator/run/run_checkpoint.hpp"

#include <filesystem>

#include <gtest/gtest.h>

#include "common/atomic_file.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "coordinator/run/flight_tasks.hpp"
#include "coordinator/run/run_loop.hpp"

namespace fs = std::filesystem;

namespace privflock {
namespace {

Experiment tiny(int generations) {
  Experiment e = load_experiment(PRIVFLOCK_SOURCE_DIR "/tests/data/tiny.json");
  e.ga.generations = generations;
  return e;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = (fs::temp_directory_path() / ("privflock_runckpt_" + name)).string();
  fs::remove_all(dir);
  return dir;
}

// Runs to the end, or stops in the first flight of generation `stop_at` of `phase`.
void run(const Experiment& e, const std::string& dir, RunPhase phase = RunPhase::finished, int stop_at = -1) {
  RunDirectory rd(dir, nullptr);
  LocalEvaluator ev(2);
  ProgressDisplay display(false);
  RunLoop loop(e, rd, ev, display);
  loop.add_status_listener([&](const RunStatus& s) {
    if (s.snapshot.phase == phase && s.snapshot.generation == stop_at && s.snapshot.batch_done == 1) ev.request_stop();
  });
  if (stop_at < 0)
    loop.run();
  else
    EXPECT_THROW(loop.run(), EvaluationStopped);
}

// Continues the run in `dir` from its checkpoint, as flock-coordinator --resume does.
void resume(const Experiment& e, const std::string& dir) {
  const CheckpointFile c = decode_checkpoint(read_file(dir + "/checkpoint/state.ckpt"), "test");
  const LogOffsets offsets = checkpoint_log_offsets(c);
  RunDirectory rd(dir, &offsets);
  LocalEvaluator ev(1);
  ProgressDisplay display(false);
  RunLoop loop(e, rd, ev, display);
  loop.restore(c);
  loop.run();
}

// Stopped in the initial population (resuming from the pretraining
// checkpoint) or in generation 2, then resumed: every deterministic output
// equals an uninterrupted run's.
TEST(RunCheckpoint, SaveLoadContinueIsByteIdentical) {
  const Experiment e = tiny(3);
  const std::string straight = fresh_dir("straight"), initial = fresh_dir("initial"), evolve = fresh_dir("evolve");
  run(e, straight);
  run(e, initial, RunPhase::initial, 0);
  resume(e, initial);
  run(e, evolve, RunPhase::evolve, 2);
  resume(e, evolve);
  for (const std::string& dir : {initial, evolve}) {
    for (const char* f : {"generations.jsonl", "discriminator.bin", "pretrain.json", "summary.json",
                          "champions/min_F.csv", "champions/min_Y.csv", "experiment.json"})
      EXPECT_EQ(read_file(straight + "/" + f), read_file(dir + "/" + f)) << dir << " " << f;
  }
}

// A restored run writes the checkpoint it was restored from (wall time aside):
// nothing the checkpoint holds is lost or re-encoded differently.
TEST(RunCheckpoint, RestoreThenEncodeGivesTheSameState) {
  const Experiment e = tiny(2);
  const std::string dir = fresh_dir("roundtrip");
  run(e, dir);
  const CheckpointFile c = decode_checkpoint(read_file(dir + "/checkpoint/state.ckpt"), "test");
  RunState state;
  GeneticAlgorithm ga(e.ga, std::vector<double>(16, 0.0), std::vector<double>(16, 1.0), 1);
  PopulationBook book;
  Adversary adversary(e.discriminator, e.flight.robots, 1), pretrained(e.discriminator, e.flight.robots, 2);
  restore_run_checkpoint(c, e, state, ga, book, adversary, pretrained);
  const LogOffsets logs = checkpoint_log_offsets(c);
  const CheckpointFile again = decode_checkpoint(
      encode_run_checkpoint(e, {state, ga, book, adversary, pretrained}, state.run_wall_s, logs), "again");
  EXPECT_EQ(again.state.dump(), c.state.dump());
  EXPECT_EQ(again.blobs, c.blobs);
  EXPECT_EQ(checkpoint_phase(again), RunPhase::finished);
}

// A checkpoint of another version is refused with a message saying so.
TEST(RunCheckpoint, OtherVersionIsRefused) {
  const Experiment e = tiny(1);
  const std::string dir = fresh_dir("version");
  run(e, dir);
  CheckpointFile c = decode_checkpoint(read_file(dir + "/checkpoint/state.ckpt"), "test");
  c.state["version"] = 3;
  RunState state;
  GeneticAlgorithm ga(e.ga, std::vector<double>(16, 0.0), std::vector<double>(16, 1.0), 1);
  PopulationBook book;
  Adversary adversary(e.discriminator, e.flight.robots, 1), pretrained(e.discriminator, e.flight.robots, 2);
  try {
    restore_run_checkpoint(c, e, state, ga, book, adversary, pretrained);
    FAIL() << "version 3 accepted";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("version 3"), std::string::npos) << err.what();
  }
}

}  // namespace
}  // namespace privflock
