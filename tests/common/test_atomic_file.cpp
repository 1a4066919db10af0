// Crash-safe output: atomic replacement and durable, truncatable append logs.
#include <filesystem>

#include <gtest/gtest.h>

#include "common/atomic_file.hpp"

namespace fs = std::filesystem;
using namespace privflock;

namespace {
fs::path fresh_dir(const char* name) {
  const fs::path d = fs::temp_directory_path() / name;
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}
}  // namespace

// An atomic write replaces the whole content and leaves no temporary behind.
TEST(AtomicFile, ReplacesWholeFile) {
  const fs::path d = fresh_dir("privflock_atomic");
  const std::string p = (d / "state.bin").string();
  write_file_atomic(p, std::string("first version, long"));
  write_file_atomic(p, std::string("second\0bytes", 12));
  EXPECT_EQ(read_file(p), std::string("second\0bytes", 12));
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(d)) ++entries;
  EXPECT_EQ(entries, 1);
  EXPECT_THROW(write_file_atomic((d / "missing" / "x").string(), "x"), std::runtime_error);
  EXPECT_THROW(read_file((d / "missing").string()), std::runtime_error);
}

// Appends accumulate lines; reopening with truncate_to drops what came after.
TEST(AtomicFile, AppendLogTruncatesOnResume) {
  const fs::path d = fresh_dir("privflock_appendlog");
  const std::string p = (d / "log.jsonl").string();
  std::int64_t mark = 0;
  {
    AppendLog log(p);
    log.append("{\"a\":1}");
    mark = log.size();
    log.append("{\"b\":2}");
    EXPECT_EQ(log.size(), 16);
  }
  {
    AppendLog log(p, mark);
    EXPECT_EQ(log.size(), mark);
    log.append("{\"c\":3}");
  }
  EXPECT_EQ(read_file(p), "{\"a\":1}\n{\"c\":3}\n");
}
