// DDS cluster benchmarks (run through tests/netns-run.sh; `make bench` does):
// - flights/s through DdsEvaluator with 2 local workers x 1 slot vs LocalEvaluator
//   with 2 threads, same flights (target: DDS >= 95% of local);
// - dispatch round trip of a trivial flight (1 s of flight), median and p99
//   (target: median < 2 ms), next to the bare simulation time of that flight;
// - ingest: ok results/s the coordinator accepts from a synthetic worker process
//   answering every task at once with a 26 KB result (target >= 2,000/s).
// - DDS Security (issue 14): the same flights alternately on a plain pool and on
//   a secure pool (deploy/security/make-pki.sh PKI, made at the first use in
//   BENCH_PKI or /tmp/privflock-bench-pki), secure_vs_plain = plain time /
//   secure time (target >= 0.90 at the paper's 180 s flights), and the round
//   trip of a trivial flight on both, alternately.
// `bench_dds --fake-worker DOMAIN` is that synthetic worker.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>

#include <unistd.h>

#include <benchmark/benchmark.h>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <privflock_idl/flight.h>
#include <privflock_idl/status.h>
#include <spdlog/spdlog.h>

#include "coordinator/cluster/dds_evaluator.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "tests/integration/cluster_fixture.hpp"
#include "worker/calibration.hpp"

using namespace privflock;
using namespace privflock::testing;
using namespace std::chrono_literals;
namespace pdds = privflock::dds;
namespace fdds = eprosima::fastdds::dds;

