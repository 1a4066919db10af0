#include "common/wire.hpp"

#include <cmath>
#include <limits>

#include <nlohmann/json.hpp>

namespace privflock {

namespace {

constexpr double FlightStats::* kStatFields[] = {
    &FlightStats::alignment_mean,   &FlightStats::alignment_var,      &FlightStats::speed_mean_mps,
    &FlightStats::speed_var,        &FlightStats::spacing_mean_m,     &FlightStats::spacing_var,
    &FlightStats::spacing_var_mean, &FlightStats::tracking_error_mean_m, &FlightStats::tracking_error_var,
    &FlightStats::min_separation_m, &FlightStats::connected_fraction, &FlightStats::first_crash_s,
};
constexpr int FlightStats::* kCountFields[] = {
    &FlightStats::collisions,
    &FlightStats::contact_steps,
    &FlightStats::crashed_robots,
};
// After the doubles and the counts: leader_crashed (0 or 1).
static_assert(std::size(kStatFields) + std::size(kCountFields) + 1 == kWireStatsCount,
              "stats = doubles, counts, leader_crashed");

// A count the stats carry (collisions, contact steps, crashed robots), or -1
// when it is not a whole number in [0, INT_MAX] (result_problem refuses such a result).
int as_count(double v) {
  if (!(v >= 0 && v <= std::numeric_limits<int>::max()) || v != std::floor(v)) return -1;
  return static_cast<int>(v);
}

}  // namespace

idl::FlightSpec to_idl(const FlightSpec& spec) {
  idl::FlightSpec w;
  w.flight_json(to_json(spec.flight).dump());
  w.observation_hz(spec.observation_hz);
  w.seed(spec.seed);
  w.genes(to_vector(spec.genes));
  w.leader_id(spec.leader_id);
  return w;
}

namespace {

FlightConfig decode_flight_section(const std::string& text) {
  nlohmann::json j;
  try {
    j = parse_json_strict(text, "spec.flight");
  } catch (const ConfigError& e) {
    throw ConfigError(std::string("spec.flight_json: ") + e.what());
  }
  return parse_flight(j, "spec.flight");
}

// Everything of a spec but its flight section, which `spec` already holds.
FlightSpec decode_spec_rest(const idl::FlightSpec& w, FlightSpec spec) {
  check_observation_rate(w.observation_hz(), "spec.observation_hz");
  spec.observation_hz = w.observation_hz();
  spec.seed = w.seed();
  // The hand-tuned controller's radii lie outside the GA's bounds, so bounds are
  // the GA's business; the wire checks count and finiteness.
  spec.genes = genes_from_vector_unbounded(w.genes());
  if (w.leader_id() < -1 || w.leader_id() >= spec.flight.robots)
    throw ConfigError("spec.leader_id must be -1 or in [0, " + std::to_string(spec.flight.robots - 1) + "], got " +
                      std::to_string(w.leader_id()));
  spec.leader_id = w.leader_id();
  return spec;
}

}  // namespace

FlightSpec from_idl(const idl::FlightSpec& w) {
  FlightSpec spec;
  spec.flight = decode_flight_section(w.flight_json());
  return decode_spec_rest(w, std::move(spec));
}

FlightSpec from_idl(const idl::FlightSpec& w, FlightSectionCache& cache) {
  // No valid section is empty, so an empty cache never matches.
  if (cache.json.empty() || cache.json != w.flight_json()) {
    cache.json.clear();
    cache.flight = decode_flight_section(w.flight_json());  // throws: the cache stays empty
    cache.json = w.flight_json();
  }
  FlightSpec spec;
  spec.flight = cache.flight;
  return decode_spec_rest(w, std::move(spec));
}

idl::FlightResult to_idl(const FlightResult& r) {
  FlightResult copy = r;
  return to_idl(std::move(copy));
}

idl::FlightResult to_idl(FlightResult&& r) {
  idl::FlightResult w;
  w.status(r.status == FlightStatus::ok ? idl::RESULT_OK : idl::RESULT_ERROR);
  w.error(r.error);
  w.leader_id(r.leader_id);
  std::vector<double> stats;
  stats.reserve(kWireStatsCount);
  for (auto field : kStatFields) stats.push_back(r.stats.*field);
  for (auto field : kCountFields) stats.push_back(static_cast<double>(r.stats.*field));
  stats.push_back(r.stats.leader_crashed ? 1.0 : 0.0);
  w.stats(std::move(stats));
  w.robots(static_cast<std::uint32_t>(r.robots));
  w.observation_samples(static_cast<std::uint32_t>(r.observation_samples));
  w.observations(std::move(r.observations));
  w.wall_time_s(r.wall_time_s);
  return w;
}

FlightResult from_idl(const idl::FlightResult& w) {
  FlightResult r;
  r.status = w.status() == idl::RESULT_OK ? FlightStatus::ok : FlightStatus::error;
  r.error = w.error();
  if (w.status() == idl::RESULT_HANDED_BACK && r.error.empty()) r.error = "handed back";
  r.leader_id = w.leader_id();
  const auto& s = w.stats();
  if (s.size() == kWireStatsCount) {  // result_problem() refuses any other size
    std::size_t k = 0;
    for (auto field : kStatFields) r.stats.*field = s[k++];
    for (auto field : kCountFields) r.stats.*field = as_count(s[k++]);
    r.stats.leader_crashed = s[k] != 0.0;
  }
  r.robots = static_cast<int>(w.robots());
  r.observation_samples = static_cast<int>(w.observation_samples());
  r.observations = w.observations();
  r.wall_time_s = w.wall_time_s();
  return r;
}

std::string result_problem(const idl::FlightResult& w, int expected_robots, int expected_samples) {
  if (w.status() != idl::RESULT_OK) return "";  // errors and hand-backs carry no payload to judge
  if (w.stats().size() != kWireStatsCount)
    return "stats has " + std::to_string(w.stats().size()) + " values, expected " + std::to_string(kWireStatsCount);
  for (std::size_t i = 0; i < w.stats().size(); ++i)
    if (!std::isfinite(w.stats()[i])) return "stats[" + std::to_string(i) + "] is not finite";
  for (std::size_t i = std::size(kStatFields); i + 1 < kWireStatsCount; ++i)
    if (as_count(w.stats()[i]) < 0)
      return "stats[" + std::to_string(i) + "] (a count) is not a whole number in [0, 2^31), got " +
             std::to_string(w.stats()[i]);
  if (w.stats().back() != 0.0 && w.stats().back() != 1.0)
    return "stats[" + std::to_string(kWireStatsCount - 1) + "] (leader crashed) is neither 0 nor 1, got " +
           std::to_string(w.stats().back());
  if (static_cast<int>(w.robots()) != expected_robots)
    return "robots is " + std::to_string(w.robots()) + ", expected " + std::to_string(expected_robots);
  if (expected_samples >= 0 && static_cast<int>(w.observation_samples()) != expected_samples)
    return "observation_samples is " + std::to_string(w.observation_samples()) + ", expected " +
           std::to_string(expected_samples);
  const std::size_t want = static_cast<std::size_t>(w.observation_samples()) * w.robots() * 3;
  if (w.observations().size() != want)
    return "observations has " + std::to_string(w.observations().size()) + " floats, expected " +
           std::to_string(want);
  for (float x : w.observations())
    if (!std::isfinite(x)) return "observations contain a non-finite value";
  if (w.leader_id() < 0 || w.leader_id() >= static_cast<int>(w.robots()))
    return "leader_id " + std::to_string(w.leader_id()) + " is out of range";
  return "";
}

}  // namespace privflock
