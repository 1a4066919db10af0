// The discriminator's results must not depend on where its buffers happen to
// land in memory: glibc's malloc returns 16-byte aligned blocks that are
// sometimes, but not always, 32- or 64-byte aligned, and an AVX build whose
// arithmetic depended on that (Eigen peels an alignment-dependent head off
// vectorised reductions) would not be bit-reproducible.
//
// This binary replaces the global operator new so that every std::vector
// (parameters, gradients, momentum buffers, the caller's windows, ...) starts
// at a chosen offset from a 64-byte boundary, then checks that training,
// inference and gradients are bit-identical for every offset.
#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <new>
#include <tuple>
#include <vector>

#include "coordinator/nn/discriminator_net.hpp"
#include "coordinator/nn/set_discriminator.hpp"
#include "coordinator/adversary/trainer.hpp"
#include "tests/coordinator/disc_test_util.hpp"

namespace {
// Bytes past a 64-byte boundary at which the next operator new block starts;
// a multiple of 16 (alignof(std::max_align_t)).
std::size_t g_offset = 0;

void* shifted_alloc(std::size_t n) {
  // raw … [header ≥ 16 bytes, holds raw] p = 64-aligned + g_offset … n bytes
  void* raw = std::malloc(n + 64 + 64 + 16);
  if (raw == nullptr) throw std::bad_alloc();
  auto base = (reinterpret_cast<std::uintptr_t>(raw) + 16 + 63) & ~std::uintptr_t{63};
  auto* p = reinterpret_cast<void**>(base + g_offset);
  p[-1] = raw;
  return p;
}
void shifted_free(void* p) noexcept {
  if (p != nullptr) std::free(static_cast<void**>(p)[-1]);
}
}  // namespace

