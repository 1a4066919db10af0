#include "tools/eval/observer.hpp"

#include <cmath>
#include <stdexcept>

namespace privflock::eval {

namespace {
constexpr std::uint64_t kNoiseTag = 0x0B5E'4015E;
constexpr std::uint64_t kOrderTag = 0x0B5E'0DE4;
}  // namespace

void add_observation_noise(FlightResult& flight, double variance, Rng& rng) {
  if (!(variance >= 0) || !std::isfinite(variance))
    throw std::invalid_argument("noise variance must be a finite number >= 0, got " + std::to_string(variance));
  if (variance == 0) return;
  const double sd = std::sqrt(variance);
  for (float& p : flight.observations) p = static_cast<float>(p + sd * rng.normal());
}

WindowSet observe(const FlightResult& flight, int samples_per_window, const Observer& observer,
                  std::uint64_t flight_key) {
  FlightResult seen = flight;
  Rng noise(derive_seed(observer.seed, {kNoiseTag, flight_key}));
  add_observation_noise(seen, observer.noise_variance, noise);
  WindowSet w = make_windows(seen, samples_per_window);
  if (observer.order == ObservationOrder::shuffled) {
    Rng order(derive_seed(observer.seed, {kOrderTag, flight_key}));
    shuffle_robot_order(w, order);
  }
  return w;
}

}  // namespace privflock::eval
