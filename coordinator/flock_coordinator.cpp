// flock-coordinator: runs a co-optimisation from an experiment file (see
// README.md "flock-coordinator"). Exit codes: 0 done, 1 runtime failure,
// 2 bad command line or experiment file, 130 stopped by a signal (resumable).
#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <iostream>
#include <thread>

#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include "common/atomic_file.hpp"
#include "common/config.hpp"
#include "coordinator/checkpoint_file.hpp"
#include "coordinator/local_evaluator.hpp"
#include "coordinator/progress_display.hpp"
#include "coordinator/run_directory.hpp"
#include "coordinator/run_loop.hpp"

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
    LocalEvaluator evaluator(local_threads);
    ProgressDisplay display(ProgressDisplay::stderr_is_tty());
    RunLoop loop(exp, run_dir, evaluator, display);
    if (checkpoint) {
      loop.restore(*checkpoint);
      spdlog::info("resuming {} from its last checkpoint (stage {})", dir,
                   checkpoint->state.at("stage").get<std::string>());
    }
    spdlog::info("run \"{}\" in {}, flights on {}", exp.name, dir, evaluator.describe());
    stopper.attach(&evaluator);
    nlohmann::json summary;
    try {
      summary = loop.run();
    } catch (const EvaluationStopped&) {
      display.finish();
      std::cerr << "flock-coordinator: stopped. The last checkpoint is in " << ckpt_path
                << "; continue with:\n  flock-coordinator " << experiment_path << " --resume " << dir << "\n";
      stopper.attach(nullptr);
      return 130;
    }
    stopper.attach(nullptr);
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
