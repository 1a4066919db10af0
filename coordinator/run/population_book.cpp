#include "coordinator/run/population_book.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "common/json_codec.hpp"
#include "coordinator/files/byte_io.hpp"

namespace privflock {

using json = nlohmann::json;

json FlightRef::record() const {
  return {{"task_id", task_id}, {"generation", generation},      {"index", index},
          {"seed", seed},       {"genes", genes},                {"F", number_or_null(flocking)},
          {"P", number_or_null(privacy)}, {"Y", number_or_null(genetic)}};
}

json FlightRef::checkpoint_json() const {
  return {{"task_id", task_id}, {"generation", generation}, {"index", index},           {"seed", seed},
          {"genes", genes},     {"F", exact_real(flocking)}, {"P", exact_real(privacy)}, {"Y", exact_real(genetic)}};
}

FlightRef FlightRef::from_checkpoint(const json& j, const std::string& what) {
  try {
    FlightRef r;
    r.task_id = integer_from<std::uint64_t>(j.at("task_id"), what + ".task_id");
    r.generation = integer_from<int>(j.at("generation"), what + ".generation");
    r.index = integer_from<int>(j.at("index"), what + ".index");
    r.seed = integer_from<std::uint64_t>(j.at("seed"), what + ".seed");
    r.genes = j.at("genes").get<std::vector<double>>();
    r.flocking = exact_real_from(j.at("F"), what + ".F");
    r.privacy = exact_real_from(j.at("P"), what + ".P");
    r.genetic = exact_real_from(j.at("Y"), what + ".Y");
    return r;
  } catch (const json::exception& e) {
    throw std::runtime_error(what + " is malformed: " + e.what());
  } catch (const CodecError& e) {
    throw std::runtime_error(e.what());
  }
}

void PopulationBook::consider_champion(const FlightRef& r) {
  if (!champion_flocking_ || r.flocking < champion_flocking_->flocking) champion_flocking_ = r;
  if (!champion_genetic_ || r.genetic < champion_genetic_->genetic) champion_genetic_ = r;
}

void PopulationBook::replace_population(std::span<const std::uint64_t> survivors,
                                        std::span<const std::uint64_t> offspring_ids,
                                        std::span<const FlightRef> offspring, std::span<const EvalOutcome> outcomes) {
  std::map<std::uint64_t, FlightRef> refs;
  std::map<std::uint64_t, StoredObservations> observations;
  for (const std::uint64_t id : survivors) {
    if (auto it = refs_.find(id); it != refs_.end()) {
      refs[id] = it->second;
      if (auto o = observations_.find(id); o != observations_.end()) observations[id] = std::move(o->second);
      continue;
    }
    const auto pos = std::find(offspring_ids.begin(), offspring_ids.end(), id);
    if (pos == offspring_ids.end())
      throw std::logic_error("population book: survivor " + std::to_string(id) + " is neither a parent nor offspring");
    const auto i = static_cast<std::size_t>(pos - offspring_ids.begin());
    refs[id] = offspring[i];
    const FlightResult& r = outcomes[i].result;
    if (r.status == FlightStatus::ok) observations[id] = {r.leader_id, r.robots, r.observation_samples, r.observations};
  }
  refs_ = std::move(refs);
  observations_ = std::move(observations);
}

std::vector<double> PopulationBook::rescore(std::span<const std::uint64_t> ids, std::span<const double> scores,
                                            const std::function<FlightScore(const FlightResult&)>& judge,
                                            const ObjectiveConfig& objective) {
  std::vector<double> fresh;
  for (std::size_t k = 0; k < ids.size(); ++k) {
    FlightRef& ref = refs_.at(ids[k]);
    const auto it = observations_.find(ids[k]);
    if (it == observations_.end()) {  // failed flight: stays worst
      fresh.push_back(scores[k]);
      continue;
    }
    FlightResult r;
    r.leader_id = it->second.leader_id;
    r.robots = it->second.robots;
    r.observation_samples = it->second.samples;
    r.observations = it->second.xyz;
    ref.privacy = judge(r).privacy_loss;
    ref.genetic = genetic_loss(ref.flocking, ref.privacy, objective);
    fresh.push_back(ref.genetic);
  }
  return fresh;
}

json PopulationBook::checkpoint_json() const {
  json refs = json::array();
  for (const auto& [id, r] : refs_) refs.push_back({{"id", id}, {"flight", r.checkpoint_json()}});
  auto champion = [](const std::optional<FlightRef>& c) { return c ? c->checkpoint_json() : json(nullptr); };
  return {{"population", refs},
          {"champion_min_F", champion(champion_flocking_)},
          {"champion_min_Y", champion(champion_genetic_)}};
}

std::string PopulationBook::encode_observations() const {
  ByteWriter w;
  w.u64(observations_.size());
  for (const auto& [id, o] : observations_) {
    w.u64(id);
    w.i64(o.leader_id);
    w.i64(o.robots);
    w.i64(o.samples);
    w.sized(std::string_view(reinterpret_cast<const char*>(o.xyz.data()), o.xyz.size() * sizeof(float)));
  }
  return w.take();
}

void PopulationBook::restore(const json& j, const std::string& observations) {
  refs_.clear();
  champion_flocking_.reset();
  champion_genetic_.reset();
  try {
    for (const json& r : j.at("population"))
      refs_[integer_from<std::uint64_t>(r.at("id"), "checkpoint population entry id")] =
          FlightRef::from_checkpoint(r.at("flight"), "checkpoint population entry");
    if (!j.at("champion_min_F").is_null())
      champion_flocking_ = FlightRef::from_checkpoint(j.at("champion_min_F"), "checkpoint champion_min_F");
    if (!j.at("champion_min_Y").is_null())
      champion_genetic_ = FlightRef::from_checkpoint(j.at("champion_min_Y"), "checkpoint champion_min_Y");
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("checkpoint population is malformed: ") + e.what());
  } catch (const CodecError& e) {
    throw std::runtime_error(std::string("checkpoint population is malformed: ") + e.what());
  }
  observations_.clear();
  ByteReader r(observations, "checkpoint parents' observations");
  const std::uint64_t n = r.u64("count");
  for (std::uint64_t i = 0; i < n; ++i) {
    const std::uint64_t id = r.u64("id");
    StoredObservations o;
    o.leader_id = static_cast<int>(r.i64("leader"));
    o.robots = static_cast<int>(r.i64("robots"));
    o.samples = static_cast<int>(r.i64("samples"));
    const std::string_view xyz = r.sized("positions");
    if (xyz.size() % sizeof(float) != 0) throw FileFormatError("checkpoint parents' observations: ragged positions");
    o.xyz.resize(xyz.size() / sizeof(float));
    if (!xyz.empty()) std::memcpy(o.xyz.data(), xyz.data(), xyz.size());
    observations_[id] = std::move(o);
  }
}

}  // namespace privflock
