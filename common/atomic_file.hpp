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
// either the old or the new content, never a mix. `path` must be new or a
// regular file: a directory, symlink, FIFO, socket or device there is refused
// (never replaced). Throws std::runtime_error naming the path and the reason.
// Every output file of every privflock program goes through here.
void write_file_atomic(const std::string& path, std::string_view bytes);

// Throws std::runtime_error unless `path` is absent or a regular file (not a
// symlink): what may be written or replaced.
void check_output_path(const std::string& path);

// FNV-1a 64 over bytes, continuing from `state` (start with kFnvOffset).
inline constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ull;
std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t state = kFnvOffset);

// Reads a whole file; throws std::runtime_error naming the path on failure.
std::string read_file(const std::string& path);

// An append-only text log (e.g. flights.jsonl). Each append() writes one line,
// flushes and fdatasyncs it. It keeps the FNV-1a digest of its whole content,
// so a checkpoint can record what the log held. Not thread-safe.
class AppendLog {
 public:
  // What a log held: its size and the digest of those bytes.
  struct Mark {
    std::int64_t size = 0;
    std::uint64_t digest = kFnvOffset;
  };

  // Opens (creating) `path`, which must be a regular file if it exists. With
  // `resume_to`, the file must start with exactly the bytes `resume_to`
  // describes (same size prefix, same digest) and is cut back to them
  // (resume: drop lines written after the last checkpoint); otherwise the
  // constructor throws std::runtime_error naming the file and leaves it as it
  // was.
  explicit AppendLog(const std::string& path, const Mark* resume_to = nullptr);
  ~AppendLog();
  AppendLog(const AppendLog&) = delete;
  AppendLog& operator=(const AppendLog&) = delete;

  // Appends `line` and a newline, durably.
  void append(std::string_view line);
  // Current size in bytes and digest (what a checkpoint records).
  std::int64_t size() const { return mark_.size; }
  Mark mark() const { return mark_; }
  const std::string& path() const { return path_; }

  // Throws std::runtime_error, changing nothing, unless the file at `path`
  // starts with the bytes `m` describes.
  static void check_prefix(const std::string& path, const Mark& m);

 private:
  std::string path_;
  int fd_ = -1;
  Mark mark_;
};

}  // namespace privflock
