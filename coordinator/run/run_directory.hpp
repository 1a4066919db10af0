// The run directory (docs/design.md "The run directory and checkpoints"):
//   experiment.json     resolved experiment, every key
//   flights.jsonl       one line per flight (appended, synced)
//   generations.jsonl   one line per generation; deterministic content only
//   timings.jsonl       one line per generation: wall-clock timings
//   pretrain.json       pretraining report
//   discriminator.bin   the current discriminator weights
//   pretrained.bin      the discriminator's weights when pretraining ended
//   checkpoint/state.ckpt  the last checkpoint (atomic)
//   champions/*.csv     full-rate re-simulations of the champions
//   summary.json        written at the end
// Timings live apart from generations.jsonl so that two runs of one experiment
// produce byte-identical generations.jsonl files.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "common/atomic_file.hpp"

namespace privflock {

// What the append logs held when a checkpoint was taken (sizes and digests).
struct LogOffsets {
  AppendLog::Mark flights;
  AppendLog::Mark generations;
  AppendLog::Mark timings;
};

class RunDirectory {
 public:
  // Creates `dir` (and champions/, checkpoint/) if needed and opens the logs.
  // With `resume_offsets`, every log must start with what they describe and
  // is cut back to it (check_logs first to refuse before anything changes).
  // Throws std::runtime_error naming the path on any I/O failure or mismatch.
  RunDirectory(std::string dir, const LogOffsets* resume_offsets);

  const std::string& dir() const { return dir_; }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::string checkpoint_path() const { return path("checkpoint/state.ckpt"); }

  void append_flight(const nlohmann::json& line) { flights_->append(line.dump()); }
  void append_generation(const nlohmann::json& line) { generations_->append(line.dump()); }
  void append_timing(const nlohmann::json& line) { timings_->append(line.dump()); }
  LogOffsets offsets() const { return {flights_->mark(), generations_->mark(), timings_->mark()}; }

  // Throws std::runtime_error, changing nothing, unless the logs in `dir`
  // start with what `offsets` describes.
  static void check_logs(const std::string& dir, const LogOffsets& offsets);

  // Atomic whole-file writes relative to the run directory.
  void write_json(const std::string& name, const nlohmann::json& j) const;
  void write_bytes(const std::string& name, const std::string& bytes) const;

 private:
  std::string dir_;
  std::unique_ptr<AppendLog> flights_, generations_, timings_;
};

}  // namespace privflock
