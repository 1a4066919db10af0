// The cluster end to end: DdsEvaluator against real flock-worker processes
// (run inside tests/netns-run.sh; each test on its own DDS domain).
#include <fcntl.h>

#include <atomic>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <thread>

#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <mutex>
#include <set>
#include <gtest/gtest.h>
#include <privflock_idl/flight.h>
#include <privflock_idl/status.h>

#include "coordinator/cluster/dds_evaluator.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "coordinator/cluster/progress_publisher.hpp"
#include "tests/integration/cluster_fixture.hpp"

using namespace privflock;
using namespace privflock::testing;
using namespace std::chrono_literals;
namespace pdds = privflock::dds;

namespace {

const std::string kWorkerExe = FLOCK_WORKER_EXE;
const std::string kLogDir = std::string(PRIVFLOCK_BINARY_DIR) + "/tests/integration/logs";
// Liveliness lease of the tests (s); PRIVFLOCK_TEST_LEASE_S overrides it (e.g. 3 to measure the default).
const double kLease_s = std::getenv("PRIVFLOCK_TEST_LEASE_S") ? std::atof(std::getenv("PRIVFLOCK_TEST_LEASE_S")) : 1.5;

ClusterConfig test_cluster() {
  ClusterConfig c;
  c.lease_s = kLease_s;
  c.task_timeout_min_s = 5;
  c.task_timeout_factor = 2;
  c.max_attempts = 3;
  return c;
}

pdds::ParticipantSettings settings(int domain) {
  pdds::ParticipantSettings s;
  s.domain = domain;
  s.lease_s = kLease_s;
  s.name = "test coordinator";
  return s;
}

std::vector<EvalOutcome> local_reference(const std::vector<EvalTask>& tasks) {
  LocalEvaluator local(2);
  return local.evaluate(tasks, nullptr);
}

void expect_identical(const std::vector<EvalOutcome>& got, const std::vector<EvalOutcome>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (std::size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].task_id % 100, want[i].task_id % 100);  // same batch position
    EXPECT_EQ(got[i].result.status, FlightStatus::ok) << got[i].result.error;
    EXPECT_EQ(result_difference(got[i].result, want[i].result), "") << "task " << got[i].task_id;
  }
}

std::string name_for(const char* base, int domain) { return std::string(base) + "-" + std::to_string(domain); }

struct ShmCleaner {
  ~ShmCleaner() { clean_shm(); }
};

}  // namespace

// Pins: DDS results are bit-identical to in-process ones with 1, 2 and 3 workers.
TEST(Cluster, IdenticalToLocalWithOneTwoThreeWorkers) {
  const int domain = 101;
  auto tasks = short_flights(8, 0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "ident", test_cluster(), expected_samples);
  std::vector<std::unique_ptr<WorkerProcess>> workers;
  for (int n = 1; n <= 3; ++n) {
    workers.push_back(std::make_unique<WorkerProcess>(kWorkerExe, domain, name_for("w", n), 1, kLease_s, kLogDir));
    ASSERT_TRUE(eval.wait_for_workers(20s, n)) << n << " workers";
    for (auto& t : tasks) t.task_id += 100;  // task ids are unique within a run
    const auto got = eval.evaluate(tasks, nullptr);
    expect_identical(got, want);
    std::set<std::string> used;
    for (auto& o : got) used.insert(o.worker);
    EXPECT_EQ(static_cast<int>(used.size()), n) << "work spread over every worker";
  }
  EXPECT_EQ(eval.counters().dropped_malformed, 0u);
  EXPECT_EQ(eval.counters().workers_lost, 0u);
}

