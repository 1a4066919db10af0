#include "tools/monitor_state.hpp"

#include <gtest/gtest.h>

namespace privflock::monitor {
namespace {

using namespace std::chrono_literals;

idl::WorkerStatus worker(const std::string& id, std::uint64_t seq = 1) {
  idl::WorkerStatus s;
  s.worker_id(id);
  s.host("h");
  s.slots(2);
  s.sequence_number(seq);
  return s;
}

idl::RunProgress run(const std::string& id, unsigned generation, std::vector<double> hist = {},
                     idl::RunPhase phase = idl::PHASE_EVOLVING) {
  idl::RunProgress p;
  p.run_id(id);
  p.experiment_name("exp-" + id);
  p.phase(phase);
  p.generation(generation);
  p.generations_total(8);
  p.best_flocking_history(hist);
  p.best_genetic_history(hist);
  return p;
}

std::vector<EventKind> kinds(MonitorState& s) {
  std::vector<EventKind> k;
  for (auto& e : s.take_events()) k.push_back(e.kind);
  return k;
}

// A worker stays alive while heard within lease x 1.5 and is lost just after.
TEST(MonitorState, WorkerLostAfterOneAndAHalfLeases) {
  MonitorState s(2.0);
  const TimePoint t0{};
  s.on_worker_sample(worker("w1"), "writer-a", t0);
  s.tick(t0 + 2900ms);
  EXPECT_EQ(s.workers().at("w1").presence, Presence::alive);
  s.on_worker_sample(worker("w1", 2), "writer-a", t0 + 2900ms);  // heartbeat resets the clock
  s.tick(t0 + 5800ms);
  EXPECT_EQ(s.workers().at("w1").presence, Presence::alive);
  s.tick(t0 + 5950ms);
  EXPECT_EQ(s.workers().at("w1").presence, Presence::lost);
  EXPECT_EQ(s.lost_workers(), 1u);
  EXPECT_EQ(kinds(s), (std::vector<EventKind>{EventKind::worker_joined, EventKind::worker_lost}));
}

// A lost worker heard again is alive ("back"), with one event.
TEST(MonitorState, LostWorkerComesBack) {
  MonitorState s(1.0);
  const TimePoint t0{};
  s.on_worker_sample(worker("w1"), "a", t0);
  s.tick(t0 + 2s);
  s.on_worker_sample(worker("w1", 2), "b", t0 + 3s);
  EXPECT_EQ(s.workers().at("w1").presence, Presence::alive);
  EXPECT_EQ(kinds(s), (std::vector<EventKind>{EventKind::worker_joined, EventKind::worker_lost,
                                              EventKind::worker_back}));
}

// A disposed worker has left (not lost), and a later timeout does not relabel it.
TEST(MonitorState, DisposedWorkerLeft) {
  MonitorState s(1.0);
  const TimePoint t0{};
  s.on_worker_sample(worker("w1"), "a", t0);
  s.on_worker_disposed("w1", t0 + 100ms);
  s.on_writer_gone("a", "unmatched", t0 + 200ms);
  s.tick(t0 + 10s);
  EXPECT_EQ(s.workers().at("w1").presence, Presence::left);
  EXPECT_EQ(s.lost_workers(), 0u);
  EXPECT_EQ(kinds(s), (std::vector<EventKind>{EventKind::worker_joined, EventKind::worker_left}));
  s.on_worker_disposed("nobody", t0);  // unknown ids are ignored
  EXPECT_TRUE(s.take_events().empty());
}

// A writer going away makes exactly the workers it published lost, at once.
TEST(MonitorState, WriterGoneLosesItsWorkersOnly) {
  MonitorState s(3.0);
  const TimePoint t0{};
  s.on_worker_sample(worker("w1"), "a", t0);
  s.on_worker_sample(worker("w2"), "b", t0);
  s.on_writer_gone("a", "writer unmatched", t0 + 1s);
  EXPECT_EQ(s.workers().at("w1").presence, Presence::lost);
  EXPECT_EQ(s.workers().at("w1").gone_reason, "writer unmatched");
  EXPECT_EQ(s.workers().at("w2").presence, Presence::alive);
}

// Two runs are kept apart by run id, each with its latest sample.
TEST(MonitorState, TwoRunsLatestSampleEach) {
  MonitorState s;
  const TimePoint t0{};
  s.on_run_sample(run("r1", 1), "c1", t0);
  s.on_run_sample(run("r2", 4), "c2", t0);
  s.on_run_sample(run("r1", 2, {0.5}), "c1", t0 + 1s);
  ASSERT_EQ(s.runs().size(), 2u);
  EXPECT_EQ(s.runs().at("r1").progress.generation(), 2u);
  EXPECT_EQ(s.runs().at("r2").progress.generation(), 4u);
  EXPECT_EQ(s.last_new_instance(), t0);
  EXPECT_EQ(s.samples_seen(), 3u);
}

// Run events: appeared, one generation_finished per new history entry (entry g = generation g, 0 = the initial
// population; none missed when samples were skipped), phase change, finished; coordinator gone only before the end.
TEST(MonitorState, RunEvents) {
  MonitorState s;
  const TimePoint t0{};
  s.on_run_sample(run("r1", 0, {}, idl::PHASE_PRETRAINING), "c", t0);
  s.on_run_sample(run("r1", 2, {0.9, 0.7}), "c", t0 + 1s);
  s.on_run_sample(run("r1", 8, {0.9, 0.7, 0.6}, idl::PHASE_DONE), "c", t0 + 2s);
  auto ev = s.take_events();
  ASSERT_EQ(ev.size(), 6u);
  EXPECT_EQ(ev[0].kind, EventKind::run_appeared);
  EXPECT_EQ(ev[1].kind, EventKind::generation_finished);
  EXPECT_EQ(ev[1].generation, 0u);
  EXPECT_NE(ev[1].text.find("initial population"), std::string::npos) << ev[1].text;
  EXPECT_EQ(ev[2].generation, 1u);
  EXPECT_DOUBLE_EQ(ev[2].best_genetic_loss, 0.7);
  EXPECT_NE(ev[2].text.find("finished generation 1/8: best F 0.7, best Y 0.7"), std::string::npos) << ev[2].text;
  EXPECT_EQ(ev[3].kind, EventKind::run_phase);
  EXPECT_EQ(ev[4].kind, EventKind::generation_finished);
  EXPECT_EQ(ev[4].generation, 2u);
  EXPECT_EQ(ev[5].kind, EventKind::run_finished);
  s.on_writer_gone("c", "unmatched", t0 + 3s);
  EXPECT_TRUE(s.take_events().empty());
  s.on_run_sample(run("r2", 1), "d", t0);
  s.take_events();
  s.on_writer_gone("d", "unmatched", t0 + 3s);
  EXPECT_EQ(kinds(s), std::vector<EventKind>{EventKind::run_coordinator_gone});
  EXPECT_TRUE(s.runs().at("r2").coordinator_gone);
}

// Lease validation quotes the bad value.
TEST(MonitorState, RejectsNonPositiveLease) { EXPECT_THROW(MonitorState(0.0), std::invalid_argument); }

// A running run whose coordinator advertises a calibration digest refuses the
// alive workers with another one (or none): named once per worker, run and
// digest, and no longer once the run finished or the worker was lost.
TEST(MonitorState, IncompatibleWorkers) {
  MonitorState s(2.0);
  const TimePoint t0{};
  auto good = worker("good"), odd = worker("odd"), old = worker("old");
  good.calibration_digest(0xaa);
  odd.calibration_digest(0xbb);
  s.on_worker_sample(good, "wg", t0);
  s.on_worker_sample(odd, "wo", t0);
  s.on_worker_sample(old, "wl", t0);
  auto r = run("r1", 1);
  s.on_run_sample(run("r0", 1), "c0", t0);  // an older coordinator: no digest, judges nothing
  EXPECT_TRUE(s.refused_workers(s.runs().at("r0")).empty());
  s.take_events();
  r.calibration_digest(0xaa);
  s.on_run_sample(r, "c", t0);
  std::vector<std::string> texts;
  for (auto& e : s.take_events())
    if (e.kind == EventKind::worker_incompatible) texts.push_back(e.text);
  ASSERT_EQ(texts.size(), 2u);
  EXPECT_EQ(texts[0], "worker odd incompatible with run r1: digest 00000000000000bb \u2260 coordinator's "
                      "00000000000000aa; it gets none of the run's flights");
  EXPECT_NE(texts[1].find("worker old incompatible with run r1: digest 0000000000000000"), std::string::npos);
  EXPECT_NE(texts[1].find("(it advertises none)"), std::string::npos);
  EXPECT_EQ(s.refused_workers(s.runs().at("r1")), (std::vector<std::string>{"odd", "old"}));
  EXPECT_EQ(s.refusing_runs(s.workers().at("odd")), std::vector<std::string>{"r1"});
  EXPECT_TRUE(s.refusing_runs(s.workers().at("good")).empty());
  // Heartbeats and progress do not repeat it.
  s.on_worker_sample(odd, "wo", t0 + 1s);
  s.on_run_sample(r, "c", t0 + 1s);
  EXPECT_TRUE(kinds(s).empty());
  // Lost: not refused any more; the run finished: nothing refused.
  s.tick(t0 + 10s);
  s.on_worker_sample(good, "wg", t0 + 10s);
  s.on_worker_sample(odd, "wo", t0 + 10s);
  EXPECT_EQ(s.refused_workers(s.runs().at("r1")), std::vector<std::string>{"odd"});
  r.phase(idl::PHASE_DONE);
  s.on_run_sample(r, "c", t0 + 11s);
  EXPECT_TRUE(s.refused_workers(s.runs().at("r1")).empty());
  EXPECT_TRUE(s.refusing_runs(s.workers().at("odd")).empty());
}

}  // namespace
}  // namespace privflock::monitor
