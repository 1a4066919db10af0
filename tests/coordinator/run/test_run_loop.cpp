// The run loop in-process: it improves, it is deterministic across thread
// counts, it refuses another experiment's checkpoint, and stop is clean.
#include <filesystem>

#include <gtest/gtest.h>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "coordinator/run/run_loop.hpp"

namespace fs = std::filesystem;
using namespace privflock;

namespace {

Experiment tiny() { return load_experiment(PRIVFLOCK_SOURCE_DIR "/tests/data/tiny.json"); }

// Runs `e` into a fresh directory with `threads` local threads; returns the directory.
std::string run(const Experiment& e, const std::string& name, int threads) {
  const std::string dir = (fs::temp_directory_path() / ("privflock_runloop_" + name)).string();
  fs::remove_all(dir);
  RunDirectory rd(dir, nullptr);
  LocalEvaluator ev(threads);
  ProgressDisplay display(false);
  RunLoop loop(e, rd, ev, display);
  loop.run();
  return dir;
}

std::vector<nlohmann::json> lines(const std::string& path) {
  std::vector<nlohmann::json> out;
  std::istringstream in(read_file(path));
  for (std::string l; std::getline(in, l);) out.push_back(nlohmann::json::parse(l));
  return out;
}

}  // namespace

// A short run's best Υ never worsens, and its champion F improves on generation 0's.
TEST(RunLoop, ImprovesOverGenerations) {
  const std::string dir = run(tiny(), "improve", 2);
  const auto gens = lines(dir + "/generations.jsonl");
  ASSERT_EQ(gens.size(), 9u);  // generation 0 (initial population) + 8
  double prev = 1e300;
  for (const auto& g : gens) {
    const double y = g["best"]["Y"].get<double>();
    EXPECT_LE(y, prev);
    prev = y;
  }
  EXPECT_LT(gens.back()["champions"]["min_F"]["F"].get<double>(), gens.front()["champions"]["min_F"]["F"].get<double>());
  const auto flights = lines(dir + "/flights.jsonl");
  EXPECT_EQ(flights.size(), 12u + 6u * 9u);
  EXPECT_TRUE(fs::exists(dir + "/champions/min_F.csv"));
  EXPECT_TRUE(fs::exists(dir + "/summary.json"));
  const auto pretrain = nlohmann::json::parse(read_file(dir + "/pretrain.json"));
  // Every pretraining flight is held out, trained on, or left out for a crash or a failure.
  EXPECT_EQ(pretrain["test_flights"].get<int>() + pretrain["train_flights"].get<int>() +
                pretrain["crashed_flights_left_out"].get<int>() + pretrain["failed_flights"].get<int>(),
            12);
}

// One thread and two threads give byte-identical records and weights.
TEST(RunLoop, ThreadCountDoesNotChangeOutputs) {
  Experiment e = tiny();
  e.ga.generations = 3;
  const std::string a = run(e, "t1", 1), b = run(e, "t2", 2);
  for (const char* f : {"generations.jsonl", "discriminator.bin", "pretrain.json", "summary.json", "champions/min_Y.csv"})
    EXPECT_EQ(read_file(a + "/" + f), read_file(b + "/" + f)) << f;
}

// A checkpoint from another experiment is refused, naming both experiments.
TEST(RunLoop, RefusesForeignCheckpoint) {
  Experiment e = tiny();
  e.ga.generations = 1;
  const std::string dir = run(e, "foreign", 2);
  const CheckpointFile c = decode_checkpoint(read_file(dir + "/checkpoint/state.ckpt"), "test");
  Experiment other = e;
  other.name = "other";
  other.seed = 99;
  RunDirectory rd(dir + "-b", nullptr);
  LocalEvaluator ev(1);
  ProgressDisplay display(false);
  RunLoop loop(other, rd, ev, display);
  try {
    loop.restore(c);
    FAIL() << "foreign checkpoint accepted";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("\"tiny\""), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("\"other\""), std::string::npos) << err.what();
  }
}

// A damaged checkpoint is an error, never a crash.
TEST(RunLoop, DamagedCheckpointIsAnError) {
  Experiment e = tiny();
  e.ga.generations = 1;
  const std::string dir = run(e, "damaged", 2);
  std::string bytes = read_file(dir + "/checkpoint/state.ckpt");
  std::string flipped = bytes;
  flipped[flipped.size() / 2] ^= 0x5a;
  EXPECT_THROW(decode_checkpoint(flipped, "test"), std::runtime_error);
  EXPECT_THROW(decode_checkpoint(bytes.substr(0, bytes.size() / 3), "test"), std::runtime_error);
  EXPECT_THROW(decode_checkpoint("garbage", "test"), std::runtime_error);
}

// A stop request makes run() throw EvaluationStopped, leaving the last checkpoint readable.
TEST(RunLoop, StopLeavesCheckpoint) {
  Experiment e = tiny();
  const std::string dir = (fs::temp_directory_path() / "privflock_runloop_stop").string();
  fs::remove_all(dir);
  RunDirectory rd(dir, nullptr);
  LocalEvaluator ev(1);
  ProgressDisplay display(false);
  RunLoop loop(e, rd, ev, display);
  int generations_seen = 0;
  loop.add_status_listener([&](const RunStatus& s) {
    if (s.snapshot.phase == RunPhase::evolve && s.snapshot.generation == 2 && s.snapshot.batch_done == 1) ev.request_stop();
    generations_seen = s.snapshot.generation;
  });
  EXPECT_THROW(loop.run(), EvaluationStopped);
  const CheckpointFile c = decode_checkpoint(read_file(dir + "/checkpoint/state.ckpt"), "test");
  EXPECT_EQ(c.state["ga"]["generation"].get<int>(), 1);
  EXPECT_EQ(lines(dir + "/generations.jsonl").size(), 2u);
}
