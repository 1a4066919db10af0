#include "tools/eval/observer.hpp"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace privflock::eval {

namespace {
constexpr std::uint64_t kNoiseTag = 0x0B5E'4015E;
constexpr std::uint64_t kOrderTag = 0x0B5E'0DE4;
}  // namespace

const char* to_string(ObservationOrder order) { return order == ObservationOrder::index ? "index" : "shuffled"; }

ObservationOrder parse_order(const std::string& name) {
  if (name == "index") return ObservationOrder::index;
  if (name == "shuffled") return ObservationOrder::shuffled;
  throw std::invalid_argument("--order must be index or shuffled, got \"" + name + "\"");
}

void add_observation_noise(FlightResult& flight, double variance, Rng& rng) {
  if (!(variance >= 0) || !std::isfinite(variance))
    throw std::invalid_argument("noise variance must be a finite number >= 0, got " + std::to_string(variance));
  if (variance == 0) return;
  const double sd = std::sqrt(variance);
  for (float& p : flight.observations) p = static_cast<float>(p + sd * rng.normal());
}

std::int32_t shuffle_window(std::span<float> window, int samples, int robots, std::int32_t label, Rng& rng) {
  if (window.size() != static_cast<std::size_t>(samples) * robots * 3)
    throw std::invalid_argument("shuffle_window: window is not C × N × 3");
  std::vector<int> order(robots);
  for (int i = 0; i < robots; ++i) order[i] = i;
  for (int i = robots - 1; i > 0; --i) std::swap(order[i], order[rng.below(static_cast<std::uint64_t>(i) + 1)]);
  const std::vector<float> in(window.begin(), window.end());
  std::int32_t slot = -1;
  for (int i = 0; i < robots; ++i) {
    if (order[i] == label) slot = i;
    for (int t = 0; t < samples; ++t)
      for (int a = 0; a < 3; ++a)
        window[(static_cast<std::size_t>(t) * robots + i) * 3 + a] = in[(static_cast<std::size_t>(t) * robots + order[i]) * 3 + a];
  }
  return slot;
}

WindowSet observe(const FlightResult& flight, int samples_per_window, const Observer& observer,
                  std::uint64_t flight_key) {
  FlightResult seen = flight;
  Rng noise(derive_seed(observer.seed, {kNoiseTag, flight_key}));
  add_observation_noise(seen, observer.noise_variance, noise);
  WindowSet w = make_windows(seen, samples_per_window);
  if (observer.order == ObservationOrder::shuffled) {
    Rng order(derive_seed(observer.seed, {kOrderTag, flight_key}));
    const std::size_t per = w.window_size();
    for (int k = 0; k < w.count(); ++k)
      w.labels[k] = shuffle_window(std::span<float>(w.data).subspan(per * k, per), w.samples, w.robots, w.labels[k], order);
  }
  return w;
}

}  // namespace privflock::eval
