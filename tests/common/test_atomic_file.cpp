// Crash-safe output: atomic replacement and durable, truncatable append logs.
#include <sys/stat.h>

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

// Appends accumulate lines; reopening at a mark drops what came after.
TEST(AtomicFile, AppendLogTruncatesOnResume) {
  const fs::path d = fresh_dir("privflock_appendlog");
  const std::string p = (d / "log.jsonl").string();
  AppendLog::Mark mark;
  {
    AppendLog log(p);
    log.append("{\"a\":1}");
    mark = log.mark();
    log.append("{\"b\":2}");
    EXPECT_EQ(log.size(), 16);
  }
  {
    AppendLog log(p, &mark);
    EXPECT_EQ(log.size(), mark.size);
    log.append("{\"c\":3}");
  }
  EXPECT_EQ(read_file(p), "{\"a\":1}\n{\"c\":3}\n");
}

// A log that does not start with what the mark recorded (cut, deleted, or
// edited) is refused and left exactly as it is; a matching one is accepted.
TEST(AtomicFile, AppendLogRefusesALogThatDoesNotMatchItsMark) {
  const fs::path d = fresh_dir("privflock_appendlog_mark");
  const std::string p = (d / "log.jsonl").string();
  AppendLog::Mark mark;
  {
    AppendLog log(p);
    log.append("{\"a\":1}");
    log.append("{\"b\":2}");
    mark = log.mark();
  }
  EXPECT_EQ(mark.digest, fnv1a64(read_file(p)));
  write_file_atomic(p, "{\"a\":1}\n{\"b\":");  // cut mid-line
  EXPECT_THROW(AppendLog(p, &mark), std::runtime_error);
  EXPECT_EQ(read_file(p), "{\"a\":1}\n{\"b\":");  // not padded, not cut
  write_file_atomic(p, "{\"a\":1}\n{\"B\":2}\n");  // same size, other bytes
  EXPECT_THROW(AppendLog(p, &mark), std::runtime_error);
  fs::remove(p);
  EXPECT_THROW(AppendLog(p, &mark), std::runtime_error);
  EXPECT_FALSE(fs::exists(p));
  write_file_atomic(p, "{\"a\":1}\n{\"b\":2}\n{\"c\":3}\n");  // longer: the tail goes
  { AppendLog log(p, &mark); }
  EXPECT_EQ(read_file(p), "{\"a\":1}\n{\"b\":2}\n");
}

// Outputs never replace what is not a regular file: a directory, a symlink or a FIFO at the path is refused.
TEST(AtomicFile, RefusesToReplaceNonRegularFiles) {
  const fs::path d = fresh_dir("privflock_atomic_special");
  const std::string fifo = (d / "fifo").string(), link = (d / "link").string(), dir = (d / "sub").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  write_file_atomic((d / "target").string(), "keep");
  fs::create_symlink(d / "target", link);
  fs::create_directories(dir);
  for (const std::string& p : {fifo, link, dir}) {
    EXPECT_THROW(write_file_atomic(p, "x"), std::runtime_error) << p;
    EXPECT_THROW(AppendLog log(p), std::runtime_error) << p;
  }
  EXPECT_TRUE(fs::is_fifo(fifo));
  EXPECT_TRUE(fs::is_symlink(link));
  EXPECT_EQ(read_file((d / "target").string()), "keep");
  EXPECT_THROW(check_output_path("/dev/null"), std::runtime_error);
  EXPECT_NO_THROW(check_output_path((d / "new").string()));
}
