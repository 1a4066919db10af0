#include "coordinator/nn/set_discriminator.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>
#include <string>
#include <type_traits>

namespace privflock::nn {
namespace {

void check_shape(const SetDiscriminatorShape& s) {
  auto positive = [](const char* what, int v) {
    if (v < 1)
      throw std::invalid_argument(std::string("SetDiscriminatorNet: ") + what + " must be >= 1, got " +
                                  std::to_string(v));
  };
  positive("robots", s.robots);
  positive("samples", s.samples);
  positive("hidden", s.hidden);
  if (!(s.dropout >= 0.0 && s.dropout < 1.0))
    throw std::invalid_argument("SetDiscriminatorNet: dropout must be in [0, 1), got " + std::to_string(s.dropout));
}

const SetDiscriminatorShape& checked(const SetDiscriminatorShape& s) {
  check_shape(s);
  return s;
}

// PyTorch's nn.Linear initialisation: kaiming_uniform_(a = √5) gives the
// weights U(±√3 · √(2 / (1 + a²)) / √fan_in) = U(±1/√fan_in); biases
// U(±1/√fan_in). Element order, rounded to T.
template <class T>
void init_linear(Linear<T>& layer, Rng& rng) {
  const double fan_in = layer.in_features();
  const double a = std::sqrt(5.0);
  const double weight_bound = std::sqrt(3.0) * std::sqrt(2.0 / (1.0 + a * a)) / std::sqrt(fan_in);
  for (auto& v : layer.weight().value) v = static_cast<T>(rng.uniform(-weight_bound, weight_bound));
  const double bias_bound = 1.0 / std::sqrt(fan_in);
  for (auto& v : layer.bias().value) v = static_cast<T>(rng.uniform(-bias_bound, bias_bound));
}

// An integer that orders every bit pattern of T as IEEE totalOrder does
// (−NaN < −∞ < … < −0 < +0 < … < +∞ < +NaN): a strict weak order even with
// NaNs, so the sorted sequence is unique for any multiset of values.
template <class T>
auto total_order_key(T v) {
  using I = std::conditional_t<sizeof(T) == 4, std::int32_t, std::int64_t>;
  using U = std::make_unsigned_t<I>;
  const I bits = std::bit_cast<I>(v);
  const U magnitude_mask = static_cast<U>(~U(0)) >> 1;
  return static_cast<I>(static_cast<U>(bits) ^ (static_cast<U>(bits >> (sizeof(I) * 8 - 1)) & magnitude_mask));
}

// Σ v[0..n) in ascending total order: the result depends on the multiset of
// values only, not on their order. Sorts `v` in place.
template <class T>
T canonical_sum(T* v, int n) {
  std::sort(v, v + n, [](T a, T b) { return total_order_key(a) < total_order_key(b); });
  T s = v[0];
  for (int i = 1; i < n; ++i) s += v[i];
  return s;
}

// The shared layers run on the B·N robot columns rounded up to a multiple of
// this, the extra columns zero: Eigen's GEMM computes a column in a partial
// register panel (the last cols mod nr, nr <= 8) differently from one in a
// full panel, so without the padding a robot's logit could change with its
// column's place. (The AVX2 float kernel is position-independent anyway.)
constexpr std::size_t kColumnMultiple = 8;

std::size_t padded_columns(std::size_t cols) { return (cols + kColumnMultiple - 1) / kColumnMultiple * kColumnMultiple; }

}  // namespace

template <class T>
SetDiscriminatorNet<T>::SetDiscriminatorNet(const SetDiscriminatorShape& shape)
    : shape_(checked(shape)),
      enc1_(shape.robot_inputs(), shape.hidden),
      enc2_(shape.hidden, shape.hidden),
      score1_(2 * shape.hidden, shape.hidden),
      score2_(shape.hidden, 1),
      dropout_(shape.dropout) {
  enc1_.weight().name = "enc1.weight";
  enc1_.bias().name = "enc1.bias";
  enc2_.weight().name = "enc2.weight";
  enc2_.bias().name = "enc2.bias";
  score1_.weight().name = "score1.weight";
  score1_.bias().name = "score1.bias";
  score2_.weight().name = "score2.weight";
  score2_.bias().name = "score2.bias";
}

template <class T>
void SetDiscriminatorNet<T>::init_default(Rng& rng) {
  init_linear(enc1_, rng);
  init_linear(enc2_, rng);
  init_linear(score1_, rng);
  init_linear(score2_, rng);
}

template <class T>
const T* SetDiscriminatorNet<T>::forward(const T* x, int batch, Mode mode, Rng* dropout_rng) {
  if (batch < 1) throw std::invalid_argument("SetDiscriminatorNet::forward: batch must be >= 1");
  batch_ = batch;
  const int N = shape_.robots, H = shape_.hidden, I = shape_.robot_inputs();
  const std::size_t cols = static_cast<std::size_t>(batch) * N;  // one per robot of each window
  const std::size_t padded = padded_columns(cols);
  const int pc = static_cast<int>(padded);
  T* u = u_.get(padded * I);
  T* a1 = a1_.get(padded * H);
  T* a2 = a2_.get(padded * H);
  T* z = z_.get(padded * 2 * H);
  T* a3 = a3_.get(padded * H);
  T* a4 = a4_.get(padded * H);
  T* logits = logits_.get(padded);

  robot_inputs(x, u);
  std::fill(u + cols * I, u + padded * I, T(0));
  enc1_.forward(u, pc, a1);
  relu_forward(a1, padded * H);
  enc2_.forward(a1, pc, a2);
  relu_forward(a2, padded * H);
  with_team_context(a2, z);
  std::fill(z + cols * 2 * H, z + padded * 2 * H, T(0));
  score1_.forward(z, pc, a3);
  relu_forward(a3, padded * H);
  dropout_.forward(a3, cols * H, mode, dropout_rng, a4);  // the padding needs no mask
  std::fill(a4 + cols * H, a4 + padded * H, T(0));
  score2_.forward(a4, pc, logits);
  return logits;
}

// Each window's team mean m(c) per sample (a canonical sum), then each
// robot's column of u: its positions (row c·3 + a), then its offsets from
// the team mean (row 3C + c·3 + a).
template <class T>
void SetDiscriminatorNet<T>::robot_inputs(const T* x, T* u) {
  const int N = shape_.robots, C = shape_.samples, I = shape_.robot_inputs();
  T* tmp = sort_.get(static_cast<std::size_t>(N));
  const T inv_n = T(1) / static_cast<T>(N);
  for (int b = 0; b < batch_; ++b)
    for (int c = 0; c < C; ++c) {
      const T* frame = x + (static_cast<std::size_t>(b) * C + c) * N * 3;
      T mean[3];
      for (int a = 0; a < 3; ++a) {
        for (int n = 0; n < N; ++n) tmp[n] = frame[n * 3 + a];
        mean[a] = canonical_sum(tmp, N) * inv_n;
      }
      for (int n = 0; n < N; ++n) {
        T* col = u + (static_cast<std::size_t>(b) * N + n) * I;
        for (int a = 0; a < 3; ++a) {
          col[c * 3 + a] = frame[n * 3 + a];
          col[3 * C + c * 3 + a] = frame[n * 3 + a] - mean[a];
        }
      }
    }
}

// z's column for robot n of window b: [h_n; g_b], g_b the mean of the
// window's h (a canonical sum per feature).
template <class T>
void SetDiscriminatorNet<T>::with_team_context(const T* h, T* z) {
  const int N = shape_.robots, H = shape_.hidden;
  T* tmp = sort_.get(static_cast<std::size_t>(N));
  const T inv_n = T(1) / static_cast<T>(N);
  ConstMatrixMap<T> hm(h, H, static_cast<Eigen::Index>(batch_) * N);
  MatrixMap<T> zm(z, 2 * H, static_cast<Eigen::Index>(batch_) * N);
  zm.topRows(H) = hm;
  VectorMap<T> g(context_.get(static_cast<std::size_t>(H)), H);
  for (int b = 0; b < batch_; ++b) {
    for (int f = 0; f < H; ++f) {
      for (int n = 0; n < N; ++n) tmp[n] = hm(f, static_cast<Eigen::Index>(b) * N + n);
      g[f] = canonical_sum(tmp, N) * inv_n;
    }
    zm.bottomRows(H).middleCols(static_cast<Eigen::Index>(b) * N, N).colwise() = g;
  }
}

template <class T>
void SetDiscriminatorNet<T>::backward(const T* dlogits, T* dx) {
  const int H = shape_.hidden, I = shape_.robot_inputs();
  const std::size_t cols = static_cast<std::size_t>(batch_) * shape_.robots;
  const std::size_t padded = padded_columns(cols);
  T* dl = d_logits_.get(padded);
  T* d4 = d_a4_.get(padded * H);
  T* d3 = d_a3_.get(padded * H);
  T* dz = d_z_.get(padded * 2 * H);
  T* d2 = d_a2_.get(padded * H);
  T* d1 = d_a1_.get(padded * H);

  // The padding columns get zero gradients, so they add nothing to any parameter's.
  std::copy_n(dlogits, cols, dl);
  std::fill(dl + cols, dl + padded, T(0));
  score2_.backward(dl, d4);
  dropout_.backward(d4, cols * H, d3);
  std::fill(d3 + cols * H, d3 + padded * H, T(0));
  relu_backward(a3_.data(), d3, cols * H);
  score1_.backward(d3, dz);
  team_context_backward(dz, d2);
  std::fill(d2 + cols * H, d2 + padded * H, T(0));
  relu_backward(a2_.data(), d2, cols * H);
  enc2_.backward(d2, d1);
  std::fill(d1 + cols * H, d1 + padded * H, T(0));
  relu_backward(a1_.data(), d1, cols * H);
  if (dx == nullptr) {
    enc1_.backward(d1, nullptr);
    return;
  }
  T* du = d_u_.get(padded * I);
  enc1_.backward(d1, du);
  robot_inputs_backward(du, dx);
}

// dh_n = (dz's own part) + (1/N) Σ over the window's robots of dz's context
// part, the sum in robot order.
template <class T>
void SetDiscriminatorNet<T>::team_context_backward(const T* dz, T* dh) {
  const int N = shape_.robots, H = shape_.hidden;
  const auto cols = static_cast<Eigen::Index>(batch_) * N;
  ConstMatrixMap<T> dzm(dz, 2 * H, cols);
  MatrixMap<T> dhm(dh, H, cols);
  const T inv_n = T(1) / static_cast<T>(N);
  VectorMap<T> s(context_.get(static_cast<std::size_t>(H)), H);
  for (int b = 0; b < batch_; ++b) {
    const auto first = static_cast<Eigen::Index>(b) * N;
    s = dzm.col(first).tail(H);
    for (int n = 1; n < N; ++n) s += dzm.col(first + n).tail(H);
    s *= inv_n;
    dhm.middleCols(first, N) = dzm.topRows(H).middleCols(first, N).colwise() + s;
  }
}

// u = [p, p − m] with m the mean over robots: dx = d_pos + d_off − (1/N) Σ_robots d_off.
template <class T>
void SetDiscriminatorNet<T>::robot_inputs_backward(const T* du, T* dx) const {
  const int N = shape_.robots, C = shape_.samples, I = shape_.robot_inputs();
  const T inv_n = T(1) / static_cast<T>(N);
  for (int b = 0; b < batch_; ++b)
    for (int c = 0; c < C; ++c)
      for (int a = 0; a < 3; ++a) {
        const T* first = du + static_cast<std::size_t>(b) * N * I;
        T off_sum = 0;
        for (int n = 0; n < N; ++n) off_sum += first[static_cast<std::size_t>(n) * I + 3 * C + c * 3 + a];
        const T off_mean = off_sum * inv_n;
        for (int n = 0; n < N; ++n) {
          const T* col = first + static_cast<std::size_t>(n) * I;
          dx[((static_cast<std::size_t>(b) * C + c) * N + n) * 3 + a] = col[c * 3 + a] + col[3 * C + c * 3 + a] - off_mean;
        }
      }
}

template <class T>
std::array<Param<T>*, 8> SetDiscriminatorNet<T>::parameters() {
  return {&enc1_.weight(),   &enc1_.bias(),   &enc2_.weight(),   &enc2_.bias(),
          &score1_.weight(), &score1_.bias(), &score2_.weight(), &score2_.bias()};
}

template <class T>
std::array<const Param<T>*, 8> SetDiscriminatorNet<T>::parameters() const {
  return {&enc1_.weight(),   &enc1_.bias(),   &enc2_.weight(),   &enc2_.bias(),
          &score1_.weight(), &score1_.bias(), &score2_.weight(), &score2_.bias()};
}

template <class T>
std::vector<Param<T>*> SetDiscriminatorNet<T>::parameter_list() {
  return parameter_vector(parameters());
}

template <class T>
std::vector<const Param<T>*> SetDiscriminatorNet<T>::parameter_list() const {
  return parameter_vector(parameters());
}

template class SetDiscriminatorNet<float>;
template class SetDiscriminatorNet<double>;

}  // namespace privflock::nn
