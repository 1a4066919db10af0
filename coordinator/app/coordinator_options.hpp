// flock-coordinator's command line (README.md "flock-coordinator").
#pragma once

#include <optional>
#include <string>

namespace privflock {

struct CoordinatorOptions {
  std::string experiment_path;  // the experiment file
  std::string out_dir;          // --out: a new run directory ("" = runs/NAME-date)
  std::string resume_dir;       // --resume: an existing run to continue
  std::string log_level = "info";
  int local_threads = 0;        // in-process threads (0 = one per core)
  bool use_workers = false;     // --workers: the DDS worker pool
  int spawn_workers = 0;        // --spawn-workers N local flock-worker processes
  int worker_slots = 1;         // --worker-slots of each spawned worker
  int min_workers = 1;          // start once this many workers are ready
  std::optional<int> domain;    // --domain (else FLOCK_DOMAIN, else cluster.domain)
  std::string profile;          // --profile (else cluster.profile, else the environment, else loopback)
  std::string worker_exe;       // --worker-exe for --spawn-workers
  std::string security;         // --security: this node's DDS Security folder ("" = plain DDS)
  std::string worker_security;  // --worker-security: the spawned workers' folder (needed with --security)

  bool resuming() const { return !resume_dir.empty(); }
  bool dds() const { return use_workers || spawn_workers > 0; }
};

// Parses the command line into `options`. Returns nullopt to go on, or the
// exit code to leave with (0 after --help; 2 after a command-line error, which
// it has printed, or for --out with --resume).
std::optional<int> parse_coordinator_options(int argc, char** argv, CoordinatorOptions& options);

}  // namespace privflock
