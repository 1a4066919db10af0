// Building blocks shared by the discriminator's layers: Eigen matrix aliases,
// a named parameter (value + gradient), a grow-only scratch buffer, and
// reductions with a fixed summation order.
//
// Bit-reproducibility: a result must not depend on where a buffer happens to
// be in memory. Eigen's vectorised reductions (sum(), squaredNorm(),
// rowwise().sum()) and its coefficient-based small products peel a head
// whose length depends on the data pointer's alignment, so with AVX packets
// (32 bytes) and malloc's 16-byte guarantee their rounding varies from run to
// run. The layers therefore use Eigen only for GEMMs (whose kernels use
// unaligned loads and a blocking that depends on the sizes only; see
// EIGEN_GEMM_TO_COEFFBASED_THRESHOLD in coordinator/CMakeLists.txt) and for
// element-wise expressions, and do every reduction with lane_sum() below.
// Scratch buffers are 64-byte aligned besides (speed, not correctness):
// tests/coordinator/test_nn_alignment.cpp checks that shifting every other
// allocation off its alignment changes no bit.
//
// Layout conventions (every layer states which one it reads and writes):
//  - "NCHW": B samples, each C×H×W contiguous, PyTorch order (the network input).
//  - "planes": a (B·H·W × Ch) column-major matrix, i.e. memory [ch][b][h][w];
//    each channel's values over the batch are one contiguous column.
//  - "features": a (F × B) column-major matrix, one sample per column.
// Weight tensors are stored flat in PyTorch's row-major order, so a weights
// file and a PyTorch state_dict hold the same bytes.
#pragma once

#include <cstddef>
#include <cstdint>
#include <new>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace privflock::nn {

template <class T>
using Matrix = Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic>;
template <class T>
using MatrixMap = Eigen::Map<Matrix<T>>;
template <class T>
using ConstMatrixMap = Eigen::Map<const Matrix<T>>;
template <class T>
using Vector = Eigen::Matrix<T, Eigen::Dynamic, 1>;
template <class T>
using VectorMap = Eigen::Map<Vector<T>>;
template <class T>
using ConstVectorMap = Eigen::Map<const Vector<T>>;

// A trainable tensor: PyTorch-ordered values and the gradient of the loss
// with respect to them (set, not accumulated, by each backward pass).
template <class T>
struct Param {
  std::string name;                 // state-dict style, e.g. "fc1.weight"
  std::vector<std::int64_t> shape;  // PyTorch shape, e.g. {512, 432}
  std::vector<T> value;
  std::vector<T> grad;

  Param() = default;
  Param(std::string n, std::vector<std::int64_t> s) : name(std::move(n)), shape(std::move(s)) {
    std::size_t count = 1;
    for (auto d : shape) count *= static_cast<std::size_t>(d);
    value.assign(count, T(0));
    grad.assign(count, T(0));
  }
  std::size_t size() const { return value.size(); }
};

// std::allocator with a fixed 64-byte alignment (a cache line; any AVX-512
// packet).
template <class T>
struct AlignedAllocator {
  using value_type = T;
  static constexpr std::size_t alignment = 64;
  AlignedAllocator() = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U>&) noexcept {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t{alignment}));
  }
  void deallocate(T* p, std::size_t n) noexcept {
    ::operator delete(p, n * sizeof(T), std::align_val_t{alignment});
  }
  template <class U>
  friend bool operator==(const AlignedAllocator&, const AlignedAllocator<U>&) noexcept {
    return true;
  }
};

// Σ x[i] in a fixed order that depends on n only: 16 interleaved partial sums
// (x[j], x[j+16], x[j+32], … go to partial j, the compiler keeps them in
// vector registers), then the tail, then a fixed pairwise tree over the
// partials. Alignment-independent, unlike Eigen's sum(); `f` maps each value
// first (identity, square, …).
template <class T, class F>
T lane_sum(const T* x, std::size_t n, F f) {
  constexpr std::size_t L = 16;
  T acc[L] = {};
  std::size_t i = 0;
  for (; i + L <= n; i += L)
    for (std::size_t j = 0; j < L; ++j) acc[j] += f(x[i + j]);
  for (std::size_t j = 0; i + j < n; ++j) acc[j] += f(x[i + j]);
  for (std::size_t w = L / 2; w > 0; w /= 2)
    for (std::size_t j = 0; j < w; ++j) acc[j] += acc[j + w];
  return acc[0];
}
template <class T>
T lane_sum(const T* x, std::size_t n) {
  return lane_sum(x, n, [](T v) { return v; });
}

// Scratch memory that only ever grows: after the largest batch has been seen
// once, get() never allocates (the per-batch loop is allocation-free).
// 64-byte aligned.
template <class T>
class Buffer {
 public:
  T* get(std::size_t count) {
    if (data_.size() < count) data_.resize(count);
    return data_.data();
  }
  const T* data() const { return data_.data(); }
  T* data() { return data_.data(); }
  std::size_t capacity() const { return data_.size(); }

 private:
  std::vector<T, AlignedAllocator<T>> data_;
};

// Training (batch statistics, dropout on) or evaluation (running statistics,
// dropout off), as PyTorch's module.train() / module.eval().
enum class Mode { train, eval };

}  // namespace privflock::nn