// Pins: a worker whose calibration digest is not the coordinator's (here a
// test-only perturbation, as another CPU family or build would give) is
// refused: named, never sent a task, and the batch is bit-identical to the
// in-process one, flown by the compatible worker alone.
TEST(Cluster, IncompatibleWorkerIsRefused) {
  const int domain = 113;
  ShmCleaner shm;
  auto tasks = short_flights(6, 0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "mixed", test_cluster(), expected_samples);
  WorkerProcess odd({"/usr/bin/env", "PRIVFLOCK_TEST_PERTURB_DIGEST=1", kWorkerExe, "--domain", std::to_string(domain),
                     "--name", name_for("odd", domain), "--slots", "2", "--lease", std::to_string(kLease_s)},
                    kLogDir, name_for("odd", domain));
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (eval.incompatible_workers().empty() && std::chrono::steady_clock::now() < end) std::this_thread::sleep_for(50ms);
  ASSERT_EQ(eval.incompatible_workers(), std::vector<std::string>{name_for("odd", domain)});
  EXPECT_EQ(eval.ready_workers(), 0) << "an incompatible worker is not ready";
  EXPECT_FALSE(eval.wait_for_workers(1s, 1));
  WorkerProcess good(kWorkerExe, domain, name_for("good", domain), 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));
  const auto got = eval.evaluate(tasks, nullptr);
  expect_identical(got, want);
  for (const auto& o : got) EXPECT_EQ(o.worker, name_for("good", domain));
  EXPECT_EQ(eval.counters().workers_incompatible, 1u);
  EXPECT_EQ(eval.counters().dropped_incompatible, 0u);
  EXPECT_EQ(eval.counters().workers_lost, 0u);
  EXPECT_TRUE(odd.running());
  std::ifstream log(odd.log());
  const std::string text((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("PRIVFLOCK_TEST_PERTURB_DIGEST=1"), std::string::npos) << text;
  EXPECT_EQ(text.find(" started"), std::string::npos) << "the refused worker flew something:\n" << text;
}

// Pins: a worker process whose participant is discovered but whose status
// never arrives (here a bare participant named like a worker) is named in the
// waiting log's reasons after two leases, and no longer once it left; a real
// worker heard from is not named.
TEST(Cluster, SilentWorkerParticipantIsNamed) {
  const int domain = 114;
  ShmCleaner shm;
  DdsEvaluator eval(settings(domain), "silent", test_cluster(), expected_samples);
  WorkerProcess good(kWorkerExe, domain, name_for("good", domain), 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));
  auto ghost_settings = settings(domain);
  ghost_settings.name = "flock-worker ghost";
  auto ghost = std::make_unique<pdds::Participant>(ghost_settings);
  ghost->enable();
  const std::string named = "'flock-worker ghost' on the domain for ";
  const auto end = std::chrono::steady_clock::now() + 20s;
  while (eval.missing_workers().find(named) == std::string::npos && std::chrono::steady_clock::now() < end)
    std::this_thread::sleep_for(100ms);
  const std::string said = eval.missing_workers();
  EXPECT_NE(said.find(named), std::string::npos) << said;
  EXPECT_NE(said.find("no worker status from it"), std::string::npos) << said;
  EXPECT_EQ(said.find("good"), std::string::npos) << "a worker heard from is not silent: " << said;
  EXPECT_EQ(eval.ready_workers(), 1);
  ghost.reset();  // leaves the domain: forgotten
  const auto gone = std::chrono::steady_clock::now() + 20s;
  while (!eval.missing_workers().empty() && std::chrono::steady_clock::now() < gone) std::this_thread::sleep_for(100ms);
  EXPECT_EQ(eval.missing_workers(), "");
}

// Pins: a worker SIGKILLed mid-batch is detected within about the lease; the batch completes, identical.
TEST(Cluster, KilledWorkerTasksAreRedispatched) {
  ShmCleaner cleaner;
  const int domain = 102;
  auto tasks = short_flights(12, 0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "kill", test_cluster(), expected_samples);
  WorkerProcess a(kWorkerExe, domain, "victim", 2, kLease_s, kLogDir);
  WorkerProcess b(kWorkerExe, domain, "survivor", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 2));
  std::atomic<bool> killed{false};
  std::chrono::steady_clock::time_point killed_at;
  const auto got = eval.evaluate(tasks, [&](const EvalOutcome&, std::size_t done, std::size_t) {
    if (done == 2 && !killed.exchange(true)) {
      a.signal(SIGKILL);
      killed_at = std::chrono::steady_clock::now();
    }
  });
  expect_identical(got, want);
  EXPECT_TRUE(killed.load());
  EXPECT_GE(eval.counters().workers_lost, 1u);
  EXPECT_GE(eval.counters().redispatched, 1u);

  // Liveliness-loss detection time of a SIGKILLed idle worker.
  WorkerProcess c(kWorkerExe, domain, "victim2", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 2));
  const auto t0 = std::chrono::steady_clock::now();
  c.signal(SIGKILL);
  while (eval.ready_workers() > 1 && std::chrono::steady_clock::now() - t0 < 30s) std::this_thread::sleep_for(10ms);
  const double detect_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("liveliness loss detected after %.2f s (lease %.1f s)\n", detect_s, kLease_s);
  RecordProperty("detect_s", std::to_string(detect_s));
  EXPECT_LT(detect_s, kLease_s + 1.0);
}

