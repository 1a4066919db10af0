#include "coordinator/run/run_checkpoint.hpp"

#include <cstdint>
#include <stdexcept>

#include "common/json_codec.hpp"

namespace privflock {

using json = nlohmann::json;

namespace {

constexpr int kCheckpointVersion = 4;

json exact_reals(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(exact_real(x));
  return a;
}

std::vector<double> exact_reals_from(const json& j, const std::string& what) {
  if (!j.is_array()) throw CodecError(what + " must be an array");
  std::vector<double> v;
  for (std::size_t i = 0; i < j.size(); ++i) v.push_back(exact_real_from(j[i], what + "[" + std::to_string(i) + "]"));
  return v;
}

json epoch_json(const EpochStats& e) {
  return {{"mean_loss", exact_real(e.mean_loss)}, {"accuracy", exact_real(e.accuracy)},
          {"windows", e.windows}, {"batches", e.batches}};
}

EpochStats epoch_from(const json& j) {
  EpochStats e;
  e.mean_loss = exact_real_from(j.at("mean_loss"), "last_epoch.mean_loss");
  e.accuracy = exact_real_from(j.at("accuracy"), "last_epoch.accuracy");
  e.windows = integer_from<int>(j.at("windows"), "last_epoch.windows");
  e.batches = integer_from<int>(j.at("batches"), "last_epoch.batches");
  return e;
}

json tally_json(const HeldOutTally& t) {
  return {{"correct", t.correct}, {"windows", t.windows}, {"flights", t.flights}};
}

HeldOutTally tally_from(const json& j) {
  HeldOutTally t;
  t.correct = j.at("correct").get<std::int64_t>();
  t.windows = j.at("windows").get<std::int64_t>();
  t.flights = j.at("flights").get<std::int64_t>();
  if (t.correct < 0 || t.windows < t.correct || t.flights < 0)
    throw CodecError("held_out: counts must satisfy 0 <= correct <= windows and flights >= 0");
  return t;
}

json mark_json(const AppendLog::Mark& m) { return {{"size", m.size}, {"digest", hex64(m.digest)}}; }

AppendLog::Mark mark_from(const json& j, const std::string& what) {
  AppendLog::Mark m;
  m.size = integer_from<std::int64_t>(j.at("size"), what + ".size");
  m.digest = hex64_from(j.at("digest"), what + ".digest");
  if (m.size < 0) throw CodecError(what + ".size must be >= 0");
  return m;
}

const std::string& blob(const CheckpointFile& c, const char* name) {
  auto it = c.blobs.find(name);
  if (it == c.blobs.end()) throw std::runtime_error(std::string("checkpoint lacks its \"") + name + "\" part");
  return it->second;
}

void restore_state(const json& j, RunState& s) {
  s.phase = run_phase_from(j.at("phase").get<std::string>());
  s.next_task_id = integer_from<std::uint64_t>(j.at("next_task_id"), "next_task_id");
  s.flights_done = integer_from<std::uint64_t>(j.at("flights_done"), "flights_done");
  s.flights_failed = integer_from<std::uint64_t>(j.at("flights_failed"), "flights_failed");
  s.pretrain_report = j.at("pretrain");
  s.best_flocking_history = exact_reals_from(j.at("best_flocking_history"), "best_flocking_history");
  s.best_genetic_history = exact_reals_from(j.at("best_genetic_history"), "best_genetic_history");
  s.last_epoch = epoch_from(j.at("last_epoch"));
  s.last_held_out = tally_from(j.at("held_out").at("last"));
  s.held_out_evolved = tally_from(j.at("held_out").at("evolved"));
  s.flight_wall_sum_s = exact_real_from(j.at("flight_wall_sum_s"), "flight_wall_sum_s");
  s.run_wall_s = exact_real_from(j.at("run_wall_s"), "run_wall_s");
}

}  // namespace

std::string experiment_hash(const Experiment& e) { return fnv1a_hex(to_json(e).dump()); }

void check_checkpoint_identity(const CheckpointFile& c, const Experiment& e) {
  const json& j = c.state;
  // Read without get<>(): a value of another type must not throw a JSON exception, nor a float be cast.
  const auto v = j.find("version");
  if (v == j.end() || !v->is_number_integer() || *v != kCheckpointVersion)
    throw std::runtime_error("checkpoint version " + (v == j.end() ? std::string("0") : v->dump()) +
                             " is not supported (this build reads " + std::to_string(kCheckpointVersion) +
                             "); finish that run with the build that started it");
  auto text = [&j](const char* key, const char* otherwise) {
    const auto it = j.find(key);
    return it != j.end() && it->is_string() ? it->get<std::string>() : std::string(otherwise);
  };
  const std::string want = experiment_hash(e);
  const std::string have = text("experiment_hash", "");
  if (want != have) {
    throw std::runtime_error("the checkpoint was written by experiment \"" + text("experiment_name", "?") +
                             "\" (hash " + have + "), but this experiment file resolves to \"" + e.name + "\" (hash " +
                             want + "); resume with the same experiment file, or start a new run");
  }
}


std::string encode_run_checkpoint(const Experiment& e, const RunCheckpointParts& p, double run_wall_s,
                                  const LogOffsets& logs) {
  const RunState& s = p.state;
  CheckpointFile c;
  c.state = {{"version", kCheckpointVersion},
             {"experiment_name", e.name},
             {"experiment_hash", experiment_hash(e)},
             {"phase", to_string(s.phase)},
             {"next_task_id", s.next_task_id},
             {"flights_done", s.flights_done},
             {"flights_failed", s.flights_failed},
             {"pretrain", s.pretrain_report},
             {"ga", p.ga.to_json()},
             {"book", p.book.checkpoint_json()},
             {"best_flocking_history", exact_reals(s.best_flocking_history)},
             {"best_genetic_history", exact_reals(s.best_genetic_history)},
             {"last_epoch", epoch_json(s.last_epoch)},
             {"held_out", {{"last", tally_json(s.last_held_out)}, {"evolved", tally_json(s.held_out_evolved)}}},
             {"logs", {{"flights", mark_json(logs.flights)},
                       {"generations", mark_json(logs.generations)},
                       {"timings", mark_json(logs.timings)}}},
             {"flight_wall_sum_s", exact_real(s.flight_wall_sum_s)},
             {"run_wall_s", exact_real(run_wall_s)}};
  c.blobs["adversary"] = p.adversary.save_state();
  c.blobs["pretrained_weights"] = p.pretrained.weights_bytes();
  c.blobs["observations"] = p.book.encode_observations();
  return encode_checkpoint(c);
}

void restore_run_checkpoint(const CheckpointFile& c, const Experiment& e, RunState& state, GeneticAlgorithm& ga,
                            PopulationBook& book, Adversary& adversary, Adversary& pretrained) {
  check_checkpoint_identity(c, e);
  try {
    restore_state(c.state, state);
    ga = GeneticAlgorithm::from_json(c.state.at("ga"));
  } catch (const json::exception& ex) {
    throw std::runtime_error(std::string("checkpoint state is malformed: ") + ex.what());
  } catch (const std::invalid_argument& ex) {  // CodecError and the GA's own
    throw std::runtime_error(std::string("checkpoint state is malformed: ") + ex.what());
  }
  const auto b = c.state.find("book");
  if (b == c.state.end()) throw std::runtime_error("checkpoint state lacks the population book");
  book.restore(*b, blob(c, "observations"));
  adversary.restore_state(blob(c, "adversary"));
  pretrained.set_weights(blob(c, "pretrained_weights"), "checkpoint pretrained weights");
}

LogOffsets checkpoint_log_offsets(const CheckpointFile& c) {
  try {
    const json& o = c.state.at("logs");
    return {mark_from(o.at("flights"), "logs.flights"), mark_from(o.at("generations"), "logs.generations"),
            mark_from(o.at("timings"), "logs.timings")};
  } catch (const json::exception& ex) {
    throw std::runtime_error(std::string("checkpoint has no valid log marks: ") + ex.what());
  } catch (const CodecError& ex) {
    throw std::runtime_error(std::string("checkpoint has no valid log marks: ") + ex.what());
  }
}

RunPhase checkpoint_phase(const CheckpointFile& c) {
  const auto p = c.state.find("phase");
  if (p == c.state.end() || !p->is_string()) throw std::runtime_error("checkpoint has no phase");
  return run_phase_from(p->get<std::string>());
}

}  // namespace privflock
