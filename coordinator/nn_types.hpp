// Building blocks shared by the discriminator's layers: Eigen matrix aliases,
// a named parameter (value + gradient), and a grow-only scratch buffer.
//
// Layout conventions (every layer states which one it reads and writes):
//  - "NCHW": B samples, each C×H×W contiguous, PyTorch order (the network input).
//  - "planes": a (B·H·W × Ch) column-major matrix, i.e. memory [ch][b][h][w];
//    each channel's values over the batch are one contiguous column.
//  - "features": a (F × B) column-major matrix, one sample per column.
// Weight tensors are stored flat in PyTorch's row-major order, so a weights
// file and a PyTorch state_dict hold the same bytes.
#pragma once

#include <cstdint>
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

// Scratch memory that only ever grows: after the largest batch has been seen
// once, get() never allocates (the per-batch loop is allocation-free).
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
  std::vector<T> data_;
};

// Training (batch statistics, dropout on) or evaluation (running statistics,
// dropout off), as PyTorch's module.train() / module.eval().
enum class Mode { train, eval };

}  // namespace privflock::nn
