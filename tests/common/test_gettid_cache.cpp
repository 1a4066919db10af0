// common/gettid_cache.cpp: syscall(SYS_gettid) from a per-thread cache, every
// other system call forwarded unchanged, and the definition the one the
// program's shared libraries bind to.
#include <dlfcn.h>
#include <fcntl.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <csignal>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

namespace {

// The kernel's answer, not through `syscall`: glibc's gettid() enters the
// kernel itself.
long kernel_tid() { return static_cast<long>(gettid()); }

TEST(GettidCache, EachThreadGetsItsOwnId) {
  EXPECT_EQ(syscall(SYS_gettid), kernel_tid());
  EXPECT_EQ(syscall(SYS_gettid), kernel_tid());  // from the cache now
  std::vector<long> cached(4), kernel(4);
  std::vector<std::thread> threads;
  for (std::size_t i = 0; i < cached.size(); ++i)
    threads.emplace_back([&, i] {
      syscall(SYS_gettid);
      cached[i] = syscall(SYS_gettid);
      kernel[i] = kernel_tid();
    });
  for (auto& t : threads) t.join();
  for (std::size_t i = 0; i < cached.size(); ++i) {
    EXPECT_EQ(cached[i], kernel[i]) << "thread " << i;
    EXPECT_NE(cached[i], kernel_tid()) << "thread " << i << " was answered the main thread's id";
  }
}

// Primes the parent's cache, makes a child with `make_child` (fork's
// convention: 0 in the child) and checks that the child, whose only thread has
// the process's id, is not answered its parent's.
template <class MakeChild>
void expect_child_gets_its_own_id(MakeChild make_child) {
  const long parent = syscall(SYS_gettid);
  const long child = make_child();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const long tid = syscall(SYS_gettid);
    _exit(tid == static_cast<long>(getpid()) && tid != parent ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(static_cast<pid_t>(child), &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "the child was answered its parent's thread id";
  EXPECT_EQ(syscall(SYS_gettid), kernel_tid());
}

TEST(GettidCache, ForkedChildGetsItsOwnId) {
  expect_child_gets_its_own_id([] { return static_cast<long>(fork()); });
}

// A raw clone runs no atfork handler; flags SIGCHLD and no new stack make it a fork.
TEST(GettidCache, RawCloneChildGetsItsOwnId) {
  expect_child_gets_its_own_id([] { return syscall(SYS_clone, static_cast<long>(SIGCHLD), 0L, 0L, 0L, 0L); });
}

TEST(GettidCache, OtherCallsAreForwardedWithResultAndErrno) {
  EXPECT_EQ(syscall(SYS_getpid), static_cast<long>(getpid()));
  errno = 0;
  EXPECT_EQ(syscall(SYS_close, -1), -1);
  EXPECT_EQ(errno, EBADF);
  // Several argument words: a pipe made, written, read back through syscall.
  int fds[2] = {-1, -1};
  ASSERT_EQ(syscall(SYS_pipe2, fds, O_CLOEXEC), 0);
  const char out[] = "flock";
  char in[sizeof out] = {};
  EXPECT_EQ(syscall(SYS_write, fds[1], out, sizeof out), static_cast<long>(sizeof out));
  EXPECT_EQ(syscall(SYS_read, fds[0], in, sizeof in), static_cast<long>(sizeof in));
  EXPECT_STREQ(in, out);
  EXPECT_EQ(syscall(SYS_close, fds[0]), 0);
  EXPECT_EQ(syscall(SYS_close, fds[1]), 0);
}

// What libfastrtps's references bind to: the first `syscall` in the global
// scope. Were the executable's definition not exported, that would be libc's.
TEST(GettidCache, SharedLibrariesBindToIt) {
  void* global = dlsym(RTLD_DEFAULT, "syscall");
  void* next = dlsym(RTLD_NEXT, "syscall");
  ASSERT_NE(global, nullptr);
  ASSERT_NE(next, nullptr);
  EXPECT_EQ(global, reinterpret_cast<void*>(&syscall));
  EXPECT_NE(global, next) << "`syscall` resolves to the C library's, not the cache";
}

}  // namespace