// Pins: a worker that joins mid-batch gets work.
TEST(Cluster, LateJoinerGetsWork) {
  const int domain = 103;
  auto tasks = short_flights(24, 0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "late", test_cluster(), expected_samples);
  WorkerProcess a(kWorkerExe, domain, "early", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));
  std::unique_ptr<WorkerProcess> late;
  bool late_ready = false;
  const auto got = eval.evaluate(tasks, [&](const EvalOutcome&, std::size_t done, std::size_t) {
    if (done != 1) return;
    // Hold the batch (no dispatch happens during a progress callback) until the
    // late worker is matched, so work is certainly left for it however fast
    // the early worker flies.
    late = std::make_unique<WorkerProcess>(kWorkerExe, domain, "late", 1, kLease_s, kLogDir);
    const auto end = std::chrono::steady_clock::now() + 20s;
    while (!(late_ready = eval.ready_workers() >= 2) && std::chrono::steady_clock::now() < end)
      std::this_thread::sleep_for(20ms);
  });
  ASSERT_TRUE(late_ready) << "the late worker was not ready within 20 s; see " << late->log();
  expect_identical(got, want);
  int by_late = 0;
  for (auto& o : got) by_late += o.worker == "late";
  EXPECT_GT(by_late, 0) << "the late joiner got no work";
}

// Pins: SIGTERM makes a worker finish or hand back its tasks and exit 0; no task is lost.
TEST(Cluster, SigtermHandsBackAndExitsZero) {
  ShmCleaner cleaner;
  const int domain = 104;
  auto tasks = short_flights(12, 0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "term", test_cluster(), expected_samples);
  WorkerProcess a(kWorkerExe, domain, "leaver", 2, kLease_s, kLogDir);
  WorkerProcess b(kWorkerExe, domain, "stayer", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 2));
  bool sent = false;
  const auto got = eval.evaluate(tasks, [&](const EvalOutcome&, std::size_t done, std::size_t) {
    if (done == 3 && !sent) {
      a.signal(SIGTERM);
      sent = true;
    }
  });
  expect_identical(got, want);
  EXPECT_EQ(a.wait_exit(20s), 0) << "see " << a.log();
  EXPECT_TRUE(b.running());
}

// Pins: a SIGTERMed worker hands back the tasks queued ahead (--prefetch) at
// once, finishes its running flight and exits 0; every task still completes,
// identical, on the other worker, none waiting for a deadline.
TEST(Cluster, SigtermHandsBackQueuedTasks) {
  ShmCleaner cleaner;
  const int domain = 112;
  // Flights of 1200 s (about 100 ms each, not the 1-2 ms of the 20 s ones), so
  // that a queue of tasks is still there when the signal lands, and the run
  // lasts several of the worker's heartbeats: a busy worker's status (which
  // says how many tasks it holds) refreshes only at its heartbeat, lease / 3.
  auto tasks = short_flights(24, 0, 1200.0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "term-queue", test_cluster(), expected_samples);
  WorkerProcess a({kWorkerExe, "--domain", std::to_string(domain), "--name", "queuer", "--slots", "1", "--prefetch",
                   "3", "--lease", std::to_string(kLease_s)},
                  kLogDir, "queuer");
  WorkerProcess b(kWorkerExe, domain, "keeper", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 2));
  bool sent = false;
  const auto got = eval.evaluate(tasks, [&](const EvalOutcome&, std::size_t done, std::size_t) {
    // SIGTERM once the queuer says it holds 3 tasks (1 flying, 2 queued), so
    // that it has queued tasks to hand back however the machine is loaded
    // (sent at the second result, it sometimes held none).
    if (done >= 2 && !sent && eval.tasks_held_by("queuer") >= 3) {
      a.signal(SIGTERM);
      sent = true;
    }
  });
  expect_identical(got, want);
  ASSERT_TRUE(sent) << "the queuer never said it held 3 tasks; see " << a.log();
  ASSERT_EQ(a.wait_exit(20s), 0) << "see " << a.log();
  // The worker logs how many queued tasks it handed back.
  std::ifstream log(a.log());
  std::string line;
  int queued_back = -1;
  while (std::getline(log, line))
    if (auto p = line.find("stopping: handing back "); p != std::string::npos)
      queued_back = std::atoi(line.c_str() + p + std::strlen("stopping: handing back "));
  ASSERT_GE(queued_back, 1) << "no queued task at SIGTERM; see " << a.log();
  const auto c = eval.counters();
  EXPECT_GE(c.handed_back, static_cast<std::uint64_t>(queued_back));
  EXPECT_GE(c.redispatched, c.handed_back);
  EXPECT_EQ(c.accepted, tasks.size());
  EXPECT_EQ(c.timeouts, 0u) << "a handed-back task waited for its deadline";
  int by_queuer = 0;
  for (auto& o : got) by_queuer += o.worker == "queuer";
  EXPECT_GE(by_queuer, 1);
  EXPECT_TRUE(b.running());
}

