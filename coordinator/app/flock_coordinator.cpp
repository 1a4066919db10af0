// flock-coordinator: runs a co-optimisation from an experiment file (see
// README.md "flock-coordinator"). Exit codes: 0 done, 1 runtime failure,
// 2 bad command line or experiment file, 130 stopped by a signal (resumable).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/dds.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/cluster/dds_evaluator.hpp"
#include "coordinator/cluster/local_evaluator.hpp"
#include "coordinator/cluster/progress_publisher.hpp"
#include "coordinator/run/progress_display.hpp"
#include "coordinator/run/run_directory.hpp"
#include "coordinator/run/run_loop.hpp"
#include "coordinator/cluster/worker_spawner.hpp"
#include "worker/simulator.hpp"

namespace fs = std::filesystem;
using namespace privflock;

namespace {

std::string default_out_dir(const Experiment& e) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + e.name + "-" + stamp;
}

// Blocks SIGINT/SIGTERM in every thread (construct it before any thread
// starts: threads inherit the mask) and handles them on one thread, which asks
// the attached evaluator to stop. A second signal exits at once.
class SignalStopper {
 public:
  SignalStopper() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    // A shell starts background jobs with SIGINT ignored, and an ignored signal
    // is discarded before sigwait() can see it: restore the default first.
    std::signal(SIGINT, SIG_DFL);
    std::signal(SIGTERM, SIG_DFL);
    pthread_sigmask(SIG_BLOCK, &set_, nullptr);
    thread_ = std::thread([this] {
      int sig = 0;
      while (sigwait(&set_, &sig) == 0) {
        if (done_.load()) return;
        if (stopping_.exchange(true)) {
          std::fprintf(stderr, "\nsecond signal: exiting now (the last checkpoint is intact)\n");
          std::_Exit(130);
        }
        std::fprintf(stderr, "\nstopping: abandoning the flights in progress ...\n");
        if (Evaluator* ev = evaluator_.load()) ev->request_stop();
      }
    });
  }
  ~SignalStopper() {
    done_.store(true);
    pthread_kill(thread_.native_handle(), SIGTERM);
    thread_.join();
  }
  bool stopping() const { return stopping_.load(); }
  // The evaluator to stop; a signal that came earlier stops it at once.
  void attach(Evaluator* ev) {
    evaluator_.store(ev);
    if (ev && stopping_.load()) ev->request_stop();
  }

 private:
  sigset_t set_{};
  std::thread thread_;
  std::atomic<bool> done_{false}, stopping_{false};
  std::atomic<Evaluator*> evaluator_{nullptr};
};

// The run's id on DDS: the run directory's name and a hash of its absolute
// path, so a resumed run keeps its id and two directories never share one.
std::string run_id_for(const std::string& dir) {
  const fs::path abs = fs::absolute(dir).lexically_normal();
  std::string name = abs.filename().string();
  if (name.empty()) name = "run";
  for (char& c : name)
    if (c == '\'' || c == '"') c = '_';
  return name + "-" + fnv1a_hex(abs.string()).substr(0, 8);
}

idl::RunPhase phase_of(const std::string& phase) {
  if (phase == "pretrain") return idl::PHASE_PRETRAINING;
  if (phase == "gen") return idl::PHASE_EVOLVING;
  if (phase == "done") return idl::PHASE_DONE;
  return idl::PHASE_STARTING;
}

idl::RunProgress to_progress(const RunStatus& st, const Experiment& exp, const std::string& host) {
  const ProgressSnapshot& p = st.snapshot;
  idl::RunProgress r;
  r.experiment_name(exp.name);
  r.phase(phase_of(p.phase));
  r.generation(static_cast<std::uint32_t>(p.generation));
  r.generations_total(static_cast<std::uint32_t>(p.generations_total));
  r.batch_done(static_cast<std::uint32_t>(p.batch_done));
  r.batch_total(static_cast<std::uint32_t>(p.batch_total));
  r.flights_done(p.flights_done);
  r.flights_total(p.flights_total);
  r.flights_failed(st.flights_failed);
  r.flights_per_s(st.flights_per_s);
  r.best_flocking_loss(p.best_flocking);
  r.best_genetic_loss(p.best_genetic);
  r.best_privacy_loss(st.best_privacy);
  r.discriminator_loss(st.discriminator_loss);
  r.discriminator_accuracy(p.accuracy);
  r.eta_s(p.eta_s);
  r.coordinator_host(host);
  r.best_flocking_history(st.best_flocking_history);
  r.best_genetic_history(st.best_genetic_history);
  return r;
}