void* operator new(std::size_t n) { return shifted_alloc(n); }
void* operator new[](std::size_t n) { return shifted_alloc(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return shifted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  try {
    return shifted_alloc(n);
  } catch (...) {
    return nullptr;
  }
}
void operator delete(void* p) noexcept { shifted_free(p); }
void operator delete[](void* p) noexcept { shifted_free(p); }
void operator delete(void* p, std::size_t) noexcept { shifted_free(p); }
void operator delete[](void* p, std::size_t) noexcept { shifted_free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { shifted_free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { shifted_free(p); }

namespace privflock {
namespace {

struct Outcome {
  std::vector<std::vector<float>> values, momenta;
  std::vector<float> running_mean, running_var, logits, logits_one;
  std::vector<double> grads;  // double network, one forward/backward
  double loss = 0;
};

template <class A, class B>
void expect_bits(const A& a, const B& b, const char* what, std::size_t offset) {
  ASSERT_EQ(a.size(), b.size()) << what;
  EXPECT_EQ(std::memcmp(a.data(), b.data(), a.size() * sizeof(a[0])), 0)
      << what << " differs with buffers at 64-byte boundary + " << offset;
}

Outcome run(const nn::DiscriminatorShape& shape, int windows, int batch, std::size_t offset) {
  g_offset = offset;
  Outcome o;
  {
    Rng data(7);
    std::vector<float> x;
    std::vector<std::int32_t> y;
    test::synthetic_windows(windows, shape.robots, shape.samples, data, x, y);
    TrainerOptions opt;
    opt.batch_size = batch;
    Discriminator d(shape, opt, 5);
    for (int e = 0; e < 2; ++e) o.loss += d.train_epoch(x, y).mean_loss;
    for (const auto* p : d.network().parameters()) o.values.push_back({p->value.begin(), p->value.end()});
    for (const auto& m : d.optimizer().momentum_buffers()) o.momenta.push_back({m.begin(), m.end()});
    const auto& bn = d.network().batchnorm();
    o.running_mean.assign(bn.running_mean().begin(), bn.running_mean().end());
    o.running_var.assign(bn.running_var().begin(), bn.running_var().end());
    std::vector<float> z;
    d.logits(x, z);
    o.logits.assign(z.begin(), z.end());
    const std::size_t per = static_cast<std::size_t>(shape.input_size());
    d.logits(std::span<const float>(x.data(), per), z);  // batch 1: matrix × vector paths
    o.logits_one.assign(z.begin(), z.end());

    nn::DiscriminatorNet<double> net(shape);
    Rng init(3);
    net.init_default(init);
    std::vector<double> xd(x.begin(), x.end());
    const int b = std::min(windows, batch);
    const double* logits = net.forward(xd.data(), b, nn::Mode::train);
    std::vector<double> g(static_cast<std::size_t>(b) * shape.robots);
    for (std::size_t i = 0; i < g.size(); ++i) g[i] = logits[i] * 0.01 + static_cast<double>(i % 7);
    std::vector<double> dx(xd.size());
    net.backward(g.data(), dx.data());
    for (const auto* p : net.parameters()) o.grads.insert(o.grads.end(), p->grad.begin(), p->grad.end());
    o.grads.insert(o.grads.end(), dx.begin(), dx.begin() + static_cast<std::ptrdiff_t>(per * b));
  }
  g_offset = 0;
  return o;
}

void check_all_offsets(const nn::DiscriminatorShape& shape, int windows, int batch) {
  const Outcome ref = run(shape, windows, batch, 0);
  for (std::size_t offset : {16, 32, 48}) {
    const Outcome o = run(shape, windows, batch, offset);
    EXPECT_EQ(o.loss, ref.loss) << "offset " << offset;
    for (std::size_t i = 0; i < ref.values.size(); ++i) {
      expect_bits(o.values[i], ref.values[i], "parameter", offset);
      expect_bits(o.momenta[i], ref.momenta[i], "momentum", offset);
    }
    expect_bits(o.running_mean, ref.running_mean, "running mean", offset);
    expect_bits(o.running_var, ref.running_var, "running var", offset);
    expect_bits(o.logits, ref.logits, "logits", offset);
    expect_bits(o.logits_one, ref.logits_one, "batch-1 logits", offset);
    expect_bits(o.grads, ref.grads, "double gradients", offset);
  }
}

TEST(AlignmentIndependenceTest, OperatorNewIsShifted) {
  for (std::size_t offset : {0, 16, 32, 48}) {
    g_offset = offset;
    std::vector<float> v(100);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % 64, offset);
  }
  g_offset = 0;
}

// The reference network (N = 9, C = 11) with odd batch sizes, so that the
// last batch is short and every column offset occurs.
TEST(AlignmentIndependenceTest, DefaultNetworkIsBitIdenticalAtEveryOffset) {
  check_all_offsets(nn::DiscriminatorShape{}, 150, 64);
  check_all_offsets(nn::DiscriminatorShape{}, 37, 13);
}

// Small sizes, where Eigen would otherwise pick coefficient-based products.
TEST(AlignmentIndependenceTest, SmallNetworkIsBitIdenticalAtEveryOffset) {
  nn::DiscriminatorShape s;
  s.robots = 3;
  s.samples = 2;
  s.channels = 3;
  s.hidden = 5;
  check_all_offsets(s, 23, 5);
  s.robots = 5;
  s.samples = 3;
  s.channels = 7;
  s.hidden = 11;
  check_all_offsets(s, 41, 9);
}

}  // namespace
}  // namespace privflock

namespace privflock {
namespace {

// The set network: two epochs of training, eval logits (batch 1 too) and a
// double forward/backward, at every offset.
Outcome run_set(const nn::SetDiscriminatorShape& shape, int windows, int batch, std::size_t offset) {
  g_offset = offset;
  Outcome o;
  {
    Rng data(7);
    std::vector<float> x;
    std::vector<std::int32_t> y;
    test::synthetic_windows(windows, shape.robots, shape.samples, data, x, y);
    TrainerOptions opt;
    opt.batch_size = batch;
    opt.shuffle_robots = true;
    Discriminator d(shape, opt, 5);
    for (int e = 0; e < 2; ++e) o.loss += d.train_epoch(x, y).mean_loss;
    for (const auto* p : d.set_network().parameters()) o.values.push_back({p->value.begin(), p->value.end()});
    for (const auto& m : d.optimizer().momentum_buffers()) o.momenta.push_back({m.begin(), m.end()});
    std::vector<float> z;
    d.logits(x, z);
    o.logits.assign(z.begin(), z.end());
    const std::size_t per = static_cast<std::size_t>(shape.input_size());
    d.logits(std::span<const float>(x.data(), per), z);
    o.logits_one.assign(z.begin(), z.end());

    nn::SetDiscriminatorNet<double> net(shape);
    Rng init(3);
    net.init_default(init);
    std::vector<double> xd(x.begin(), x.end());
    const int b = std::min(windows, batch);
    const double* logits = net.forward(xd.data(), b, nn::Mode::eval);
    std::vector<double> g(static_cast<std::size_t>(b) * shape.robots);
    for (std::size_t i = 0; i < g.size(); ++i) g[i] = logits[i] * 0.01 + static_cast<double>(i % 7);
    std::vector<double> dx(xd.size());
    net.backward(g.data(), dx.data());
    for (const auto* p : net.parameters()) o.grads.insert(o.grads.end(), p->grad.begin(), p->grad.end());
    o.grads.insert(o.grads.end(), dx.begin(), dx.begin() + static_cast<std::ptrdiff_t>(per * b));
  }
  g_offset = 0;
  return o;
}

// The set network (reference and small sizes) is bit-identical at every offset.
TEST(AlignmentIndependenceTest, SetNetworkIsBitIdenticalAtEveryOffset) {
  nn::SetDiscriminatorShape small;
  small.robots = 5;
  small.samples = 3;
  small.hidden = 7;
  for (const auto& [shape, windows, batch] : {std::tuple{nn::SetDiscriminatorShape{}, 150, 64}, std::tuple{small, 41, 9}}) {
    const Outcome ref = run_set(shape, windows, batch, 0);
    for (std::size_t offset : {16, 32, 48}) {
      const Outcome o = run_set(shape, windows, batch, offset);
      EXPECT_EQ(o.loss, ref.loss) << "offset " << offset;
      for (std::size_t i = 0; i < ref.values.size(); ++i) {
        expect_bits(o.values[i], ref.values[i], "parameter", offset);
        expect_bits(o.momenta[i], ref.momenta[i], "momentum", offset);
      }
      expect_bits(o.logits, ref.logits, "logits", offset);
      expect_bits(o.logits_one, ref.logits_one, "batch-1 logits", offset);
      expect_bits(o.grads, ref.grads, "double gradients", offset);
    }
  }
}

}  // namespace
}  // namespace privflock