// Pins: a worker sent more tasks than it has places (in one sample) takes them
// in order and hands the surplus back with RESULT_HANDED_BACK (raw DDS, no evaluator).
TEST(Cluster, SurplusTasksAreHandedBack) {
  const int domain = 105;
  WorkerProcess w(kWorkerExe, domain, "small", 1, kLease_s, kLogDir);
  pdds::Participant p(settings(domain));
  auto* writer = p.publisher().create_datawriter(&p.tasks_topic(), pdds::writer_qos(pdds::TopicKind::tasks, p.publisher()));
  struct Counter : eprosima::fastdds::dds::DataReaderListener {
    std::mutex m;
    std::map<int, int> by_status;
    std::vector<std::uint64_t> handed_back;  // task ids, in the order received
    void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
      idl::FlightResults sample;
      eprosima::fastdds::dds::SampleInfo info;
      while (pdds::ok(r->take_next_sample(&sample, &info)))
        if (info.valid_data) {
          std::lock_guard l(m);
          for (const auto& res : sample.results()) {
            by_status[res.status()]++;
            if (res.status() == idl::RESULT_HANDED_BACK) handed_back.push_back(res.task_id());
          }
        }
    }
  } counter;
  auto* reader = p.subscriber().create_datareader(&p.results_topic(), pdds::reader_qos(pdds::TopicKind::results, p.subscriber()), &counter);
  ASSERT_TRUE(writer && reader);
  p.enable();
  // Wait until the worker's task reader and result writer matched ours.
  eprosima::fastdds::dds::PublicationMatchedStatus pm;
  eprosima::fastdds::dds::SubscriptionMatchedStatus sm;
  const auto t0 = std::chrono::steady_clock::now();
  do {
    std::this_thread::sleep_for(50ms);
    writer->get_publication_matched_status(pm);
    reader->get_subscription_matched_status(sm);
  } while ((pm.current_count < 1 || sm.current_count < 1) && std::chrono::steady_clock::now() - t0 < 20s);
  ASSERT_GE(pm.current_count, 1);
  // Four tasks in one sample; flights of 1200 s (a quarter of a second of work
  // each): the worker fills its two places (1 slot, prefetch 1 until it has
  // measured a flight) with the first two and hands back the last two at once.
  auto tasks = short_flights(4, 0, 1200.0);
  idl::FlightTasks sample;
  sample.worker_id("small");
  for (auto& t : tasks) {
    idl::FlightTask task;
    task.run_id("surplus");
    task.task_id(t.task_id);
    task.worker_id("small");
    task.attempt(1);
    task.spec(to_idl(t.spec));
    sample.tasks().push_back(task);
  }
  ASSERT_TRUE(writer->write(&sample));
  const auto t1 = std::chrono::steady_clock::now();
  for (;;) {
    {
      std::lock_guard l(counter.m);
      int total = 0;
      for (auto& [s, n] : counter.by_status) total += n;
      if (total >= 4 || std::chrono::steady_clock::now() - t1 > 20s) break;
    }
    std::this_thread::sleep_for(20ms);
  }
  std::lock_guard l(counter.m);
  EXPECT_EQ(counter.by_status[idl::RESULT_OK], 2);
  EXPECT_EQ(counter.by_status[idl::RESULT_HANDED_BACK], 2);
  EXPECT_EQ(counter.handed_back, (std::vector<std::uint64_t>{tasks[2].task_id, tasks[3].task_id}));
}

