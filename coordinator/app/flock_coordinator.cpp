// flock-coordinator: runs a co-optimisation from an experiment file (see
// README.md "flock-coordinator"). Exit codes: 0 done, 1 runtime failure,
// 2 bad command line or experiment file, 130 stopped by a signal (resumable).
#include <unistd.h>

#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <memory>
#include <optional>

#include <spdlog/spdlog.h>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "coordinator/app/coordinator_options.hpp"
#include "coordinator/app/flight_pool.hpp"
#include "coordinator/app/run_identity.hpp"
#include "coordinator/app/signal_stopper.hpp"
#include "coordinator/files/checkpoint_file.hpp"
#include "coordinator/run/progress_display.hpp"
#include "coordinator/run/run_checkpoint.hpp"
#include "coordinator/run/run_directory.hpp"
#include "coordinator/run/run_loop.hpp"

namespace fs = std::filesystem;
using namespace privflock;

namespace {

std::string default_out_dir(const Experiment& e) {
  const std::time_t now = std::time(nullptr);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + e.name + "-" + stamp;
}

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

// Runs the experiment in `dir` (resuming from `checkpoint` when given) and
// returns the exit code. Throws on runtime failures.
int run(const CoordinatorOptions& o, const Experiment& exp, const std::string& dir,
        const std::optional<CheckpointFile>& checkpoint, SignalStopper& stopper) {
  // A fresh run, or a resume, cuts the logs back to what the checkpoint covers.
  const LogOffsets offsets = checkpoint ? checkpoint_log_offsets(*checkpoint) : LogOffsets{};
  RunDirectory run_dir(dir, &offsets);
  FlightPool pool = make_flight_pool(o, exp, dir, run_id_for(dir));
  // From here a signal stops the evaluator (also while waiting for workers);
  // detach before the evaluator goes, whichever way this scope is left.
  stopper.attach(pool.evaluator.get());
  const std::unique_ptr<SignalStopper, void (*)(SignalStopper*)> detach(&stopper,
                                                                       [](SignalStopper* s) { s->attach(nullptr); });
  ProgressDisplay display(ProgressDisplay::stderr_is_tty());
  RunLoop loop(exp, run_dir, *pool.evaluator, display);
  if (pool.publisher) {
    char hostname[256] = {};
    ::gethostname(hostname, sizeof hostname - 1);
    loop.add_status_listener([&, host = std::string(hostname)](const RunStatus& st) {
      pool.publisher->publish(to_progress(st, exp, host));
    });
  }
  if (!wait_for_workers(pool, o, stopper)) {
    std::cerr << "flock-coordinator: stopped while waiting for workers; nothing was run\n";
    return 130;
  }
  if (checkpoint) {
    loop.restore(*checkpoint);
    spdlog::info("resuming {} from its last checkpoint (phase {})", dir, to_string(checkpoint_phase(*checkpoint)));
  }
  spdlog::info("run \"{}\" in {}, flights on {}", exp.name, dir, pool.evaluator->describe());
  nlohmann::json summary;
  try {
    summary = loop.run();
  } catch (const EvaluationStopped&) {
    display.finish();
    std::cerr << "flock-coordinator: stopped. The last checkpoint is in " << run_dir.checkpoint_path()
              << "; continue with:\n  flock-coordinator " << o.experiment_path << " --resume " << dir << "\n";
    return 130;
  }
  print_summary(dir, summary);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CoordinatorOptions o;
  if (const auto code = parse_coordinator_options(argc, argv, o)) return *code;
  spdlog::set_level(spdlog::level::from_str(o.log_level));
  spdlog::set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%^%l%$] %v");

  Experiment exp;
  try {
    exp = load_experiment(o.experiment_path);
  } catch (const ConfigError& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 2;
  }
  const std::string dir = o.resuming() ? o.resume_dir : (o.out_dir.empty() ? default_out_dir(exp) : o.out_dir);
  const std::string ckpt_path = dir + "/checkpoint/state.ckpt";
  if (!o.resuming() && fs::exists(ckpt_path)) {
    std::cerr << "flock-coordinator: " << dir << " already holds a run (" << ckpt_path
              << "); continue it with --resume " << dir << " or choose another --out\n";
    return 2;
  }

  SignalStopper stopper;
  try {
    std::optional<CheckpointFile> checkpoint;
    if (o.resuming() && fs::exists(ckpt_path))
      checkpoint = decode_checkpoint(read_file(ckpt_path), ckpt_path);
    else if (o.resuming())
      spdlog::warn("{} has no checkpoint yet: starting the run there from the beginning", dir);
    return run(o, exp, dir, checkpoint, stopper);
  } catch (const std::exception& e) {
    std::cerr << "flock-coordinator: " << e.what() << "\n";
    return 1;
  }
}
