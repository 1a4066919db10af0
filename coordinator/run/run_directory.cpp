#include "coordinator/run/run_directory.hpp"

#include <filesystem>
#include <stdexcept>

namespace privflock {

RunDirectory::RunDirectory(std::string dir, const LogOffsets* resume) : dir_(std::move(dir)) {
  std::error_code ec;
  for (const char* sub : {"", "/champions", "/checkpoint"}) {
    std::filesystem::create_directories(dir_ + sub, ec);
    if (ec) throw std::runtime_error("cannot create run directory " + dir_ + sub + ": " + ec.message());
  }
  if (resume) check_logs(dir_, *resume);
  flights_ = std::make_unique<AppendLog>(path("flights.jsonl"), resume ? &resume->flights : nullptr);
  generations_ = std::make_unique<AppendLog>(path("generations.jsonl"), resume ? &resume->generations : nullptr);
  timings_ = std::make_unique<AppendLog>(path("timings.jsonl"), resume ? &resume->timings : nullptr);
}

void RunDirectory::check_logs(const std::string& dir, const LogOffsets& o) {
  AppendLog::check_prefix(dir + "/flights.jsonl", o.flights);
  AppendLog::check_prefix(dir + "/generations.jsonl", o.generations);
  AppendLog::check_prefix(dir + "/timings.jsonl", o.timings);
}

void RunDirectory::write_json(const std::string& name, const nlohmann::json& j) const {
  write_file_atomic(path(name), j.dump(2) + "\n");
}

void RunDirectory::write_bytes(const std::string& name, const std::string& bytes) const {
  write_file_atomic(path(name), bytes);
}

}  // namespace privflock