// Pins: short flights travel several to a sample both ways (idl/flight.idl
// FlightTasks, FlightResults), and the results are still bit-identical to
// in-process ones. A worker with 1 slot and 7 queue places gets the whole
// batch of 8 in the coordinator's first sample; it holds back the results of
// flights shorter than 10 ms while more are queued, so fewer than 8 samples
// come back. The flights have 2 s of flocking (about 0.5 ms each; a 20-s one
// took 16 ms under ASan, and then each result went alone, as it should).
TEST(Cluster, ShortFlightsTravelSeveralToASample) {
  const int domain = 115;
  const auto tasks = short_flights(8, 0, 2.0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "bundles", test_cluster(), expected_samples);
  WorkerProcess w({kWorkerExe, "--domain", std::to_string(domain), "--name", "bundler", "--slots", "1", "--prefetch",
                   "7", "--lease", std::to_string(kLease_s)},
                  kLogDir, "bundler");
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));
  const auto got = eval.evaluate(tasks, nullptr);
  expect_identical(got, want);
  const auto c = eval.counters();
  EXPECT_EQ(c.task_samples, 1u) << "the 8 tasks in one sample";
  EXPECT_EQ(c.accepted, 8u);
  EXPECT_GE(c.result_samples, 1u);
  EXPECT_LT(c.result_samples, 8u) << "results held back and sent together";
  EXPECT_EQ(c.duplicates + c.dropped_unknown + c.dropped_malformed + c.handed_back, 0u);
}

// Pins: --prefetch auto (the default) starts at 1 and deepens once the worker
// has measured short flights (1.2 ms each: ceil(20 ms / flight), at most 16
// per slot), and the next batch is still identical to in-process.
TEST(Cluster, AutoPrefetchDeepensForShortFlights) {
  const int domain = 116;
  auto tasks = short_flights(8, 0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "auto", test_cluster(), expected_samples);
  // The worker's statuses, as a monitor reads them.
  pdds::Participant watcher(settings(domain));
  struct Statuses : eprosima::fastdds::dds::DataReaderListener {
    std::mutex m;
    std::vector<std::uint32_t> prefetch;  // of every status of worker "deep", in order
    void on_data_available(eprosima::fastdds::dds::DataReader* r) override {
      idl::WorkerStatus s;
      eprosima::fastdds::dds::SampleInfo info;
      while (pdds::ok(r->take_next_sample(&s, &info)))
        if (info.valid_data && s.worker_id() == "deep") {
          std::lock_guard l(m);
          prefetch.push_back(s.prefetch());
        }
    }
    std::uint32_t last() {
      std::lock_guard l(m);
      return prefetch.empty() ? 0 : prefetch.back();
    }
  } statuses;
  auto* reader = watcher.subscriber().create_datareader(
      &watcher.workers_topic(), pdds::reader_qos(pdds::TopicKind::workers, watcher.subscriber()), &statuses);
  ASSERT_NE(reader, nullptr);
  watcher.enable();
  WorkerProcess w(kWorkerExe, domain, "deep", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));
  for (int i = 0; i < 200 && statuses.last() == 0; ++i) std::this_thread::sleep_for(25ms);
  EXPECT_EQ(statuses.last(), 1u) << "before any flight";
  expect_identical(eval.evaluate(tasks, nullptr), want);
  // A status follows the batch (a slot freed) and a heartbeat every lease/3.
  for (int i = 0; i < 200 && statuses.last() <= 1; ++i) std::this_thread::sleep_for(25ms);
  EXPECT_GT(statuses.last(), 1u) << "deeper after short flights";
  EXPECT_LE(statuses.last(), 16u) << "at most 16 per slot";
  for (auto& t : tasks) t.task_id += 100;
  expect_identical(eval.evaluate(tasks, nullptr), want);
}

