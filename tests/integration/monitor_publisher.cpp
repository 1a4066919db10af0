// flock-test-publisher: a stand-in coordinator (and optionally fake workers)
// for flock-monitor's process tests. Publishes RunProgress for each --run the
// way ProgressPublisher does (same topic and writer QoS), and WorkerStatus for
// --workers fake workers the way flock-worker does (heartbeat every period).
// Generation 0 is pretraining; with --step S the run advances one generation
// every S seconds and ends in PHASE_DONE. SIGINT/SIGTERM: dispose, exit 0.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <string>
#include <thread>
#include <vector>

#include <CLI/CLI.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <privflock_idl/status.h>

#include "common/cli.hpp"
#include "common/dds.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
std::atomic<bool> g_stop{false};
extern "C" void on_stop(int) { g_stop.store(true); }

struct Options {
  int domain = 150;
  std::vector<std::string> runs;
  std::string name = "fake-experiment";
  unsigned generation = 3;
  unsigned generations_total = 8;
  unsigned population = 10;
  double step_s = 0;
  int workers = 0;
  double period_s = 0.5;
  double duration_s = 0;
  int wait_readers = 0;  // start only once this many progress readers matched
};

privflock::idl::RunProgress progress_of(const Options& o, const std::string& run, unsigned gen, std::size_t salt) {
  privflock::idl::RunProgress p;
  p.run_id(run);
  p.experiment_name(o.name);
  const bool done = gen > o.generations_total;
  p.phase(gen == 0 ? privflock::idl::PHASE_PRETRAINING : done ? privflock::idl::PHASE_DONE
                                                              : privflock::idl::PHASE_EVOLVING);
  const unsigned current = done ? o.generations_total : gen;
  p.generation(current);
  p.generations_total(o.generations_total);
  // Like the coordinator: history entry g is generation g (0 = the initial
  // population); while generation g evolves, generations 0..g-1 are in it.
  const unsigned entries = gen == 0 ? 0 : done ? o.generations_total + 1 : gen;
  p.flights_total(static_cast<unsigned long long>(o.generations_total + 1) * o.population);
  p.flights_done(static_cast<unsigned long long>(entries) * o.population);
  p.flights_per_s(2.5);
  p.eta_s(done ? 0.0 : 12.0 * (o.generations_total + 1 - entries));
  std::vector<double> f, y;
  for (unsigned g = 0; g < entries; ++g) {
    f.push_back(1.0 / (g + 1 + salt));
    y.push_back(0.8 / (g + 1 + salt));
  }
  p.best_flocking_history(f);
  p.best_genetic_history(y);
  p.best_flocking_loss(f.empty() ? NAN : f.back());
  p.best_genetic_loss(y.empty() ? NAN : y.back());
  p.best_privacy_loss(0.7);
  p.discriminator_loss(1.1);
  p.discriminator_accuracy(0.6);
  p.discriminator_held_out_accuracy(entries == 0 ? NAN : 0.35);  // unknown until generation 0 is judged
  p.coordinator_host("test-host");
  privflock::dds::set_key(p);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  CLI::App app{"flock-test-publisher: fake run progress and workers for flock-monitor tests"};
  app.add_option("--domain", o.domain, "DDS domain")->check(CLI::Range(0, 232));
  app.add_option("--run", o.runs, "Run id to publish (repeatable)")->required();
  app.add_option("--name", o.name, "Experiment name of every run");
  app.add_option("--generation", o.generation, "Current generation at start (0 = pretraining)");
  app.add_option("--generations-total", o.generations_total, "Generations in the run");
  app.add_option("--population", o.population, "Flights per generation");
  app.add_option("--step", o.step_s, "Seconds per generation (0 = stay)");
  app.add_option("--workers", o.workers, "Fake workers to publish (fake-w1, ...)");
  app.add_option("--period", o.period_s, "Republish / heartbeat period (s)");
  app.add_option("--duration", o.duration_s, "Exit after this many seconds (0 = at a signal)");
  app.add_option("--wait-readers", o.wait_readers,
                 "Start publishing only once this many progress readers matched (at most 30 s)");
  if (const int code = privflock::parse_command_line(app, argc, argv); code >= 0) return code;
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);

  privflock::dds::Participant part(privflock::dds::ParticipantSettings{o.domain, "", 3.0, "flock-test-publisher", ""});
  auto& pub = part.publisher();
  auto* progress = pub.create_datawriter(&part.progress_topic(),
                                         privflock::dds::writer_qos(privflock::dds::TopicKind::progress, pub));
  fdds::DataWriter* workers = nullptr;
  if (o.workers > 0)
    workers = pub.create_datawriter(&part.workers_topic(),
                                    privflock::dds::writer_qos(privflock::dds::TopicKind::workers, pub));
  if (!progress || (o.workers > 0 && !workers)) {
    std::fprintf(stderr, "cannot create writers\n");
    return 1;
  }
  part.enable();
  // Tests that must see the very first sample wait for their monitors here,
  // however long discovery takes on a loaded machine.
  for (int i = 0; i < 3000 && !g_stop.load(); ++i) {
    fdds::PublicationMatchedStatus st;
    progress->get_publication_matched_status(st);
    if (st.current_count >= o.wait_readers) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  const auto start = std::chrono::steady_clock::now();
  std::uint64_t seq = 0;
  while (!g_stop.load()) {
    const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (o.duration_s > 0 && t >= o.duration_s) break;
    const unsigned gen = o.generation + (o.step_s > 0 ? static_cast<unsigned>(t / o.step_s) : 0u);
    for (std::size_t i = 0; i < o.runs.size(); ++i) {
      auto p = progress_of(o, o.runs[i], std::min(gen, o.generations_total + 1), i);
      progress->write(&p);
    }
    ++seq;
    for (int w = 1; w <= o.workers; ++w) {
      privflock::idl::WorkerStatus s;
      s.worker_id("fake-w" + std::to_string(w));
      s.host("fake-host");
      s.pid(static_cast<std::uint32_t>(getpid()));
      s.version("test");
      s.slots(2);
      s.busy(1);
      s.free_slots(1);
      s.flights_done(seq);
      s.flights_per_s(1.0);
      s.state(privflock::idl::WORKER_BUSY);
      s.sequence_number(seq);
      privflock::dds::set_key(s);
      workers->write(&s);
    }
    std::this_thread::sleep_for(std::chrono::duration<double>(o.period_s));
  }
  for (auto& run : o.runs) {
    privflock::idl::RunProgress key;
    key.run_id(run);
    privflock::dds::set_key(key);
    progress->dispose(&key, fdds::HANDLE_NIL);
  }
  progress->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
  return 0;
}
