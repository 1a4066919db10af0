#include "coordinator/app/coordinator_options.hpp"

#include <iostream>

#include <CLI/CLI.hpp>

#include "common/cli.hpp"
#include "common/dds_security.hpp"

namespace privflock {

std::optional<int> parse_coordinator_options(int argc, char** argv, CoordinatorOptions& o) {
  CLI::App app{
      "flock-coordinator: co-optimises flocking controllers against a leader-identifying discriminator.\n"
      "Runs pretraining, then the genetic algorithm's generations, writing everything to a run directory\n"
      "(experiment.json, flights.jsonl, generations.jsonl, pretrain.json, discriminator.bin, checkpoint/,\n"
      "champions/*.csv, summary.json). A run killed at any point continues with --resume."};
  app.add_option("experiment", o.experiment_path, "Experiment file (JSON; see docs/experiment-file.md)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--out", o.out_dir, "Run directory to create (default: runs/NAME-YYYYmmdd-HHMMSS)");
  app.add_option("--resume", o.resume_dir,
                 "Continue the run in this directory from its last checkpoint (same experiment file)")
      ->check(CLI::ExistingDirectory);
  app.add_option("--local-threads", o.local_threads,
                 "Flights run in-process on this many threads (default: one per core)")
      ->check(CLI::Range(0, 4096));
  app.add_flag(
      "--workers", o.use_workers,
      "Run flights on the flock-worker pool of the DDS domain (waits, saying so, while no worker is there)");
  app.add_option("--spawn-workers", o.spawn_workers,
                 "Start N local flock-worker processes (loopback-only transports unless --profile) and run on "
                 "them over DDS, once all are ready (at most max(30 s, 1 s per worker), then with those there); "
                 "they are stopped at the end. Implies --workers")
      ->check(CLI::Range(1, 1024));
  app.add_option("--min-workers", o.min_workers,
                 "With --workers: start only once this many workers are ready (default 1; workers may still "
                 "join and leave afterwards)")
      ->check(CLI::Range(1, 100000));
  app.add_option("--worker-slots", o.worker_slots, "Slots (threads) of each spawned worker (default 1)")
      ->check(CLI::Range(1, 1024));
  app.add_option("--domain", o.domain, "DDS domain (default: FLOCK_DOMAIN, else the experiment's cluster.domain, 73)")
      ->check(CLI::Range(0, 232));
  app.add_option("--profile", o.profile,
                 "Fast DDS XML profiles file (default: the experiment's cluster.profile, else "
                 "FASTRTPS_DEFAULT_PROFILES_FILE, else loopback-only transports)")
      ->check(CLI::ExistingFile);
  app.add_option("--security", o.security,
                 "DDS Security: this coordinator's folder made by deploy/security/make-pki.sh (identity_ca.pem, "
                 "cert.pem, key.pem, permissions_ca.pem, governance.p7s, permissions.p7s); every worker and monitor "
                 "must use security too. Bad or expired files are refused (exit 2). Not with a Discovery Server");
  app.add_option("--worker-security", o.worker_security,
                 "With --spawn-workers and --security: the folder of a worker node (make-pki.sh nodes/worker-N) "
                 "that the spawned workers use");
  app.add_option("--worker-exe", o.worker_exe,
                 "flock-worker executable for --spawn-workers (default: next to this one)");
  app.add_option("--log-level", o.log_level, "Log level: trace, debug, info, warn, error")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error"}));
  app.get_formatter()->column_width(28);
  if (const int code = parse_command_line(app, argc, argv); code >= 0) return code;
  if (!o.out_dir.empty() && !o.resume_dir.empty()) {
    std::cerr << "flock-coordinator: give either --out (a new run) or --resume (an existing one), not both\n";
    return 2;
  }
  if (!o.security.empty() && !o.dds()) {
    std::cerr << "flock-coordinator: --security is for runs over DDS (--workers or --spawn-workers); an "
                 "in-process run joins no domain\n";
    return 2;
  }
  if (!o.security.empty() && o.spawn_workers > 0 && o.worker_security.empty()) {
    std::cerr << "flock-coordinator: --spawn-workers with --security needs --worker-security DIR (a worker node's "
                 "folder: the coordinator's own certificate may not publish results)\n";
    return 2;
  }
  if (!o.worker_security.empty() && (o.security.empty() || o.spawn_workers == 0)) {
    std::cerr << "flock-coordinator: --worker-security is for --spawn-workers with --security\n";
    return 2;
  }
  for (const std::string* dir : {&o.security, &o.worker_security}) {
    if (dir->empty()) continue;
    try {
      dds::check_security_dir(*dir);
    } catch (const dds::SecurityError& e) {
      std::cerr << "flock-coordinator: " << e.what() << "\n";
      return 2;
    }
  }
  return std::nullopt;
}

}  // namespace privflock