// Pins: a rogue results publisher (unknown tasks, NaN stats, duplicates) changes nothing and is counted.
TEST(Cluster, RogueResultsAreDroppedAndCounted) {
  const int domain = 106;
  // Flights of 1200 s (about 100 ms each): the batch lasts long enough for the
  // spam below to hit tasks still in flight. With 20 s flights the whole batch
  // could finish before the first NaN result arrived (no malformed drop, 1 in
  // a full suite after the scale merge made dispatch faster).
  auto tasks = short_flights(8, 0, 1200.0);
  const auto want = local_reference(tasks);
  DdsEvaluator eval(settings(domain), "rogue", test_cluster(), expected_samples);
  WorkerProcess w(kWorkerExe, domain, "honest", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));

  pdds::Participant rogue(settings(domain));
  auto* writer = rogue.publisher().create_datawriter(&rogue.results_topic(),
                                                     pdds::writer_qos(pdds::TopicKind::results, rogue.publisher()));
  ASSERT_NE(writer, nullptr);
  rogue.enable();
  eprosima::fastdds::dds::PublicationMatchedStatus matched;
  for (int i = 0; i < 400 && matched.current_count < 1; ++i) {  // until it matched the evaluator's reader
    std::this_thread::sleep_for(50ms);
    writer->get_publication_matched_status(matched);
  }
  ASSERT_GE(matched.current_count, 1);
  auto fake = [&](std::uint64_t task_id, bool nan, const std::string& worker) {
    FlightResult r = want[0].result;
    if (nan) r.stats.alignment_mean = std::numeric_limits<double>::quiet_NaN();
    idl::FlightResult w = to_idl(r);
    w.run_id("rogue");
    w.task_id(task_id);
    w.attempt(1);
    w.worker_id(worker);
    w.status(idl::RESULT_OK);
    return w;
  };
  // A FlightResults sample of `worker` holding `results`.
  auto sample = [](const std::string& worker, std::vector<idl::FlightResult> results) {
    idl::FlightResults s;
    s.worker_id(worker);
    s.results(std::move(results));
    return s;
  };
  std::atomic<bool> go{true};
  std::thread spam([&] {
    std::uint64_t n = 0;
    while (go.load()) {
      auto a = sample("rogue", {fake(100000 + n, false, "rogue")});  // unknown task
      auto bc = sample("honest", {fake(n % 8, true, "honest"),      // NaN stats, claiming the honest worker
                                  fake(n % 8, false, "rogue")});    // not the assignee
      writer->write(&a);
      writer->write(&bc);
      ++n;
      std::this_thread::sleep_for(20ms);
    }
  });
  const auto got = eval.evaluate(tasks, nullptr);
  go = false;
  spam.join();
  // Duplicates: results for tasks already finished.
  for (std::uint64_t i = 0; i < 8; ++i) {
    auto d = sample("honest", {fake(i, false, "honest")});
    writer->write(&d);
  }
  std::this_thread::sleep_for(500ms);
  expect_identical(got, want);
  const auto c = eval.counters();
  EXPECT_GT(c.dropped_unknown, 0u);
  EXPECT_GT(c.dropped_malformed, 0u);
  EXPECT_GE(c.duplicates, 8u);
  EXPECT_EQ(c.accepted, 8u);
  EXPECT_EQ(c.workers_banned, 0u) << "a spoofed worker id must not get the honest worker banned";
}

// Pins: two runs (different run ids) sharing one pool both finish with correct results.
TEST(Cluster, TwoRunsShareOnePool) {
  const int domain = 107;
  auto tasks_a = short_flights(10, 0, 20.0, 7);
  auto tasks_b = short_flights(10, 0, 20.0, 9);  // same task ids, other run
  const auto want_a = local_reference(tasks_a);
  const auto want_b = local_reference(tasks_b);
  WorkerProcess w1(kWorkerExe, domain, "pool1", 1, kLease_s, kLogDir);
  WorkerProcess w2(kWorkerExe, domain, "pool2", 1, kLease_s, kLogDir);
  DdsEvaluator a(settings(domain), "run-a", test_cluster(), expected_samples);
  DdsEvaluator b(settings(domain), "run-b", test_cluster(), expected_samples);
  ASSERT_TRUE(a.wait_for_workers(20s, 2));
  ASSERT_TRUE(b.wait_for_workers(20s, 2));
  std::vector<EvalOutcome> got_b;
  std::thread tb([&] { got_b = b.evaluate(tasks_b, nullptr); });
  const auto got_a = a.evaluate(tasks_a, nullptr);
  tb.join();
  expect_identical(got_a, want_a);
  expect_identical(got_b, want_b);
  EXPECT_GT(a.counters().dropped_other_run + b.counters().dropped_other_run, 0u);
}

