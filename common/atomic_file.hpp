// Crash-safe file output: whole files replaced atomically, and append-only
// logs whose every line is on disk once append() returns.
#pragma once

#include <cstdint>
#include <cstdio>
#include <string>
#include <string_view>

namespace privflock {

// Writes `bytes` to `path` atomically: a temporary file in the same folder,
// fsync, rename over `path`, fsync of the folder. After a crash `path` holds
// either the old or the new content, never a mix. Throws std::runtime_error
// naming the path and errno text on failure.
void write_file_atomic(const std::string& path, std::string_view bytes);

// Reads a whole file; throws std::runtime_error naming the path on failure.
std::string read_file(const std::string& path);

// An append-only text log (e.g. flights.jsonl). Each append() writes one line,
// flushes and fdatasyncs it. Not thread-safe.
class AppendLog {
 public:
  // Opens (creating) `path`. With truncate_to >= 0 the file is first cut to
  // that many bytes (resume: drop lines written after the last checkpoint).
  explicit AppendLog(const std::string& path, std::int64_t truncate_to = -1);
  ~AppendLog();
  AppendLog(const AppendLog&) = delete;
  AppendLog& operator=(const AppendLog&) = delete;

  // Appends `line` and a newline, durably.
  void append(std::string_view line);
  // Current size in bytes (what a checkpoint records).
  std::int64_t size() const { return size_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::int64_t size_ = 0;
};

}  // namespace privflock