std::string fmt_score(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", j[key].get<double>());
  return buf;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "flock-coordinator: co-optimises flocking controllers against a leader-identifying discriminator.\n"
      "Runs pretraining, then the genetic algorithm's generations, writing everything to a run directory\n"
      "(experiment.json, flights.jsonl, generations.jsonl, pretrain.json, discriminator.bin, checkpoint/,\n"
      "champions/*.csv, summary.json). A run killed at any point continues with --resume."};
  std::string experiment_path, out_dir, resume_dir, log_level = "info";
  int local_threads = 0;
  app.add_option("experiment", experiment_path, "Experiment file (JSON; see docs/experiment-file.md)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", out_dir, "Run directory to create (default: runs/NAME-YYYYmmdd-HHMMSS)");
  app.add_option("--resume", resume_dir,
                 "Continue the run in this directory from its last checkpoint (same experiment file)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--local-threads", local_threads,
                 "Flights run in-process on this many threads (default: one per core)")
      ->check(CLI::Range(0, 4096));
  bool use_workers = false;
  int spawn_workers = 0, worker_slots = 1;
  std::optional<int> domain;
  std::string profile, worker_exe;
  app.add_flag(
      "--workers", use_workers,
      "Run flights on the flock-worker pool of the DDS domain (waits, saying so, while no worker is there)");
  app.add_option("--spawn-workers", spawn_workers,
                 "Start N local flock-worker processes (loopback-only transports unless --profile) and run on "
                 "them over DDS; they are stopped at the end. Implies --workers")
      ->check(CLI::Range(1, 1024));
  int min_workers = 1;
  app.add_option("--min-workers", min_workers,
                 "With --workers: start only once this many workers are ready (default 1; workers may still "
                 "join and leave afterwards)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--worker-slots", worker_slots, "Slots (threads) of each spawned worker (default 1)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--domain", domain,
                 "DDS domain (default: FLOCK_DOMAIN, else the experiment's cluster.domain, 73)")
      ->check(CLI::Range(0, 232));
  app.add_option("--profile", profile,
                 "Fast DDS XML profiles file (default: the experiment's cluster.profile, else "
                 "FASTRTPS_DEFAULT_PROFILES_FILE, else loopback-only transports)")
      ->check(CLI::ExistingFile);
  app.add_option("--worker-exe", worker_exe, "flock-worker executable for --spawn-workers (default: next to this one)");
  app.add_option("--log-level", log_level, "Log level: trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.get_formatter()->column_width(28);
  CLI11_PARSE(app, argc, argv);
  if (!out_dir.empty() && !resume_dir.empty()) {
    std::cerr << "flock-coordinator: give either --out (a new run) or --resume (an existing one), not both\n";
    return 2;
  }
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");

  Experiment exp;
  try {
    exp = load_experiment(experiment_path);
  } catch (const ConfigError& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 2;
  }

  const bool resuming = !resume_dir.empty();
  const std::string dir = resuming ? resume_dir : (out_dir.empty() ? default_out_dir(exp) : out_dir);
  const std::string ckpt_path = dir + "/checkpoint/state.ckpt";
  if (!resuming && fs::exists(ckpt_path)) {
    std::cerr << "flock-coordinator: " << dir << " already holds a run (" << ckpt_path
              << "); continue it with --resume " << dir << " or choose another --out\n";
    return 2;
  }

  SignalStopper stopper;
  try {
    std::optional<CheckpointFile> checkpoint;
    LogOffsets offsets{};
    if (resuming && fs::exists(ckpt_path)) {
      checkpoint = decode_checkpoint(read_file(ckpt_path), ckpt_path);
      const auto& o = checkpoint->state.at("offsets");
      offsets = {o.at("flights").get<std::int64_t>(), o.at("generations").get<std::int64_t>(),
                 o.at("timings").get<std::int64_t>()};
    } else if (resuming) {
      spdlog::warn("{} has no checkpoint yet: starting the run there from the beginning", dir);
    }
    // A fresh run, or a resume, cuts the logs back to what the checkpoint covers.
    RunDirectory run_dir(dir, &offsets);
    const bool dds_mode = use_workers || spawn_workers > 0;
    std::unique_ptr<WorkerSpawner> spawner;
    std::unique_ptr<Evaluator> evaluator_owner;
    std::unique_ptr<ProgressPublisher> publisher;
    DdsEvaluator* dds_evaluator = nullptr;
    const std::string run_id = run_id_for(dir);
    if (dds_mode) {
      privflock::dds::ParticipantSettings ps;
      ps.domain = privflock::dds::resolve_domain(domain, exp.cluster.domain);
      ps.profile = profile.empty() ? exp.cluster.profile : profile;
      ps.lease_s = exp.cluster.lease_s;
      ps.name = "flock-coordinator " + run_id;
      if (spawn_workers > 0) {
        SpawnSettings ss;
        ss.executable = worker_exe.empty() ? find_worker_executable() : worker_exe;
        ss.count = spawn_workers;
        ss.slots = worker_slots;
        ss.domain = ps.domain;
        ss.profile = ps.profile;
        ss.lease_s = exp.cluster.lease_s;
        ss.name_prefix = "local-" + std::to_string(::getpid());
        ss.log_dir = dir + "/workers";
        spawner = std::make_unique<WorkerSpawner>(ss);
      }
      auto pool = std::make_unique<DdsEvaluator>(
          ps, run_id, exp.cluster, [](const FlightSpec& spec) {
            try {
              return make_schedule(spec).observation_samples;
            } catch (const ConfigError&) {
              return -1;  // the worker reports the bad spec as an error result
            }
          });
      dds_evaluator = pool.get();
      publisher = std::make_unique<ProgressPublisher>(pool->participant(), run_id);
      // Every endpoint exists now: announce at once, so monitors and workers
      // match well before the first flight (dds::Participant starts disabled).
      pool->participant().enable();
      evaluator_owner = std::move(pool);
      spdlog::info("run id {} on DDS domain {}", run_id, ps.domain);
    } else {
      evaluator_owner = std::make_unique<LocalEvaluator>(local_threads);
    }
    Evaluator& evaluator = *evaluator_owner;
    // From here a signal stops the evaluator (also while waiting for workers).
    stopper.attach(&evaluator);
    // Detach before the evaluator goes, whichever way this scope is left.
    const std::unique_ptr<SignalStopper, void (*)(SignalStopper*)> detach(&stopper,
                                                                         [](SignalStopper* s) { s->attach(nullptr); });
    ProgressDisplay display(ProgressDisplay::stderr_is_tty());
    RunLoop loop(exp, run_dir, evaluator, display);
    char hostname[256] = {};
    ::gethostname(hostname, sizeof hostname - 1);
    if (publisher) {
      loop.add_status_listener([&, host = std::string(hostname)](const RunStatus& st) {
        publisher->publish(to_progress(st, exp, host));
      });
    }
    if (dds_evaluator) {
      const int want = spawner ? std::max(spawn_workers, min_workers) : min_workers;
      if (want > 1 || spawner) {
        // Spawned workers are ours: give them 30 s. Otherwise wait as long as it takes (Ctrl-C stops).
        const auto limit = spawner ? std::chrono::duration<double>(30) : std::chrono::duration<double>(1e9);
        if (!dds_evaluator->wait_for_workers(limit, want)) {
          if (stopper.stopping()) {
            std::cerr << "flock-coordinator: stopped while waiting for workers; nothing was run\n";
            return 130;
          }
          spdlog::warn("only {} of {} workers ready after 30 s; starting anyway", dds_evaluator->ready_workers(), want);
        }
      }
    }
    if (checkpoint) {
      loop.restore(*checkpoint);
      spdlog::info("resuming {} from its last checkpoint (stage {})", dir,
                   checkpoint->state.at("stage").get<std::string>());
    }
    spdlog::info("run \"{}\" in {}, flights on {}", exp.name, dir, evaluator.describe());
    nlohmann::json summary;
    try {
      summary = loop.run();
    } catch (const EvaluationStopped&) {
      display.finish();
      std::cerr << "flock-coordinator: stopped. The last checkpoint is in " << ckpt_path
                << "; continue with:\n  flock-coordinator " << experiment_path << " --resume " << dir << "\n";
      return 130;
    }
    if (publisher) {
      RunStatus done;
      done.snapshot.phase = "done";
      done.snapshot.generation = exp.ga.generations;
      done.snapshot.generations_total = exp.ga.generations;
      done.snapshot.flights_done = summary.value("flights_done", 0ull);
      done.snapshot.flights_total = done.snapshot.flights_done;
      done.snapshot.best_flocking = summary["champion_min_F"].is_object() ? summary["champion_min_F"].value("F", 0.0) : 0.0;
      done.snapshot.best_genetic = summary["champion_min_Y"].is_object() ? summary["champion_min_Y"].value("Y", 0.0) : 0.0;
      done.snapshot.accuracy = summary["discriminator"].value("accuracy", 0.0);
      done.snapshot.eta_s = 0;
      publisher->publish(to_progress(done, exp, hostname));
    }
    std::cout << "run directory: " << dir << "\n"
              << "champion (min F): F " << fmt_score(summary["champion_min_F"], "F") << ", P "
              << fmt_score(summary["champion_min_F"], "P") << ", Y " << fmt_score(summary["champion_min_F"], "Y")
              << "\n"
              << "champion (min Y): F " << fmt_score(summary["champion_min_Y"], "F") << ", P "
              << fmt_score(summary["champion_min_Y"], "P") << ", Y " << fmt_score(summary["champion_min_Y"], "Y")
              << "\n"
              << "discriminator accuracy: " << fmt_score(summary["discriminator"], "accuracy") << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 1;
  }
}