// Pins: an invalid spec yields an error result naming the problem; the worker stays up and keeps working.
TEST(Cluster, InvalidSpecGivesErrorAndWorkerStaysUp) {
  const int domain = 108;
  auto tasks = short_flights(3, 0);
  tasks[1].spec.observation_hz = -1;  // from_idl rejects it on the worker
  DdsEvaluator eval(settings(domain), "invalid", test_cluster(), expected_samples);
  WorkerProcess w(kWorkerExe, domain, "judge", 1, kLease_s, kLogDir);
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));
  const auto got = eval.evaluate(tasks, nullptr);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].result.status, FlightStatus::ok);
  EXPECT_EQ(got[2].result.status, FlightStatus::ok);
  EXPECT_EQ(got[1].result.status, FlightStatus::error);
  EXPECT_NE(got[1].result.error.find("observation_hz"), std::string::npos) << got[1].result.error;
  EXPECT_EQ(got[1].attempts, 3);
  EXPECT_TRUE(w.running());
  auto more = short_flights(2, 10);
  const auto again = eval.evaluate(more, nullptr);
  for (auto& o : again) EXPECT_EQ(o.result.status, FlightStatus::ok);
}

// Pins: deploy/fastdds/loopback.xml works: a coordinator and a worker given it discover each other.
TEST(Cluster, LoopbackProfileDiscovers) {
  const int domain = 109;
  const std::string profile = std::string(PRIVFLOCK_SOURCE_DIR) + "/deploy/fastdds/loopback.xml";
  auto tasks = short_flights(2, 0);
  const auto want = local_reference(tasks);
  auto s = settings(domain);
  s.profile = profile;
  DdsEvaluator eval(s, "profile", test_cluster(), expected_samples);
  WorkerProcess w({kWorkerExe, "--domain", std::to_string(domain), "--name", "xml", "--slots", "1", "--profile", profile},
                  kLogDir, "xml");
  ASSERT_TRUE(eval.wait_for_workers(20s, 1));
  expect_identical(eval.evaluate(tasks, nullptr), want);
}

// Pins: a worker survives a coordinator that goes away, and serves the next one.
TEST(Cluster, WorkerServesACoordinatorThatComesAndGoes) {
  const int domain = 110;
  auto tasks = short_flights(3, 0);
  const auto want = local_reference(tasks);
  WorkerProcess w(kWorkerExe, domain, "steady", 1, kLease_s, kLogDir);
  for (int round = 0; round < 2; ++round) {
    DdsEvaluator eval(settings(domain), "comes-and-goes-" + std::to_string(round), test_cluster(), expected_samples);
    ASSERT_TRUE(eval.wait_for_workers(20s, 1)) << "round " << round;
    expect_identical(eval.evaluate(tasks, nullptr), want);
  }
  EXPECT_TRUE(w.running());
}

// Pins: run progress is TRANSIENT_LOCAL: a reader that joins after the publication still gets the latest state.
TEST(Cluster, ProgressReachesALateMonitor) {
  const int domain = 111;
  ProgressPublisher progress(settings(domain), "progress-run");
  idl::RunProgress p;
  p.generation(3);
  p.flights_done(41);
  ASSERT_TRUE(progress.publish(p));
  p.flights_done(42);
  ASSERT_TRUE(progress.publish(p));
  pdds::Participant monitor(settings(domain));
  auto* reader = monitor.subscriber().create_datareader(
      &monitor.progress_topic(), pdds::reader_qos(pdds::TopicKind::progress, monitor.subscriber()));
  ASSERT_NE(reader, nullptr);
  monitor.enable();
  idl::RunProgress got;
  eprosima::fastdds::dds::SampleInfo info;
  bool received = false;
  for (int i = 0; i < 200 && !received; ++i) {
    std::this_thread::sleep_for(25ms);
    while (pdds::ok(reader->take_next_sample(&got, &info)))
      if (info.valid_data) received = true;
  }
  ASSERT_TRUE(received);
  EXPECT_EQ(got.run_id(), "progress-run");
  EXPECT_EQ(got.flights_done(), 42u);
  EXPECT_EQ(got.generation(), 3u);
}
