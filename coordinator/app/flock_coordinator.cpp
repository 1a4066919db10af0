// flock-coordinator: runs a co-optimisation from an experiment file (see
// README.md "flock-coordinator"). Exit codes: 0 done, 1 runtime failure,
// 2 bad command line or experiment file, 130 stopped by a signal (resumable).
#include <sys/resource.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "common/dds_security.hpp"
#include "coordinator/app/coordinator_options.hpp"
#include "coordinator/app/flight_pool.hpp"
#include "coordinator/app/run_identity.hpp"
#include "coordinator/app/run_start.hpp"
#include "coordinator/app/signal_stopper.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/run/progress_display.hpp"
#include "coordinator/run/run_checkpoint.hpp"
#include "coordinator/run/run_directory.hpp"
#include "coordinator/run/run_loop.hpp"

namespace fs = std::filesystem;
using namespace privflock;

namespace {

std::string fmt_score(const nlohmann::json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4f", j[key].get<double>());
  return buf;
}

void print_summary(const std::string& dir, const nlohmann::json& summary) {
  auto champion = [&](const char* key) {
    const nlohmann::json& c = summary[key];
    return "F " + fmt_score(c, "F") + ", P " + fmt_score(c, "P") + ", Y " + fmt_score(c, "Y");
  };
  std::cout << "run directory: " << dir << "\n"
            << "champion (min F): " << champion("champion_min_F") << "\n"
            << "champion (min Y): " << champion("champion_min_Y") << "\n"
            << "discriminator accuracy: " << fmt_score(summary["discriminator"], "accuracy") << "\n";
}

// This process's own CPU time and peak memory, without its spawned workers
// (tests/bench/scale_bench.sh reads the line).
void log_own_usage() {
  rusage u{};
  if (::getrusage(RUSAGE_SELF, &u) != 0) return;
  const double user_s = static_cast<double>(u.ru_utime.tv_sec) + static_cast<double>(u.ru_utime.tv_usec) * 1e-6;
  const double sys_s = static_cast<double>(u.ru_stime.tv_sec) + static_cast<double>(u.ru_stime.tv_usec) * 1e-6;
  spdlog::info("coordinator process: CPU {:.2f} s (user {:.2f} s + system {:.2f} s), peak RSS {:.1f} MB",
               user_s + sys_s, user_s, sys_s, static_cast<double>(u.ru_maxrss) / 1024.0);
}

// What to say when the run stopped before its end (exit 130).
void print_stopped(const CoordinatorOptions& o, const RunDirectory& run_dir) {
  if (fs::exists(run_dir.checkpoint_path())) {
    std::cerr << "flock-coordinator: stopped. The last checkpoint is in " << run_dir.checkpoint_path()
              << "; continue with:\n";
  } else {
    std::cerr << "flock-coordinator: stopped before the first checkpoint (nothing to continue from yet); "
                 "start it again from the beginning with:\n";
  }
  std::cerr << "  flock-coordinator " << o.experiment_path << " --resume " << run_dir.dir() << "\n";
}

// Runs the experiment as `start` says and returns the exit code. Throws on
// runtime failures.
int run(const CoordinatorOptions& o, const Experiment& exp, const RunStart& start, SignalStopper& stopper) {
  RunDirectory run_dir(start.dir, start.checkpoint || start.fresh_start_in_place ? &start.logs : nullptr);
  FlightPool pool = make_flight_pool(o, exp, start.dir, run_id_for(start.dir));
  // From here a signal stops the evaluator (also while waiting for workers);
  // detach before the evaluator goes, whichever way this scope is left.
  stopper.attach(pool.evaluator.get());
  const std::unique_ptr<SignalStopper, void (*)(SignalStopper*)> detach(&stopper,
                                                                       [](SignalStopper* s) { s->attach(nullptr); });
  auto workers_failed = [&] {
    const std::string why = pool.watch ? pool.watch->failure() : "";
    if (!why.empty()) std::cerr << "flock-coordinator: " << why << "\n";
    return !why.empty();
  };
  ProgressDisplay display(ProgressDisplay::stderr_is_tty());
  RunLoop loop(exp, run_dir, *pool.evaluator, display);
  if (pool.publisher) {
    char hostname[256] = {};
    ::gethostname(hostname, sizeof hostname - 1);
    loop.add_status_listener([&, host = std::string(hostname)](const RunStatus& st) {
      pool.publisher->publish(to_progress(st, exp, host));
    });
    // Visible while it waits for workers, with the calibration digest they must match.
    pool.publisher->publish(starting_progress(exp, hostname));
  }
  if (!wait_for_workers(pool, o, stopper)) {
    if (workers_failed()) return 1;
    std::cerr << "flock-coordinator: stopped while waiting for workers; nothing was run\n";
    return 130;
  }
  if (start.checkpoint) {
    loop.restore(*start.checkpoint);
    spdlog::info("resuming {} from its last checkpoint (phase {})", start.dir,
                 to_string(checkpoint_phase(*start.checkpoint)));
  }
  spdlog::info("run \"{}\" in {}, flights on {}", exp.name, start.dir, pool.evaluator->describe());
  nlohmann::json summary;
  try {
    summary = loop.run();
  } catch (const EvaluationStopped&) {
    display.finish();
    if (workers_failed()) return 1;
    print_stopped(o, run_dir);
    return 130;
  }
  print_summary(start.dir, summary);
  log_own_usage();
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CoordinatorOptions o;
  if (const auto code = parse_coordinator_options(argc, argv, o)) return *code;
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");

  Experiment exp;
  RunStart start;
  try {
    exp = load_experiment(o.experiment_path);
    start = plan_run_start(o, exp);
  } catch (const ConfigError& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 2;
  } catch (const StartRefused& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 1;
  }
  SignalStopper stopper;
  try {
    return run(o, exp, start, stopper);
  } catch (const privflock::dds::SecurityError& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 1;
  }
}