namespace {

// BENCH_WORKER_EXE overrides the flock-worker binary (e.g. an older build, for a side-by-side run).
const std::string kWorkerExe = std::getenv("BENCH_WORKER_EXE") ? std::getenv("BENCH_WORKER_EXE") : FLOCK_WORKER_EXE;
const std::string kLogDir = "/tmp/privflock-bench-logs";
// BENCH_DOMAIN moves the benchmark domains (default 121..126) to D..D+5.
const int kDomainBase = std::getenv("BENCH_DOMAIN") ? std::atoi(std::getenv("BENCH_DOMAIN")) : 121;
std::string g_self;  // this binary, for the fake worker

ClusterConfig bench_cluster() {
  ClusterConfig c;
  c.lease_s = 3;
  c.task_timeout_min_s = 60;
  return c;
}

pdds::ParticipantSettings settings(int domain) {
  pdds::ParticipantSettings s;
  s.domain = domain;
  s.name = "bench coordinator";
  return s;
}

// The PKI of the secure benchmarks: BENCH_PKI, else made once in /tmp/privflock-bench-pki.
std::string bench_pki() {
  static const std::string dir = [] {
    const char* env = std::getenv("BENCH_PKI");
    std::string d = env && *env ? env : "/tmp/privflock-bench-pki";
    // BENCH_PKI_ARGS: more make-pki.sh options (e.g. --data-protection NONE); the
    // governance is rewritten with them on every start.
    const char* extra = std::getenv("BENCH_PKI_ARGS");
    const std::string cmd = std::string(PRIVFLOCK_SOURCE_DIR) + "/deploy/security/make-pki.sh " + d +
                            " --coordinators 1 --workers 2 " + (extra ? extra : "") + " > /dev/null";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("make-pki.sh failed: " + cmd);
    return d;
  }();
  return dir;
}

// A node's folder in the bench PKI.
std::string bench_node(const std::string& node) { return bench_pki() + "/nodes/" + node; }

pdds::ParticipantSettings secure_settings(int domain) {
  pdds::ParticipantSettings s = settings(domain);
  s.security = bench_node("coordinator-1");
  return s;
}

// One flock-worker x 1 slot; BENCH_PREFETCH=K passes --prefetch K (unset: the worker's default);
// `security` = its --security folder ("" = plain).
std::unique_ptr<WorkerProcess> bench_worker(int domain, const std::string& name, const std::string& security = "") {
  std::vector<std::string> args{kWorkerExe, "--domain", std::to_string(domain), "--name", name, "--slots", "1",
                                "--lease", "3"};
  if (!security.empty()) {
    args.push_back("--security");
    args.push_back(security);
  }
  if (const char* k = std::getenv("BENCH_PREFETCH"); k && *k) {
    args.push_back("--prefetch");
    args.push_back(k);
  }
  return std::make_unique<WorkerProcess>(args, kLogDir, name);
}

std::uint64_t g_task_id = 1;  // unique task ids across iterations

std::vector<EvalTask> renumbered(std::vector<EvalTask> tasks) {
  for (auto& t : tasks) t.task_id = g_task_id++;
  return tasks;
}

// range(0): flocking seconds of each flight (20 = the test flights, 180 = the paper's).
// Batches of 16 flights (8 at 180 s); BENCH_BATCH=N flies N per batch instead.
std::vector<EvalTask> throughput_flights(const benchmark::State& state) {
  const double flocking_s = static_cast<double>(state.range(0));
  const char* batch = std::getenv("BENCH_BATCH");
  const int n = batch && *batch ? std::max(1, std::atoi(batch)) : flocking_s > 60 ? 8 : 16;
  auto tasks = short_flights(n, 0, flocking_s);
  for (auto& t : tasks) t.spec.flight.settle_s = flocking_s > 60 ? 60.0 : 5.0;
  return tasks;
}

// CPU seconds (user + system) process `pid` (0: this one) has used so far.
double cpu_s(pid_t pid = 0) {
  std::ifstream in(pid == 0 ? std::string("/proc/self/stat") : "/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const auto close = text.rfind(')');  // the command name may hold spaces
  if (close == std::string::npos) return 0;
  std::istringstream rest(text.substr(close + 2));
  std::string field;
  double utime = 0, stime = 0;
  for (int i = 3; i <= 15 && rest >> field; ++i) {
    if (i == 14) utime = std::stod(field);
    if (i == 15) stime = std::stod(field);
  }
  return (utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

void BM_Flights_Local2Threads(benchmark::State& state) {
  const auto tasks = throughput_flights(state);
  LocalEvaluator local(2);
  const double c0 = cpu_s();
  for (auto _ : state) benchmark::DoNotOptimize(local.evaluate(tasks, nullptr));
  const double flights = static_cast<double>(state.iterations() * tasks.size());
  state.counters["flights_per_s"] = benchmark::Counter(flights, benchmark::Counter::kIsRate);
  state.counters["cpu_ms_per_flight"] = (cpu_s() - c0) * 1e3 / flights;  // the whole process
}

void BM_Flights_Dds2Workers(benchmark::State& state) {
  const int domain = kDomainBase;
  const auto tasks = throughput_flights(state);
  DdsEvaluator eval(settings(domain), "bench-flights", bench_cluster(), expected_samples);
  auto a = bench_worker(domain, "bench-a"), b = bench_worker(domain, "bench-b");
  if (!eval.wait_for_workers(30s, 2)) state.SkipWithError("workers did not join");
  const double c0 = cpu_s(), a0 = cpu_s(a->pid()), b0 = cpu_s(b->pid());
  for (auto _ : state) benchmark::DoNotOptimize(eval.evaluate(renumbered(tasks), nullptr));
  const double flights = static_cast<double>(state.iterations() * tasks.size());
  state.counters["flights_per_s"] = benchmark::Counter(flights, benchmark::Counter::kIsRate);
  // CPU per flight: the workers together, and this process (the coordinator side).
  state.counters["cpu_ms_per_flight"] = (cpu_s(a->pid()) - a0 + cpu_s(b->pid()) - b0) * 1e3 / flights;
  state.counters["coord_cpu_ms_per_flight"] = (cpu_s() - c0) * 1e3 / flights;
  // Samples on the wire per flight, each way (several flights travel in one; warm-up and joins included).
  state.counters["task_samples_per_flight"] = static_cast<double>(eval.counters().task_samples) / flights;
  state.counters["result_samples_per_flight"] = static_cast<double>(eval.counters().result_samples) / flights;
}

// The two side by side: every iteration flies the same batch in-process (2
// threads) and then over DDS (2 workers x 1 slot), so slow phases of a shared
// machine hit both alike. dds_vs_local = in-process time / DDS time (the
// throughput ratio; the target is >= 0.95).
void BM_Flights_DdsVsLocal(benchmark::State& state) {
  const int domain = kDomainBase;
  const auto tasks = throughput_flights(state);
  LocalEvaluator local(2);
  DdsEvaluator eval(settings(domain), "bench-pair", bench_cluster(), expected_samples);
  auto a = bench_worker(domain, "bench-pair-a"), b = bench_worker(domain, "bench-pair-b");
  if (!eval.wait_for_workers(30s, 2)) state.SkipWithError("workers did not join");
  eval.evaluate(renumbered(tasks), nullptr);  // warm up both
  local.evaluate(tasks, nullptr);
  double local_s = 0, dds_s = 0, local_cpu_s = 0, coord_cpu_s = 0;
  const double a0 = cpu_s(a->pid()), b0 = cpu_s(b->pid());
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_s();
    benchmark::DoNotOptimize(local.evaluate(tasks, nullptr));
    const auto t1 = std::chrono::steady_clock::now();
    const double c1 = cpu_s();
    benchmark::DoNotOptimize(eval.evaluate(renumbered(tasks), nullptr));
    const auto t2 = std::chrono::steady_clock::now();
    local_cpu_s += c1 - c0;
    coord_cpu_s += cpu_s() - c1;
    local_s += std::chrono::duration<double>(t1 - t0).count();
    dds_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t0).count());
  }
  const double flights = static_cast<double>(state.iterations() * tasks.size());
  const double workers_cpu_s = cpu_s(a->pid()) - a0 + cpu_s(b->pid()) - b0;
  state.counters["local_flights_per_s"] = flights / local_s;
  state.counters["dds_flights_per_s"] = flights / dds_s;
  state.counters["dds_vs_local"] = local_s / dds_s;
  // CPU per flight (ms): in-process; over DDS the workers' and the coordinator's.
  // On a machine whose cores are all busy (shared, or a full pool) throughput
  // goes as CPU per flight, so their ratio is the load-independent figure.
  state.counters["local_cpu_ms"] = local_cpu_s * 1e3 / flights;
  state.counters["worker_cpu_ms"] = workers_cpu_s * 1e3 / flights;
  state.counters["coord_cpu_ms"] = coord_cpu_s * 1e3 / flights;
  state.counters["dds_vs_local_cpu"] = local_cpu_s / (workers_cpu_s + coord_cpu_s);
}

std::vector<EvalTask> trivial_flight() {
  auto tasks = short_flights(1, 0, 1.0);
  tasks[0].spec.flight.climb_s = 0;
  tasks[0].spec.flight.random_velocity_s = 0;
  tasks[0].spec.flight.settle_s = 0.5;
  return tasks;
}

void report_percentiles(benchmark::State& state, std::vector<double>& ms) {
  std::sort(ms.begin(), ms.end());
  if (ms.empty()) return;
  state.counters["median_ms"] = ms[ms.size() / 2];
  state.counters["p99_ms"] = ms[std::min(ms.size() - 1, ms.size() * 99 / 100)];
}

void BM_Simulate_TrivialFlight(benchmark::State& state) {
  const auto tasks = trivial_flight();
  std::vector<double> ms;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(simulate_flight(tasks[0].spec));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  report_percentiles(state, ms);
}

void BM_RoundTrip_TrivialFlight(benchmark::State& state) {
  const int domain = kDomainBase + 1;
  const auto tasks = trivial_flight();
  DdsEvaluator eval(settings(domain), "bench-rtt", bench_cluster(), expected_samples);
  auto w = bench_worker(domain, "bench-rtt");
  if (!eval.wait_for_workers(30s, 1)) state.SkipWithError("worker did not join");
  for (int i = 0; i < 20; ++i) eval.evaluate(renumbered(tasks), nullptr);  // warm up
  std::vector<double> ms;
  for (auto _ : state) {
    auto batch = renumbered(tasks);
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(eval.evaluate(batch, nullptr));
    ms.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  report_percentiles(state, ms);
}

// ---- DDS Security ----

// The same batch alternately on a plain pool and on a secure pool (2 workers x
// 1 slot each, one pool idle while the other flies). secure_vs_plain = plain
// time / secure time: the throughput ratio (target >= 0.90 at 180 s).
void BM_Flights_SecureVsPlain(benchmark::State& state) {
  const int plain_domain = kDomainBase + 3, secure_domain = kDomainBase + 4;
  const auto tasks = throughput_flights(state);
  DdsEvaluator plain(settings(plain_domain), "bench-plain", bench_cluster(), expected_samples);
  DdsEvaluator secure(secure_settings(secure_domain), "bench-secure", bench_cluster(), expected_samples);
  auto a = bench_worker(plain_domain, "bench-plain-a"), b = bench_worker(plain_domain, "bench-plain-b");
  auto sa = bench_worker(secure_domain, "bench-secure-a", bench_node("worker-1"));
  auto sb = bench_worker(secure_domain, "bench-secure-b", bench_node("worker-2"));
  if (!plain.wait_for_workers(30s, 2) || !secure.wait_for_workers(30s, 2)) state.SkipWithError("workers did not join");
  plain.evaluate(renumbered(tasks), nullptr);  // warm up both
  secure.evaluate(renumbered(tasks), nullptr);
  double plain_s = 0, secure_s = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(plain.evaluate(renumbered(tasks), nullptr));
    const auto t1 = std::chrono::steady_clock::now();
    benchmark::DoNotOptimize(secure.evaluate(renumbered(tasks), nullptr));
    const auto t2 = std::chrono::steady_clock::now();
    plain_s += std::chrono::duration<double>(t1 - t0).count();
    secure_s += std::chrono::duration<double>(t2 - t1).count();
    state.SetIterationTime(std::chrono::duration<double>(t2 - t0).count());
  }
  const double flights = static_cast<double>(state.iterations() * tasks.size());
  state.counters["plain_flights_per_s"] = flights / plain_s;
  state.counters["secure_flights_per_s"] = flights / secure_s;
  state.counters["secure_vs_plain"] = plain_s / secure_s;
}

// The round trip of a trivial flight, alternately on a plain and a secure
// worker: median and p99 of each.
void BM_RoundTrip_SecureVsPlain(benchmark::State& state) {
  const int plain_domain = kDomainBase + 1, secure_domain = kDomainBase + 5;
  const auto tasks = trivial_flight();
  DdsEvaluator plain(settings(plain_domain), "bench-rtt-plain", bench_cluster(), expected_samples);
  DdsEvaluator secure(secure_settings(secure_domain), "bench-rtt-secure", bench_cluster(), expected_samples);
  auto w = bench_worker(plain_domain, "bench-rtt-plain");
  auto sw = bench_worker(secure_domain, "bench-rtt-secure", bench_node("worker-1"));
  if (!plain.wait_for_workers(30s, 1) || !secure.wait_for_workers(30s, 1)) state.SkipWithError("workers did not join");
  for (int i = 0; i < 20; ++i) {  // warm up
    plain.evaluate(renumbered(tasks), nullptr);
    secure.evaluate(renumbered(tasks), nullptr);
  }
  std::vector<double> plain_ms, secure_ms;
  for (auto _ : state) {
    for (auto* ev : {&plain, &secure}) {
      auto batch = renumbered(tasks);
      const auto t0 = std::chrono::steady_clock::now();
      benchmark::DoNotOptimize(ev->evaluate(batch, nullptr));
      (ev == &plain ? plain_ms : secure_ms)
          .push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    }
  }
  for (auto* v : {&plain_ms, &secure_ms}) std::sort(v->begin(), v->end());
  if (plain_ms.empty()) return;
  const auto p99 = [](const std::vector<double>& v) { return v[std::min(v.size() - 1, v.size() * 99 / 100)]; };
  state.counters["plain_median_ms"] = plain_ms[plain_ms.size() / 2];
  state.counters["plain_p99_ms"] = p99(plain_ms);
  state.counters["secure_median_ms"] = secure_ms[secure_ms.size() / 2];
  state.counters["secure_p99_ms"] = p99(secure_ms);
}

// ---- ingest ----

constexpr int kFakeSlots = 64;

// Resident set size of this process (MB), to see that memory does not grow with results.
double rss_mb() {
  std::ifstream in("/proc/self/status");
  std::string key;
  while (in >> key)
    if (key == "VmRSS:") {
      double kb = 0;
      in >> kb;
      return kb / 1024.0;
    }
  return 0;
}
constexpr int kIngestSamples = 241;  // S for the default 3-minute flight: 241 x 9 x 3 floats = 26 KB

void BM_Ingest_26KB_Results(benchmark::State& state) {
  const int domain = kDomainBase + 2;
  const int batch_size = static_cast<int>(state.range(0));
  DdsEvaluator eval(settings(domain), "bench-ingest", bench_cluster(), kIngestSamples);
  WorkerProcess fake({g_self, "--fake-worker", std::to_string(domain)}, kLogDir, "fake-worker");
  if (!eval.wait_for_workers(30s, 1)) state.SkipWithError("fake worker did not join");
  auto tasks = short_flights(batch_size, 0);
  double results = 0;
  for (auto _ : state) {
    auto out = eval.evaluate(renumbered(tasks), [&](const EvalOutcome&, std::size_t done, std::size_t) {
      if (std::getenv("BENCH_VERBOSE") && done % 200 == 0) {
        auto c = eval.counters();
        spdlog::info("ingest: {} done, {} dispatched, {} dup, {} stale", done, c.dispatched, c.duplicates, c.stale);
      }
    });
    results += static_cast<double>(out.size());
  }
  state.counters["results_per_s"] = benchmark::Counter(results, benchmark::Counter::kIsRate);
  state.counters["MB_per_s"] = benchmark::Counter(results * kIngestSamples * 9 * 3 * 4 / 1e6, benchmark::Counter::kIsRate);
  state.counters["rss_MB"] = rss_mb();
  state.counters["dropped"] = static_cast<double>(eval.counters().dropped_malformed + eval.counters().dropped_unknown);
}

// The synthetic worker: advertises plenty of slots and answers every task at once.
class FakeWorker : public fdds::DataReaderListener {
 public:
  explicit FakeWorker(int domain) : p_(settings(domain)) {
    auto& pub = p_.publisher();
    status_ = pub.create_datawriter(&p_.workers_topic(), pdds::writer_qos(pdds::TopicKind::workers, pub));
    results_ = pub.create_datawriter(&p_.results_topic(), pdds::writer_qos(pdds::TopicKind::results, pub));
    auto& f = p_.worker_tasks_topic("fake");
    reader_ = p_.subscriber().create_datareader(&f, pdds::reader_qos(pdds::TopicKind::tasks, p_.subscriber()), this);
    FlightResult r;
    r.leader_id = 3;
    r.robots = 9;
    r.observation_samples = kIngestSamples;
    r.observations.assign(static_cast<std::size_t>(kIngestSamples) * 9 * 3, 1.5f);
    result_ = to_idl(r);
    result_.worker_id("fake");
    results_sample_.worker_id("fake");
    p_.enable();
  }
  void heartbeat() {
    idl::WorkerStatus s;
    s.worker_id("fake");
    s.slots(kFakeSlots);  // a big worker machine; the dispatcher keeps at most this many in flight
    s.free_slots(kFakeSlots);
    s.state(idl::WORKER_IDLE);
    s.calibration_digest(calibration().digest);  // or the coordinator refuses it
    s.sequence_number(++seq_);
    pdds::set_key(s);
    status_->write(&s);
  }
  void on_data_available(fdds::DataReader* r) override {
    idl::FlightTasks tasks;
    fdds::SampleInfo info;
    while (pdds::ok(r->take_next_sample(&tasks, &info))) {
      if (!info.valid_data) continue;
      for (const auto& t : tasks.tasks()) {  // one result per sample, as a worker of long flights
        result_.run_id(t.run_id());
        result_.task_id(t.task_id());
        result_.attempt(t.attempt());
        results_sample_.results().assign(1, result_);
        results_->write(&results_sample_);
      }
    }
    heartbeat();  // like a real worker: a status on every change
  }

