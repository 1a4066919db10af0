// Helpers shared by the discriminator tests: random tensors, finite
// differences, temporary directories, synthetic flights.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "common/flight.hpp"
#include "common/rng.hpp"
#include "coordinator/files/byte_io.hpp"
#include "coordinator/nn/discriminator_net.hpp"

namespace privflock::test {

// L = Σ r ⊙ y for a fixed random r, so dL/dy = r.
inline double dot(const std::vector<double>& a, const double* b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i) s += a[i] * b[i];
  return s;
}

inline std::vector<double> random_vector(std::size_t n, Rng& rng, double scale = 1.0) {
  std::vector<double> v(n);
  for (auto& x : v) x = rng.normal(0.0, scale);
  return v;
}

// Central-difference derivative of f() with respect to every entry of x,
// compared with `analytic` entry by entry.
struct GradCheck {
  double max_abs_error = 0;  // max |analytic − numeric|
  double max_excess = -1;    // max of |a − n| − (atol + rtol |n|); <= 0 passes
};

inline GradCheck check_gradient(std::vector<double>& x, const std::vector<double>& analytic,
                                const std::function<double()>& f, double h = 1e-6, double atol = 1e-6,
                                double rtol = 1e-4) {
  GradCheck r;
  for (std::size_t i = 0; i < x.size(); ++i) {
    const double keep = x[i];
    x[i] = keep + h;
    const double fp = f();
    x[i] = keep - h;
    const double fm = f();
    x[i] = keep;
    const double num = (fp - fm) / (2 * h);
    const double err = std::abs(analytic[i] - num);
    r.max_abs_error = std::max(r.max_abs_error, err);
    r.max_excess = std::max(r.max_excess, err - (atol + rtol * std::abs(num)));
  }
  return r;
}

// A fresh directory under the build tree, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& name) {
    path_ = std::filesystem::path(PRIVFLOCK_BINARY_DIR) / "tests" / ("tmp_" + name);
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// Synthetic windows (count × C × N × 3) where the leader moves differently:
// every robot drifts with a shared random velocity plus noise; the leader also
// moves ahead along x at 0.4 m per sample. Centred like real windows. Labels = leader.
inline void synthetic_windows(int count, int robots, int samples, Rng& rng, std::vector<float>& x,
                              std::vector<std::int32_t>& y) {
  x.assign(static_cast<std::size_t>(count) * samples * robots * 3, 0.f);
  y.assign(count, 0);
  for (int k = 0; k < count; ++k) {
    const int leader = static_cast<int>(rng.below(robots));
    y[k] = leader;
    double v[3] = {rng.normal(0, 1), rng.normal(0, 1), rng.normal(0, 0.2)};
    double start[16][3];
    for (int r = 0; r < robots && r < 16; ++r)
      for (int a = 0; a < 3; ++a) start[r][a] = rng.uniform(-4, 4);
    float* w = x.data() + static_cast<std::size_t>(k) * samples * robots * 3;
    double offset[3] = {0, 0, 0};
    for (int r = 0; r < robots; ++r)
      for (int a = 0; a < 3; ++a) offset[a] += start[r][a] / robots;
    for (int t = 0; t < samples; ++t)
      for (int r = 0; r < robots; ++r)
        for (int a = 0; a < 3; ++a) {
          double p = start[r][a] + v[a] * t * 0.5 + rng.normal(0, 0.05);
          if (r == leader && a == 0) p += 0.4 * t;  // the leader pulls ahead along x
          w[(t * robots + r) * 3 + a] = static_cast<float>(p - offset[a]);
        }
  }
}

// A small network for gradient checks and quick training tests.
inline nn::DiscriminatorShape small_shape() {
  nn::DiscriminatorShape s;
  s.robots = 4;
  s.samples = 3;
  s.channels = 3;
  s.hidden = 7;
  s.dropout = 0.5;
  return s;
}

// A flight whose positions are a known function of sample, robot and axis.
inline FlightResult fake_flight(int robots, int samples, int leader, float base = 0) {
  FlightResult f;
  f.robots = robots;
  f.observation_samples = samples;
  f.leader_id = leader;
  f.observations.resize(static_cast<std::size_t>(samples) * robots * 3);
  for (int t = 0; t < samples; ++t)
    for (int r = 0; r < robots; ++r)
      for (int a = 0; a < 3; ++a) f.observations[(t * robots + r) * 3 + a] = base + t * 10.f + r + a * 0.25f;
  return f;
}

// The message of the FileFormatError f() throws (or a note that it threw none).
inline std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const FileFormatError& e) {
    return e.what();
  }
  return "(no FileFormatError)";
}

}  // namespace privflock::test
