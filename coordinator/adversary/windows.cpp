#include "coordinator/adversary/windows.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <stdexcept>

#include "coordinator/files/tensor_file.hpp"

namespace privflock {
namespace {
constexpr std::array<char, 8> kSetMagic{'P', 'F', 'L', 'K', 'W', 'S', 'E', 'T'};
constexpr std::uint32_t kSetVersion = 1;
}  // namespace

namespace {

// Checks the flight's sizes; false for a flight that gives no windows (status error).
bool windows_possible(const FlightResult& flight, int samples_per_window, const char* who) {
  if (samples_per_window < 1)
    throw std::invalid_argument(std::string(who) + ": samples_per_window must be >= 1, got " +
                                std::to_string(samples_per_window));
  if (flight.status != FlightStatus::ok) return false;
  const int N = flight.robots, S = flight.observation_samples;
  if (N < 1 || S < 0) throw std::invalid_argument(std::string(who) + ": bad flight sizes N=" + std::to_string(N) +
                                                  " S=" + std::to_string(S));
  if (flight.observations.size() != static_cast<std::size_t>(S) * N * 3)
    throw std::invalid_argument(std::string(who) + ": observations hold " + std::to_string(flight.observations.size()) +
                                " values, expected S·N·3 = " + std::to_string(static_cast<std::size_t>(S) * N * 3));
  if (flight.leader_id < 0 || flight.leader_id >= N)
    throw std::invalid_argument(std::string(who) + ": leader_id " + std::to_string(flight.leader_id) + " not in [0, " +
                                std::to_string(N) + ")");
  return true;
}

// Appends the window of C samples starting at sample `start`, centred on the
// mean position of its first sample.
void append_window(const FlightResult& flight, int C, int start, WindowSet& w) {
  const int N = flight.robots;
  const std::size_t frame = static_cast<std::size_t>(N) * 3;
  const float* src = flight.observations.data() + static_cast<std::size_t>(start) * frame;
  const std::size_t at = w.data.size();
  w.data.resize(at + static_cast<std::size_t>(C) * frame);
  float* dst = w.data.data() + at;
  double offset[3] = {0, 0, 0};
  for (int r = 0; r < N; ++r)
    for (int a = 0; a < 3; ++a) offset[a] += src[r * 3 + a];
  for (double& o : offset) o /= N;
  for (std::size_t i = 0; i < static_cast<std::size_t>(C) * frame; ++i)
    dst[i] = static_cast<float>(static_cast<double>(src[i]) - offset[i % 3]);
  w.labels.push_back(flight.leader_id);
}

}  // namespace

WindowSet make_windows(const FlightResult& flight, int samples_per_window) {
  WindowSet w;
  w.samples = samples_per_window;
  w.robots = flight.robots;
  if (!windows_possible(flight, samples_per_window, "make_windows")) return w;
  const int C = samples_per_window, count = flight.observation_samples / C;
  w.data.reserve(static_cast<std::size_t>(count) * w.window_size());
  for (int k = 0; k < count; ++k) append_window(flight, C, k * C, w);
  return w;
}

WindowSet sample_windows(const FlightResult& flight, int samples_per_window, int count, Rng& rng) {
  WindowSet w;
  w.samples = samples_per_window;
  w.robots = flight.robots;
  if (!windows_possible(flight, samples_per_window, "sample_windows")) return w;
  const int C = samples_per_window, S = flight.observation_samples;
  if (S < C) return w;
  for (int k = 0; k < count; ++k)
    append_window(flight, C, static_cast<int>(rng.below(static_cast<std::uint64_t>(S - C + 1))), w);
  return w;
}

void append_windows(WindowSet& to, const WindowSet& from) {
  if (from.count() == 0) return;
  if (to.count() == 0 && to.data.empty()) {
    to.samples = from.samples;
    to.robots = from.robots;
  }
  if (to.samples != from.samples || to.robots != from.robots)
    throw std::invalid_argument("append_windows: windows of another shape");
  to.data.insert(to.data.end(), from.data.begin(), from.data.end());
  to.labels.insert(to.labels.end(), from.labels.begin(), from.labels.end());
}

void draw_robot_order(std::span<int> order, Rng& rng) {
  const int n = static_cast<int>(order.size());
  for (int i = 0; i < n; ++i) order[i] = i;
  for (int i = n - 1; i > 0; --i)
    std::swap(order[i], order[static_cast<int>(rng.below(static_cast<std::uint64_t>(i) + 1))]);
}

std::int32_t reorder_window(const float* window, int samples, std::span<const int> order, std::int32_t label,
                            float* out) {
  const int n = static_cast<int>(order.size());
  std::int32_t slot = -1;
  for (int i = 0; i < n; ++i)
    if (order[i] == label) slot = i;
  if (slot < 0) throw std::invalid_argument("reorder_window: label " + std::to_string(label) + " not in the order");
  for (int c = 0; c < samples; ++c) {
    const float* src = window + static_cast<std::size_t>(c) * n * 3;
    float* dst = out + static_cast<std::size_t>(c) * n * 3;
    for (int i = 0; i < n; ++i)
      for (int a = 0; a < 3; ++a) dst[i * 3 + a] = src[order[i] * 3 + a];
  }
  return slot;
}

void shuffle_robot_order(WindowSet& w, Rng& rng) {
  std::vector<int> order(static_cast<std::size_t>(w.robots));
  std::vector<float> copy(w.window_size());
  for (int k = 0; k < w.count(); ++k) {
    float* win = w.data.data() + static_cast<std::size_t>(k) * w.window_size();
    std::copy(win, win + w.window_size(), copy.begin());
    draw_robot_order(order, rng);
    w.labels[k] = reorder_window(copy.data(), w.samples, order, w.labels[k], win);
  }
}

TrainingSet::TrainingSet(int robots, int samples, int max_flights, double f_threshold)
    : robots_(robots), samples_(samples), max_flights_(max_flights), f_threshold_(f_threshold) {
  if (robots < 1 || samples < 1 || max_flights < 1)
    throw std::invalid_argument("TrainingSet: robots, samples and max_flights must be >= 1");
}

bool TrainingSet::add_flight(const FlightResult& flight, double flocking_loss) {
  if (flight.status != FlightStatus::ok) return false;
  if (flight.robots != robots_)
    throw std::invalid_argument("TrainingSet::add_flight: flight has " + std::to_string(flight.robots) +
                                " robots, the set " + std::to_string(robots_));
  if (!(flocking_loss <= f_threshold_)) return false;
  add_windows(make_windows(flight, samples_));
  return true;
}

void TrainingSet::add_windows(const WindowSet& w) {
  if (w.robots != robots_ || w.samples != samples_)
    throw std::invalid_argument("TrainingSet::add_windows: windows are N=" + std::to_string(w.robots) + " C=" +
                                std::to_string(w.samples) + ", the set N=" + std::to_string(robots_) +
                                " C=" + std::to_string(samples_));
  data_.insert(data_.end(), w.data.begin(), w.data.end());
  labels_.insert(labels_.end(), w.labels.begin(), w.labels.end());
  per_flight_.push_back(w.count());
  const std::size_t wsize = static_cast<std::size_t>(samples_) * robots_ * 3;
  while (static_cast<int>(per_flight_.size()) > max_flights_) {
    const std::size_t n = static_cast<std::size_t>(per_flight_.front());
    per_flight_.pop_front();
    data_.erase(data_.begin(), data_.begin() + static_cast<std::ptrdiff_t>(n * wsize));
    labels_.erase(labels_.begin(), labels_.begin() + static_cast<std::ptrdiff_t>(n));
  }
}

std::vector<int> TrainingSet::label_counts() const {
  std::vector<int> counts(static_cast<std::size_t>(robots_), 0);
  for (std::int32_t y : labels_) ++counts.at(static_cast<std::size_t>(y));
  return counts;
}

std::string TrainingSet::encode() const {
  TensorFile f;
  f.magic = kSetMagic;
  f.version = kSetVersion;
  f.header = {robots_, samples_, max_flights_, std::bit_cast<std::int64_t>(f_threshold_)};
  const auto count = static_cast<std::int64_t>(labels_.size());
  f.tensors.push_back(Tensor::from_f32("windows", {count, samples_, robots_, 3}, data_.data()));
  f.tensors.push_back(Tensor::from_i32("labels", {count}, labels_.data()));
  const std::vector<std::int32_t> per(per_flight_.begin(), per_flight_.end());
  f.tensors.push_back(Tensor::from_i32("flight_windows", {static_cast<std::int64_t>(per.size())}, per.data()));
  return encode_tensor_file(f);
}

TrainingSet TrainingSet::decode(std::string_view bytes, const std::string& source) {
  const TensorFile f = decode_tensor_file(bytes, kSetMagic, source);
  if (f.version != kSetVersion)
    throw FileFormatError(source + ": training-set version " + std::to_string(f.version) + " is not supported");
  if (f.header.size() != 4) throw FileFormatError(source + ": training-set header must have 4 values");
  for (int i = 0; i < 3; ++i)
    if (f.header[i] < 1 || f.header[i] > (1 << 30))
      throw FileFormatError(source + ": corrupt training-set header value " + std::to_string(f.header[i]));
  TrainingSet s(static_cast<int>(f.header[0]), static_cast<int>(f.header[1]), static_cast<int>(f.header[2]),
                std::bit_cast<double>(f.header[3]));
  const Tensor* w = f.find("windows");
  const Tensor* l = f.find("labels");
  const Tensor* p = f.find("flight_windows");
  if (!w || !l || !p) throw FileFormatError(source + ": training set lacks windows, labels or flight_windows");
  s.labels_ = l->to_i32();
  s.data_ = w->to_f32();
  const auto per = p->to_i32();
  const std::vector<std::int64_t> want{static_cast<std::int64_t>(s.labels_.size()), s.samples_, s.robots_, 3};
  if (w->shape != want)
    throw FileFormatError(source + ": windows have shape " + shape_string(w->shape) + ", expected " + shape_string(want));
  std::int64_t total = 0;
  for (auto n : per) {
    if (n < 0) throw FileFormatError(source + ": negative window count in flight_windows");
    total += n;
  }
  if (total != static_cast<std::int64_t>(s.labels_.size()) || static_cast<int>(per.size()) > s.max_flights_)
    throw FileFormatError(source + ": flight_windows do not add up to the window count");
  for (auto y : s.labels_)
    if (y < 0 || y >= s.robots_) throw FileFormatError(source + ": label " + std::to_string(y) + " out of range");
  s.per_flight_.assign(per.begin(), per.end());
  return s;
}

}  // namespace privflock
