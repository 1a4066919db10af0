// syscall(SYS_gettid) answered from a per-thread cache, in every privflock
// program (common/CMakeLists.txt links this object into each executable that
// uses privflock_common; docs/design.md "DDS").
//
// Why: Debian builds Fast DDS without NDEBUG, so its assertions run. Those of a
// reliable reader's per-writer bookkeeping (WriterProxy) check that the caller
// holds the reader's mutex by comparing the mutex's owner with
// syscall(SYS_gettid): measured with `perf stat`, 55 of a worker's 71 system
// calls per 20-s flight, and about 14 of the coordinator's 31. In the
// development VM a system call costs 1.2-1.9 us (a getppid loop), so they were
// most of the worker's receive thread's 0.12 ms per flight.
//
// How: this file defines `syscall`. The linker exports it from the executable
// because the shared libraries linked with it (libfastrtps) reference it, and
// the dynamic linker binds their references to the executable's definition
// first. SYS_gettid is answered from a thread_local after the thread's first
// call (a thread's id never changes; a child made by fork(), or by a raw
// fork-like clone through here, clears it); every other call is forwarded
// with its six argument words to the C library's `syscall`, so its result and
// errno are the library's. glibc itself never calls the public `syscall`
// (posix_spawn's child included), so nothing runs through here between a
// vfork and its exec.
#include <dlfcn.h>
#include <pthread.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <atomic>
#include <cstdarg>

namespace {

using SyscallFn = long (*)(long, ...);

// Resolved on first use, not by a static initializer: libraries' constructors,
// which run before this program's, may already call syscall. No function-local
// static (its guard may wait on a futex through syscall).
std::atomic<SyscallFn> g_libc_syscall{nullptr};

SyscallFn libc_syscall() {
  SyscallFn fn = g_libc_syscall.load(std::memory_order_acquire);
  if (!fn) {
    fn = reinterpret_cast<SyscallFn>(dlsym(RTLD_NEXT, "syscall"));
    g_libc_syscall.store(fn, std::memory_order_release);
  }
  return fn;
}

thread_local long t_tid = 0;  // 0: not asked yet on this thread

void forget_tid_in_child() { t_tid = 0; }

[[maybe_unused]] const int g_atfork = pthread_atfork(nullptr, nullptr, forget_tid_in_child);

}  // namespace

extern "C" long syscall(long number, ...) noexcept {
  if (number == SYS_gettid) {
    if (t_tid == 0) t_tid = libc_syscall()(SYS_gettid);
    return t_tid;
  }
  // Every Linux system call takes at most six argument words; reading six
  // here is what the C library's own `syscall` does with its registers.
  va_list args;
  va_start(args, number);
  long a[6];
  for (long& word : a) word = va_arg(args, long);
  va_end(args);
  const long result = libc_syscall()(number, a[0], a[1], a[2], a[3], a[4], a[5]);
  // A child made through here (a raw fork-like clone runs no atfork handler)
  // has an id of its own.
  if (result == 0 && (number == SYS_clone
#ifdef SYS_fork
                      || number == SYS_fork
#endif
                      ))
    t_tid = 0;
  return result;
}
