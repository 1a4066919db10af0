#include "coordinator/run/run_records.hpp"

#include <algorithm>
#include <cmath>

#include "common/json_codec.hpp"
#include "common/objective.hpp"

namespace privflock {

using json = nlohmann::json;

namespace {

json metrics_of(const FlightStats& st, const ObjectiveConfig& objective) {
  const MetricVector m = metric_vector(st, objective);
  json metrics = json::object();
  for (std::size_t i = 0; i < m.size(); ++i) metrics[kMetricNames[i]] = m[i];
  return metrics;
}

json extras_of(const FlightStats& st) {
  return {{"collisions", st.collisions},
          {"contact_steps", st.contact_steps},
          {"crashed_robots", st.crashed_robots},
          {"first_crash_s", st.first_crash_s < 0 ? json(nullptr) : json(st.first_crash_s)},
          {"leader_crashed", st.leader_crashed},
          {"min_separation_m", st.min_separation_m},
          {"connected_fraction", st.connected_fraction},
          {"speed_mean_mps", st.speed_mean_mps},
          {"spacing_mean_m", st.spacing_mean_m}};
}

// Largest count / total; NaN when the counts are all 0.
double majority_share(std::span<const int> counts) {
  std::int64_t total = 0;
  int largest = 0;
  for (int c : counts) {
    total += c;
    largest = std::max(largest, c);
  }
  return total > 0 ? static_cast<double>(largest) / static_cast<double>(total) : std::nan("");
}

json discriminator_record(const GenerationRecord& g) {
  return {{"loss", number_or_null(g.epoch.mean_loss)},
          {"accuracy", number_or_null(g.epoch.accuracy)},
          {"windows", g.epoch.windows},
          {"archived_flights", g.archived_flights},
          {"held_out_accuracy", number_or_null(g.held_out.accuracy())},
          {"held_out_windows", g.held_out.windows},
          {"held_out_flights", g.held_out.flights},
          {"chance", 1.0 / static_cast<double>(g.archive_labels.size())},
          {"archive_labels", g.archive_labels},
          {"majority_share", number_or_null(majority_share(g.archive_labels))}};
}

}  // namespace

double HeldOutTally::accuracy() const {
  return windows > 0 ? static_cast<double>(correct) / static_cast<double>(windows) : std::nan("");
}

HeldOutTally& HeldOutTally::operator+=(const HeldOutTally& o) {
  correct += o.correct;
  windows += o.windows;
  flights += o.flights;
  return *this;
}

HeldOutTally held_out_tally(std::span<const ScoredFlight> scores) {
  HeldOutTally t;
  for (const ScoredFlight& s : scores) {
    if (!s.ok || s.adversary.windows == 0) continue;
    // accuracy is correct / windows, so this recovers the count exactly.
    t.correct += std::llround(s.adversary.accuracy * s.adversary.windows);
    t.windows += s.adversary.windows;
    ++t.flights;
  }
  return t;
}

json flight_record(const EvalTask& t, const EvalOutcome& o, RunPhase phase, const ScoredFlight& s,
                   const ObjectiveConfig& objective) {
  const bool ok = o.result.status == FlightStatus::ok;
  json j{{"task_id", t.task_id},
         {"phase", to_string(phase)},
         {"generation", t.generation},
         {"index", t.index},
         {"seed", t.spec.seed},
         {"trajectory", to_string(t.spec.flight.trajectory)},
         {"genes", to_vector(t.spec.genes)},
         {"status", ok ? "ok" : "error"},
         {"leader", o.result.leader_id},
         {"worker", o.worker},
         {"attempts", o.attempts},
         {"wall_time_s", o.result.wall_time_s}};
  if (!ok) j["error"] = o.result.error;
  if (ok) {
    j["metrics"] = metrics_of(o.result.stats, objective);
    j["extras"] = extras_of(o.result.stats);
  }
  j["F"] = number_or_null(s.flocking);
  j["P"] = number_or_null(s.privacy());
  j["Y"] = number_or_null(s.genetic);
  if (s.ok)
    j["adversary"] = {{"accuracy", s.adversary.accuracy},
                      {"confidence", s.adversary.confidence},
                      {"windows", s.adversary.windows}};
  if (s.pretrained) {
    j["P_pretrained"] = number_or_null(s.pretrained->privacy_loss);
    j["pretrained_adversary"] = {{"accuracy", s.pretrained->accuracy}, {"confidence", s.pretrained->confidence}};
  }
  return j;
}

json pretrain_flight_record(const EvalTask& t, const EvalOutcome& o, const ScoredFlight& s, bool held_out,
                            const ObjectiveConfig& objective) {
  json j = flight_record(t, o, RunPhase::pretrain, s, objective);
  j["held_out"] = held_out;
  j.erase("P");
  j.erase("Y");
  j.erase("adversary");
  return j;
}

json champion_record(const std::optional<FlightRef>& champion) {
  return champion ? champion->record() : json(nullptr);
}

json generation_record(const GenerationRecord& g) {
  json offspring = json::array();
  for (std::size_t i = 0; i < g.tasks.size(); ++i) {
    offspring.push_back({{"id", g.offspring_ids[i]},
                         {"task_id", g.tasks[i].task_id},
                         {"genes", g.genes[i]},
                         {"ok", g.scores[i].ok},
                         {"F", number_or_null(g.scores[i].flocking)},
                         {"P", number_or_null(g.scores[i].privacy())},
                         {"Y", number_or_null(g.scores[i].genetic)}});
  }
  json population = json::array();
  for (std::size_t k = 0; k < g.population_ids.size(); ++k) {
    const FlightRef& r = g.book->at(g.population_ids[k]);
    population.push_back({{"id", g.population_ids[k]},
                          {"task_id", r.task_id},
                          {"F", number_or_null(r.flocking)},
                          {"P", number_or_null(r.privacy)},
                          {"Y", number_or_null(g.population_scores[k])}});
  }
  const std::uint64_t best_id = g.population_ids[g.best];
  const FlightRef& best = g.book->at(best_id);
  const double best_y = g.population_scores[g.best];
  return {{"generation", g.generation},
          {"offspring", offspring},
          {"population", population},
          {"best", {{"id", best_id}, {"genes", best.genes}, {"F", number_or_null(best.flocking)},
                    {"P", number_or_null(best.privacy)}, {"Y", number_or_null(best_y)}}},
          {"champions", {{"min_F", champion_record(g.book->champion_flocking())},
                         {"min_Y", champion_record(g.book->champion_genetic())}}},
          {"discriminator", discriminator_record(g)},
          {"flights_done", g.flights_done},
          {"flights_failed", g.flights_failed}};
}

json discriminator_summary(const EpochStats& last_epoch, const HeldOutTally& last_held_out,
                           const HeldOutTally& evolved, int robots) {
  return {{"loss", number_or_null(last_epoch.mean_loss)},
          {"accuracy", number_or_null(last_epoch.accuracy)},
          {"held_out_accuracy", number_or_null(last_held_out.accuracy())},
          {"held_out_accuracy_mean", number_or_null(evolved.accuracy())},
          {"chance", 1.0 / static_cast<double>(robots)}};
}

}  // namespace privflock
