#include "common/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace privflock {

namespace {

[[noreturn]] void fail(const std::string& what, const std::string& path) {
  throw std::runtime_error(what + " " + path + ": " + std::strerror(errno));
}

void write_all(int fd, std::string_view bytes, const std::string& path) {
  const char* p = bytes.data();
  std::size_t left = bytes.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      fail("cannot write", path);
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

void fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;  // best effort: some filesystems refuse
  ::fsync(fd);
  ::close(fd);
}

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISLNK(mode)) return "a symbolic link";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode) || S_ISBLK(mode)) return "a device";
  return "not a regular file";
}

}  // namespace

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  return h;
}

void check_output_path(const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    fail("cannot inspect", path);
  }
  if (!S_ISREG(st.st_mode))
    throw std::runtime_error("refusing to write " + path + ": it is " + kind_of(st.st_mode) +
                             " (outputs go to new paths or replace regular files only)");
}

void write_file_atomic(const std::string& path, std::string_view bytes) {
  check_output_path(path);
  const std::filesystem::path target(path);
  const std::string dir = target.has_parent_path() ? target.parent_path().string() : ".";
  std::string name = ".";
  name += target.filename().string();
  name += ".tmpXXXXXX";
  std::string tmp = (std::filesystem::path(dir) / name).string();
  const int fd = ::mkstemp(tmp.data());
  if (fd < 0) fail("cannot create temporary file for", path);
  try {
    write_all(fd, bytes, tmp);
    if (::fsync(fd) != 0) fail("cannot fsync", tmp);
  } catch (...) {
    ::close(fd);
    ::unlink(tmp.c_str());
    throw;
  }
  ::fchmod(fd, 0644);
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) {
    ::unlink(tmp.c_str());
    fail("cannot rename temporary file onto", path);
  }
  fsync_dir(dir);
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path + ": " + std::strerror(errno));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

AppendLog::AppendLog(const std::string& path, const Mark* resume_to) : path_(path) {
  check_output_path(path);
  if (resume_to) check_prefix(path, *resume_to);
  fd_ = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd_ < 0) fail("cannot open", path);
  struct stat st {};
  if (::fstat(fd_, &st) != 0) fail("cannot stat", path);
  if (!S_ISREG(st.st_mode)) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error("refusing to write " + path + ": it is " + kind_of(st.st_mode));
  }
  if (resume_to) {
    if (::ftruncate(fd_, resume_to->size) != 0) fail("cannot truncate", path);
    mark_ = *resume_to;
  } else {
    // A new log, or an existing one appended to: its digest covers what is there.
    mark_.size = st.st_size;
    if (st.st_size > 0) mark_.digest = fnv1a64(read_file(path));
  }
}

void AppendLog::check_prefix(const std::string& path, const Mark& m) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    if (errno != ENOENT) fail("cannot inspect", path);
    if (m.size == 0) return;
    throw std::runtime_error(path + " is missing, but the checkpoint covers " + std::to_string(m.size) +
                             " bytes of it: restore it, or start a new run");
  }
  if (st.st_size < m.size)
    throw std::runtime_error(path + " holds " + std::to_string(st.st_size) + " bytes, but the checkpoint covers " +
                             std::to_string(m.size) + ": the log was cut after the checkpoint; restore it, or start a new run");
  const std::string bytes = read_file(path);
  if (fnv1a64(std::string_view(bytes).substr(0, static_cast<std::size_t>(m.size))) != m.digest)
    throw std::runtime_error(path + " does not hold what the checkpoint recorded (its first " + std::to_string(m.size) +
                             " bytes changed after the checkpoint); restore it, or start a new run");
}

AppendLog::~AppendLog() {
  if (fd_ >= 0) ::close(fd_);
}

void AppendLog::append(std::string_view line) {
  std::string buf;
  buf.reserve(line.size() + 1);
  buf.append(line);
  buf.push_back('\n');
  write_all(fd_, buf, path_);
  if (::fdatasync(fd_) != 0) fail("cannot sync", path_);
  mark_.size += static_cast<std::int64_t>(buf.size());
  mark_.digest = fnv1a64(buf, mark_.digest);
}

}  // namespace privflock