 private:
  pdds::Participant p_;
  fdds::DataWriter* status_ = nullptr;
  fdds::DataWriter* results_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
  idl::FlightResult result_;
  idl::FlightResults results_sample_;
  std::atomic<std::uint64_t> seq_{0};
};

std::atomic<bool> g_fake_stop{false};

int run_fake_worker(int domain) {
  std::signal(SIGTERM, [](int) { g_fake_stop = true; });
  FakeWorker w(domain);
  while (!g_fake_stop) {
    w.heartbeat();
    std::this_thread::sleep_for(500ms);
  }
  return 0;
}

}  // namespace

BENCHMARK(BM_Flights_Local2Threads)->Arg(20)->Arg(180)->Unit(benchmark::kMillisecond)->MinTime(3)->UseRealTime();
BENCHMARK(BM_Flights_Dds2Workers)->Arg(20)->Arg(180)->Unit(benchmark::kMillisecond)->MinTime(3)->UseRealTime();
BENCHMARK(BM_Flights_DdsVsLocal)->Arg(20)->Arg(180)->Unit(benchmark::kMillisecond)->MinTime(6)->UseManualTime();
BENCHMARK(BM_Simulate_TrivialFlight)->Unit(benchmark::kMillisecond)->Iterations(200);
BENCHMARK(BM_RoundTrip_TrivialFlight)->Unit(benchmark::kMillisecond)->Iterations(300)->UseRealTime();
BENCHMARK(BM_Flights_SecureVsPlain)->Arg(20)->Arg(180)->Unit(benchmark::kMillisecond)->MinTime(6)->UseManualTime();
BENCHMARK(BM_RoundTrip_SecureVsPlain)->Unit(benchmark::kMillisecond)->Iterations(200)->UseRealTime();
BENCHMARK(BM_Ingest_26KB_Results)->Arg(2000)->Unit(benchmark::kMillisecond)->Iterations(48)->UseRealTime();

int main(int argc, char** argv) {
  g_self = argv[0];
  if (argc == 3 && std::strcmp(argv[1], "--fake-worker") == 0) return run_fake_worker(std::atoi(argv[2]));
  if (!std::getenv("BENCH_VERBOSE")) spdlog::set_level(spdlog::level::warn);  // keep the tables readable
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  clean_shm();
  return 0;
}
