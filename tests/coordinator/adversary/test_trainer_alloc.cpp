// The per-batch training loop does no heap allocation once warmed up. This
// binary interposes malloc (glibc) to count calls; operator new and Eigen's
// aligned_malloc both end up there. A sanitizer build leaves the interposer
// out (PRIVFLOCK_NO_MALLOC_INTERPOSER) and skips.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>

#include "coordinator/adversary/trainer.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace {
std::atomic<long> g_allocations{0};
}

#ifndef PRIVFLOCK_NO_MALLOC_INTERPOSER
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);

extern "C" void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t m) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
#endif

namespace privflock {
namespace {

// After one warm-up epoch, a whole training epoch (2,400 windows, batch 64,
// shuffling and dropout on) and an eval-mode forward make zero heap allocations.
TEST(DiscriminatorAllocationTest, TrainEpochIsAllocationFreeAfterWarmUp) {
#ifdef PRIVFLOCK_NO_MALLOC_INTERPOSER
  GTEST_SKIP() << "sanitizer build: malloc belongs to the sanitizer, allocations are not counted";
#endif
  Rng data(61);
  std::vector<float> x;
  std::vector<std::int32_t> y;
  test::synthetic_windows(2400, 9, 11, data, x, y);
  Discriminator d(nn::DiscriminatorShape{}, TrainerOptions{}, 1);
  const long probe = g_allocations.load();
  { auto* p = new std::vector<int>(10); delete p; }
  ASSERT_GT(g_allocations.load(), probe) << "malloc interposition is not active";
  d.train_epoch(x, y);
  const float* conv_before = d.network().parameters()[0]->value.data();
  const long before = g_allocations.load();
  const auto st = d.train_epoch(x, y);
  d.network().forward(x.data(), 24, nn::Mode::eval);
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
  EXPECT_EQ(d.network().parameters()[0]->value.data(), conv_before);
  EXPECT_EQ(st.batches, 38);
}

}  // namespace
}  // namespace privflock
