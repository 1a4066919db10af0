#include "coordinator/app/run_start.hpp"

#include <filesystem>

#include <nlohmann/json.hpp>
#include <spdlog/spdlog.h>

#include "common/atomic_file.hpp"
#include "coordinator/run/run_checkpoint.hpp"

namespace privflock {

namespace fs = std::filesystem;

namespace {

constexpr std::size_t kMaxNameChars = 64;

bool safe_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' || c == '_' ||
         c == '-' || c == '+';
}

// A directory a new run may use: absent, or empty.
void check_new_run_dir(const std::string& dir) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (!fs::exists(st)) return;
  if (!fs::is_directory(st)) throw StartRefused(dir + " exists and is not a directory; choose another --out");
  if (fs::exists(dir + "/checkpoint/state.ckpt") || fs::exists(dir + "/experiment.json"))
    throw StartRefused(dir + " already holds a run; continue it with --resume " + dir + " or choose another --out");
  if (!fs::is_empty(dir, ec))
    throw StartRefused(dir + " exists and is not empty (it holds no privflock run); choose a new or empty --out");
}

RunStart plan_resume(const std::string& dir, const Experiment& exp) {
  RunStart start;
  start.dir = dir;
  const std::string ckpt = dir + "/checkpoint/state.ckpt";
  if (fs::exists(ckpt)) {
    start.checkpoint = decode_checkpoint(read_file(ckpt), ckpt);
    check_checkpoint_identity(*start.checkpoint, exp);
    start.logs = checkpoint_log_offsets(*start.checkpoint);
    RunDirectory::check_logs(dir, start.logs);
    return start;
  }
  const std::string recorded = dir + "/experiment.json";
  if (!fs::exists(recorded))
    throw StartRefused(dir + " holds no privflock run (no checkpoint/state.ckpt, no experiment.json); start a new run "
                       "with --out");
  nlohmann::json was;
  try {
    was = nlohmann::json::parse(read_file(recorded));
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(recorded + " is not the experiment this run was started with: " + e.what());
  }
  if (was != to_json(exp))
    throw std::runtime_error(dir + " was started with another experiment (its experiment.json differs from " +
                             exp.name + "'s); resume with that experiment file, or start a new run");
  start.fresh_start_in_place = true;  // logs cut back to nothing
  return start;
}

}  // namespace

std::string default_run_dir(const Experiment& exp, std::time_t now) {
  std::string name;
  for (char c : exp.name) {
    if (name.size() == kMaxNameChars) break;
    name += safe_char(c) ? c : '_';
  }
  if (name.empty()) name = "experiment";
  if (name[0] == '.' || name[0] == '-') name[0] = '_';
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", std::localtime(&now));
  return "runs/" + name + "-" + stamp;
}

RunStart plan_run_start(const CoordinatorOptions& o, const Experiment& exp) {
  if (o.resuming()) {
    RunStart start = plan_resume(o.resume_dir, exp);
    if (start.fresh_start_in_place)
      spdlog::warn("{} has no checkpoint yet: starting the run there from the beginning", start.dir);
    return start;
  }
  RunStart start;
  start.dir = o.out_dir.empty() ? default_run_dir(exp, std::time(nullptr)) : o.out_dir;
  check_new_run_dir(start.dir);
  return start;
}

}  // namespace privflock
