#include "coordinator/run/run_loop.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <fstream>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include <spdlog/spdlog.h>

#include "common/atomic_file.hpp"
#include "common/chromosome.hpp"
#include "common/objective.hpp"
#include "common/rng.hpp"
#include "coordinator/adversary/adversary.hpp"
#include "coordinator/ga/ga.hpp"
#include "worker/simulator.hpp"

namespace privflock {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// Seed-derivation tags: each random stream of a run has its own path.
constexpr std::uint64_t kTagPretrainFlight = 1;
constexpr std::uint64_t kTagPretrainLeader = 2;
constexpr std::uint64_t kTagPretrainSplit = 3;
constexpr std::uint64_t kTagEvolveFlight = 4;
constexpr std::uint64_t kTagGa = 5;
constexpr std::uint64_t kTagAdversary = 6;

constexpr int kCheckpointVersion = 1;

enum class Stage { pretrain, initial, evolving, finished };

const char* stage_name(Stage s) {
  switch (s) {
    case Stage::pretrain: return "pretrain";
    case Stage::initial: return "initial";
    case Stage::evolving: return "evolving";
    case Stage::finished: return "finished";
  }
  return "?";
}

Stage stage_from(const std::string& n) {
  for (Stage s : {Stage::pretrain, Stage::initial, Stage::evolving, Stage::finished})
    if (n == stage_name(s)) return s;
  throw std::runtime_error("checkpoint: unknown stage \"" + n + "\"");
}

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// JSON has no NaN/inf: they become null.
json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }
double number_from(const json& j) {
  return j.is_null() ? std::numeric_limits<double>::quiet_NaN() : j.get<double>();
}

// One scored flight.
struct Score {
  bool ok = false;
  double flocking = kFailedLoss;  // F
  double privacy = 0;             // P
  double genetic = kFailedLoss;   // Υ
  FlightJudgement judgement;
};

// What the run keeps of a flight to re-score or re-simulate it.
struct FlightRef {
  std::uint64_t task_id = 0;
  int generation = 0;
  int index = 0;
  std::uint64_t seed = 0;
  std::vector<double> genes;
  double flocking = kFailedLoss, privacy = 0, genetic = kFailedLoss;

  json to_json() const {
    return {{"task_id", task_id}, {"generation", generation}, {"index", index},       {"seed", seed},
            {"genes", genes},     {"F", number_or_null(flocking)}, {"P", number_or_null(privacy)},
            {"Y", number_or_null(genetic)}};
  }
  static FlightRef from_json(const json& j) {
    FlightRef r;
    r.task_id = j.at("task_id").get<std::uint64_t>();
    r.generation = j.at("generation").get<int>();
    r.index = j.at("index").get<int>();
    r.seed = j.at("seed").get<std::uint64_t>();
    r.genes = j.at("genes").get<std::vector<double>>();
    r.flocking = number_from(j.at("F"));
    r.privacy = number_from(j.at("P"));
    r.genetic = number_from(j.at("Y"));
    return r;
  }
};

// Parents' observations, kept so `rescore_parents` can judge them again.
struct StoredObservations {
  int leader_id = 0;
  int robots = 0;
  int samples = 0;
  std::vector<float> xyz;
};

void put_u64(std::string& out, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xff));
}
std::uint64_t get_u64(const std::string& b, std::size_t& pos) {
  if (b.size() - pos < 8) throw std::runtime_error("checkpoint: parents blob truncated");
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b[pos + i])) << (8 * i);
  pos += 8;
  return v;
}

}  // namespace

struct RunLoop::State {
  State(const Experiment& e, RunDirectory& d, Evaluator& ev, ProgressDisplay& disp)
      : exp(e),
        dir(d),
        evaluator(ev),
        display(disp),
        ga(e.ga, lower_bounds(), upper_bounds(), derive_seed(e.seed, {kTagGa})),
        adversary(e.discriminator, e.flight.robots, derive_seed(e.seed, {kTagAdversary})) {}

  static std::vector<double> lower_bounds() {
    std::vector<double> v;
    for (const auto& g : kGeneSchema) v.push_back(g.lower);
    return v;
  }
  static std::vector<double> upper_bounds() {
    std::vector<double> v;
    for (const auto& g : kGeneSchema) v.push_back(g.upper);
    return v;
  }

  const Experiment exp;
  RunDirectory& dir;
  Evaluator& evaluator;
  ProgressDisplay& display;
  std::vector<StatusListener> listeners;

  // --- Checkpointed state.
  Stage stage = Stage::pretrain;
  GeneticAlgorithm ga;
  Adversary adversary;
  std::uint64_t next_task_id = 1;
  std::uint64_t flights_done = 0;
  std::uint64_t flights_failed = 0;
  json pretrain_report;
  std::map<std::uint64_t, FlightRef> population_refs;            // by GA id
  std::map<std::uint64_t, StoredObservations> population_obs;    // by GA id
  std::optional<FlightRef> champion_flocking, champion_genetic;  // min F, min Υ
  std::vector<double> best_flocking_history, best_genetic_history;
  EpochReport last_epoch;
  double flight_wall_sum_s = 0;  // not deterministic; only for ETA and timings
  double run_wall_s = 0;

  // --- Not checkpointed.
  Clock::time_point started = Clock::now();

  std::uint64_t flights_total() const {
    const std::uint64_t pre = exp.pretrain.weights.empty() ? static_cast<std::uint64_t>(exp.pretrain.flights) : 0;
    return pre + static_cast<std::uint64_t>(exp.ga.population) * static_cast<std::uint64_t>(exp.ga.generations + 1);
  }

  FlightSpec spec_for(const std::vector<double>& genes_vec, std::uint64_t seed, TrajectoryKind traj,
                      bool bounded) const {
    FlightSpec spec;
    spec.flight = exp.flight;
    spec.flight.trajectory = traj;
    spec.genes = bounded ? genes_from_vector(genes_vec) : genes_from_vector_unbounded(genes_vec);
    spec.observation_hz = exp.discriminator.rate_hz;
    spec.seed = seed;
    return spec;
  }

  Score score(const FlightResult& r) {
    Score s;
    if (r.status != FlightStatus::ok) return s;
    const double f = flocking_loss(r.stats, exp.objective);
    if (!std::isfinite(f)) return s;
    s.ok = true;
    s.flocking = f;
    s.judgement = adversary.judge(r);
    s.privacy = privacy_loss(s.judgement.mean_cross_entropy, exp.objective);
    s.genetic = genetic_loss(s.flocking, s.privacy, exp.objective);
    if (!std::isfinite(s.genetic)) s.genetic = kFailedLoss;
    return s;
  }

  // --- Progress.
  RunStatus status(const std::string& phase, int generation, std::size_t batch_done, std::size_t batch_total) const {
    RunStatus st;
    ProgressSnapshot& p = st.snapshot;
    p.phase = phase;
    p.generation = generation;
    p.generations_total = exp.ga.generations;
    p.batch_done = batch_done;
    p.batch_total = batch_total;
    p.flights_done = flights_done;
    p.flights_total = flights_total();
    p.best_flocking = champion_flocking ? champion_flocking->flocking : std::nan("");
    p.best_genetic = champion_genetic ? champion_genetic->genetic : std::nan("");
    p.accuracy = last_epoch.windows ? last_epoch.accuracy : std::nan("");
    const double elapsed = run_wall_s + seconds_since(started);
    st.flights_per_s = elapsed > 0 ? static_cast<double>(flights_done) / elapsed : 0;
    if (flights_done > 0 && flights_total() >= flights_done)
      p.eta_s = static_cast<double>(flights_total() - flights_done) / std::max(st.flights_per_s, 1e-9);
    st.best_privacy = champion_genetic ? champion_genetic->privacy : std::nan("");
    st.discriminator_loss = last_epoch.windows ? last_epoch.loss : std::nan("");
    st.flights_failed = flights_failed;
    st.best_flocking_history = best_flocking_history;
    st.best_genetic_history = best_genetic_history;
    return st;
  }

  void notify(const RunStatus& st) {
    display.update(st.snapshot);
    for (auto& l : listeners) l(st);
  }

  // Evaluates a batch, logging each flight as it lands; returns outcomes in task order.
  std::vector<EvalOutcome> evaluate(const std::vector<EvalTask>& tasks, const std::string& phase, int generation) {
    notify(status(phase, generation, 0, tasks.size()));
    auto outcomes = evaluator.evaluate(tasks, [&](const EvalOutcome& o, std::size_t done, std::size_t total) {
      ++flights_done;
      if (o.result.status != FlightStatus::ok) ++flights_failed;
      flight_wall_sum_s += o.result.wall_time_s;
      notify(status(phase, generation, done, total));
    });
    return outcomes;
  }

  json flight_line(const EvalTask& t, const EvalOutcome& o, const char* phase, const Score& s) const {
    json j{{"task_id", t.task_id},
           {"phase", phase},
           {"generation", t.generation},
           {"index", t.index},
           {"seed", t.spec.seed},
           {"trajectory", to_string(t.spec.flight.trajectory)},
           {"genes", to_vector(t.spec.genes)},
           {"status", o.result.status == FlightStatus::ok ? "ok" : "error"},
           {"leader", o.result.leader_id},
           {"worker", o.worker},
           {"attempts", o.attempts},
           {"wall_time_s", o.result.wall_time_s}};
    if (o.result.status != FlightStatus::ok) j["error"] = o.result.error;
    if (o.result.status == FlightStatus::ok) {
      const FlightStats& st = o.result.stats;
      const MetricVector m = metric_vector(st, exp.objective);
      json metrics = json::object();
      for (int i = 0; i < kMetricCount; ++i) metrics[kMetricNames[static_cast<std::size_t>(i)]] = m[static_cast<std::size_t>(i)];
      j["metrics"] = metrics;
      j["extras"] = {{"collisions", st.collisions},
                     {"min_separation_m", st.min_separation_m},
                     {"connected_fraction", st.connected_fraction},
                     {"speed_mean_mps", st.speed_mean_mps},
                     {"spacing_mean_m", st.spacing_mean_m}};
    }
    j["F"] = number_or_null(s.flocking);
    j["P"] = number_or_null(s.privacy);
    j["Y"] = number_or_null(s.genetic);
    if (s.ok) j["adversary"] = {{"accuracy", s.judgement.accuracy}, {"confidence", s.judgement.confidence},
                                {"windows", s.judgement.windows}};
    return j;
  }

  // --- Phases.

  void pretrain() {
    const PretrainConfig& pc = exp.pretrain;
    if (!pc.weights.empty()) {
      adversary.load_weights(pc.weights);
      pretrain_report = {{"weights", pc.weights}, {"flights", 0}};
      display.milestone("pretraining: discriminator weights from " + pc.weights);
      dir.write_json("pretrain.json", pretrain_report);
      return;
    }
    if (pc.flights == 0) {
      pretrain_report = {{"flights", 0}, {"epochs", 0}};
      dir.write_json("pretrain.json", pretrain_report);
      return;
    }
    const auto t0 = Clock::now();
    std::vector<EvalTask> tasks;
    for (int i = 0; i < pc.flights; ++i) {
      Rng leader_rng(derive_seed(exp.seed, {kTagPretrainLeader, static_cast<std::uint64_t>(i)}));
      const double lx = leader_rng.uniform(-1.0, 1.0);
      const double ly = leader_rng.uniform(-1.0, 1.0);
      const TrajectoryKind traj = pc.trajectories[static_cast<std::size_t>(i) % pc.trajectories.size()];
      EvalTask t;
      t.task_id = next_task_id++;
      t.generation = 0;
      t.index = i;
      t.spec = spec_for(to_vector(hand_tuned_genes(lx, ly)),
                        derive_seed(exp.seed, {kTagPretrainFlight, static_cast<std::uint64_t>(i)}), traj, false);
      tasks.push_back(std::move(t));
    }
    display.milestone("pretraining: " + std::to_string(pc.flights) + " hand-tuned flights on " +
                      evaluator.describe());
    const auto outcomes = evaluate(tasks, "pretrain", 0);
    const double flights_s = seconds_since(t0);

    // Held-out flights: a seeded shuffle of the flight indices.
    std::vector<std::size_t> order(tasks.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    Rng split(derive_seed(exp.seed, {kTagPretrainSplit}));
    for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[split.below(i)]);
    const std::size_t n_test = static_cast<std::size_t>(std::lround(pc.test_fraction * static_cast<double>(order.size())));
    std::vector<bool> held_out_flight(order.size(), false);
    for (std::size_t k = 0; k < n_test; ++k) held_out_flight[order[k]] = true;
    std::vector<const FlightResult*> train, test;
    int failed = 0;
    for (std::size_t k = 0; k < order.size(); ++k) {
      const FlightResult& r = outcomes[order[k]].result;
      if (r.status != FlightStatus::ok) {
        ++failed;
        continue;
      }
      (k < n_test ? test : train).push_back(&r);
    }
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      Score s;  // pretraining flights are not scored by the adversary
      if (outcomes[i].result.status == FlightStatus::ok) {
        s.ok = true;
        s.flocking = flocking_loss(outcomes[i].result.stats, exp.objective);
        s.genetic = s.flocking;
        s.privacy = std::nan("");
      }
      json line = flight_line(tasks[i], outcomes[i], "pretrain", s);
      line["held_out"] = held_out_flight[i];
      line.erase("P");
      line.erase("Y");
      line.erase("adversary");
      dir.append_flight(line);
    }

    const auto t1 = Clock::now();
    json history = json::array();
    const int every = std::max(1, pc.epochs / 15);
    const EpochReport last = adversary.train_on(train, pc.epochs, [&](int epoch, const EpochReport& r) {
      if (epoch % every == 0 || epoch == pc.epochs) {
        const double held = test.empty() ? std::nan("") : adversary.accuracy_on(test);
        history.push_back({{"epoch", epoch}, {"loss", r.loss}, {"train_accuracy", r.accuracy},
                           {"test_accuracy", number_or_null(held)}});
        display.milestone("pretraining epoch " + std::to_string(epoch) + "/" + std::to_string(pc.epochs) +
                          ": loss " + std::to_string(r.loss) + ", train accuracy " + std::to_string(r.accuracy) +
                          (test.empty() ? "" : ", held-out accuracy " + std::to_string(held)));
      }
    });
    last_epoch = last;
    const double held_out = test.empty() ? std::nan("") : adversary.accuracy_on(test);
    pretrain_report = {{"flights", pc.flights},
                       {"failed_flights", failed},
                       {"train_flights", train.size()},
                       {"test_flights", test.size()},
                       {"epochs", pc.epochs},
                       {"train_loss", number_or_null(last.loss)},
                       {"train_accuracy", number_or_null(last.accuracy)},
                       {"test_accuracy", number_or_null(held_out)},
                       {"history", history}};
    dir.write_json("pretrain.json", pretrain_report);
    dir.append_timing({{"phase", "pretrain"}, {"flights_s", flights_s}, {"training_s", seconds_since(t1)}});
  }

  // Builds the tasks of one generation's chromosomes.
  std::vector<EvalTask> generation_tasks(const std::vector<Chromosome>& xs, int generation) {
    std::vector<EvalTask> tasks;
    for (std::size_t i = 0; i < xs.size(); ++i) {
      EvalTask t;
      t.task_id = next_task_id++;
      t.generation = generation;
      t.index = static_cast<int>(i);
      t.spec = spec_for(xs[i],
                        derive_seed(exp.seed, {kTagEvolveFlight, static_cast<std::uint64_t>(generation),
                                               static_cast<std::uint64_t>(i)}),
                        exp.flight.trajectory, true);
      tasks.push_back(std::move(t));
    }
    return tasks;
  }

  // One generation: 0 evaluates the initial population, g ≥ 1 evolves.
  void generation(int g) {
    const auto t0 = Clock::now();
    const bool initial = g == 0;
    const std::vector<Chromosome> xs = initial ? ga.random_population() : ga.make_offspring();
    const std::vector<std::uint64_t> offspring_ids = initial ? std::vector<std::uint64_t>{} : ga.offspring_ids();
    const std::vector<EvalTask> tasks = generation_tasks(xs, g);
    const auto outcomes = evaluate(tasks, "gen", g);
    const double flights_s = seconds_since(t0);

    // Score in task order with the adversary as it was before this generation's epoch.
    const auto t1 = Clock::now();
    std::vector<Score> scores;
    std::vector<double> genetic;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      scores.push_back(score(outcomes[i].result));
      genetic.push_back(scores.back().genetic);
      dir.append_flight(flight_line(tasks[i], outcomes[i], initial ? "initial" : "evolve", scores.back()));
    }
    if (!initial && exp.ga.rescore_parents) rescore_parents();

    // Reinsertion; then remember the survivors' flights.
    std::vector<FlightRef> refs(tasks.size());
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      FlightRef& r = refs[i];
      r.task_id = tasks[i].task_id;
      r.generation = g;
      r.index = static_cast<int>(i);
      r.seed = tasks[i].spec.seed;
      r.genes = xs[i];
      r.flocking = scores[i].flocking;
      r.privacy = scores[i].privacy;
      r.genetic = scores[i].genetic;
      if (scores[i].ok) {
        if (!champion_flocking || r.flocking < champion_flocking->flocking) champion_flocking = r;
        if (!champion_genetic || r.genetic < champion_genetic->genetic) champion_genetic = r;
      }
    }
    std::map<std::uint64_t, FlightRef> new_refs;
    std::map<std::uint64_t, StoredObservations> new_obs;
    if (initial) {
      ga.set_population(xs, genetic);
    } else {
      ga.reinsert(genetic);
    }
    const std::vector<std::uint64_t>& ids = ga.ids();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      const std::uint64_t id = ids[k];
      if (auto it = population_refs.find(id); it != population_refs.end()) {
        new_refs[id] = it->second;
        if (auto o = population_obs.find(id); o != population_obs.end()) new_obs[id] = std::move(o->second);
        continue;
      }
      // A newcomer: offspring index i has id offspring_ids[i] (initial: ids in order).
      const std::size_t i = initial ? k
                                    : static_cast<std::size_t>(std::find(offspring_ids.begin(), offspring_ids.end(), id) -
                                                               offspring_ids.begin());
      new_refs[id] = refs[i];
      const FlightResult& r = outcomes[i].result;
      if (r.status == FlightStatus::ok) new_obs[id] = {r.leader_id, r.robots, r.observation_samples, r.observations};
    }
    population_refs = std::move(new_refs);
    population_obs = std::move(new_obs);
    const double scoring_s = seconds_since(t1);

    // One discriminator epoch on the newest qualifying flights (task order).
    const auto t2 = Clock::now();
    for (std::size_t i = 0; i < tasks.size(); ++i)
      if (scores[i].ok && scores[i].flocking <= exp.discriminator.train_f_threshold)
        adversary.archive_flight(outcomes[i].result);
    last_epoch = adversary.train_generation();
    const double training_s = seconds_since(t2);

    // Record.
    const std::size_t best = ga.best_index();
    const FlightRef& best_ref = population_refs.at(ga.ids()[best]);
    best_flocking_history.push_back(champion_flocking ? champion_flocking->flocking : std::nan(""));
    best_genetic_history.push_back(ga.best_score());
    json offspring = json::array();
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      offspring.push_back({{"id", initial ? ga.ids()[i] : offspring_ids[i]},
                           {"task_id", tasks[i].task_id},
                           {"genes", xs[i]},
                           {"ok", scores[i].ok},
                           {"F", number_or_null(scores[i].flocking)},
                           {"P", number_or_null(scores[i].privacy)},
                           {"Y", number_or_null(scores[i].genetic)}});
    }
    json population = json::array();
    for (std::size_t k = 0; k < ga.ids().size(); ++k) {
      const FlightRef& r = population_refs.at(ga.ids()[k]);
      population.push_back({{"id", ga.ids()[k]},
                            {"task_id", r.task_id},
                            {"F", number_or_null(r.flocking)},
                            {"P", number_or_null(r.privacy)},
                            {"Y", number_or_null(ga.scores()[k])}});
    }
    json line{{"generation", g},
              {"offspring", offspring},
              {"population", population},
              {"best", {{"id", ga.ids()[best]}, {"genes", ga.best()}, {"F", number_or_null(best_ref.flocking)},
                        {"P", number_or_null(best_ref.privacy)}, {"Y", number_or_null(ga.best_score())}}},
              {"champions", {{"min_F", champion_flocking ? champion_flocking->to_json() : json(nullptr)},
                             {"min_Y", champion_genetic ? champion_genetic->to_json() : json(nullptr)}}},
              {"discriminator", {{"loss", number_or_null(last_epoch.loss)},
                                 {"accuracy", number_or_null(last_epoch.accuracy)},
                                 {"windows", last_epoch.windows},
                                 {"archived_flights", adversary.archived_flights()}}},
              {"flights_done", flights_done},
              {"flights_failed", flights_failed}};
    dir.append_generation(line);

    // The timing line goes before the checkpoint so that a resume keeps it.
    dir.append_timing({{"generation", g}, {"flights_s", flights_s}, {"scoring_s", scoring_s},
                       {"training_s", training_s}, {"wall_s", seconds_since(t0)}});
    stage = Stage::evolving;
    checkpoint();
    char buf[256];
    std::snprintf(buf, sizeof buf, "generation %d/%d: best Y %.4f (F %.4f, P %.4f), champion F %.4f, disc acc %.1f%%",
                  g, exp.ga.generations, ga.best_score(), best_ref.flocking, best_ref.privacy,
                  champion_flocking ? champion_flocking->flocking : std::nan(""), 100.0 * last_epoch.accuracy);
    display.milestone(buf);
    notify(status("gen", g, tasks.size(), tasks.size()));
  }

  // `rescore_parents`: P and Υ of every parent from its stored windows,
  // judged by the current discriminator; F is unchanged.
  void rescore_parents() {
    std::vector<double> fresh;
    const auto& ids = ga.ids();
    for (std::size_t k = 0; k < ids.size(); ++k) {
      FlightRef& ref = population_refs.at(ids[k]);
      auto it = population_obs.find(ids[k]);
      if (it == population_obs.end()) {  // failed flight: stays worst
        fresh.push_back(ga.scores()[k]);
        continue;
      }
      FlightResult r;
      r.leader_id = it->second.leader_id;
      r.robots = it->second.robots;
      r.observation_samples = it->second.samples;
      r.observations = it->second.xyz;
      const FlightJudgement j = adversary.judge(r);
      ref.privacy = privacy_loss(j.mean_cross_entropy, exp.objective);
      ref.genetic = genetic_loss(ref.flocking, ref.privacy, exp.objective);
      fresh.push_back(ref.genetic);
    }
    ga.set_scores(fresh);
  }

  void finish(json& summary) {
    const auto t0 = Clock::now();
    auto resimulate = [&](const std::optional<FlightRef>& ref, const std::string& name) -> json {
      if (!ref) return nullptr;
      FlightTrace trace;
      const FlightSpec spec = spec_for(ref->genes, ref->seed, exp.flight.trajectory, true);
      const FlightResult r = simulate_flight(spec, &trace);
      std::string csv = "t,robot,x,y,z,vx,vy,vz,is_leader,tracking_error\n";
      char row[320];
      for (const TraceSample& s : trace.samples) {
        std::snprintf(row, sizeof row, "%.3f,%d,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%d,%.9g\n", s.t_s, s.robot, s.p_W.x,
                      s.p_W.y, s.p_W.z, s.v_W.x, s.v_W.y, s.v_W.z, s.is_leader ? 1 : 0, s.tracking_error_m);
        csv += row;
      }
      dir.write_bytes("champions/" + name + ".csv", csv);
      json j = ref->to_json();
      j["csv"] = "champions/" + name + ".csv";
      j["leader"] = r.leader_id;
      j["resimulated_F"] = number_or_null(r.status == FlightStatus::ok ? flocking_loss(r.stats, exp.objective)
                                                                       : std::nan(""));
      return j;
    };
    summary = {{"experiment", exp.name},
               {"generations", ga.generation()},
               {"flights_done", flights_done},
               {"flights_failed", flights_failed},
               {"pretrain", pretrain_report},
               {"champion_min_F", resimulate(champion_flocking, "min_F")},
               {"champion_min_Y", resimulate(champion_genetic, "min_Y")},
               {"best", {{"genes", ga.best()}, {"Y", number_or_null(ga.best_score())}}},
               {"discriminator", {{"loss", number_or_null(last_epoch.loss)},
                                  {"accuracy", number_or_null(last_epoch.accuracy)}}}};
    dir.write_json("summary.json", summary);
    stage = Stage::finished;
    checkpoint();
    dir.append_timing({{"phase", "finish"}, {"wall_s", seconds_since(t0)},
                       {"run_wall_s", run_wall_s + seconds_since(started)},
                       {"flight_wall_sum_s", flight_wall_sum_s}});
  }

  // --- Checkpoint.

  std::string encode_parents() const {
    std::string out;
    put_u64(out, population_obs.size());
    for (const auto& [id, o] : population_obs) {
      put_u64(out, id);
      put_u64(out, static_cast<std::uint64_t>(o.leader_id));
      put_u64(out, static_cast<std::uint64_t>(o.robots));
      put_u64(out, static_cast<std::uint64_t>(o.samples));
      put_u64(out, o.xyz.size());
      out.append(reinterpret_cast<const char*>(o.xyz.data()), o.xyz.size() * sizeof(float));
    }
    return out;
  }

  void decode_parents(const std::string& b) {
    std::size_t pos = 0;
    const std::uint64_t n = get_u64(b, pos);
    population_obs.clear();
    for (std::uint64_t i = 0; i < n; ++i) {
      const std::uint64_t id = get_u64(b, pos);
      StoredObservations o;
      o.leader_id = static_cast<int>(get_u64(b, pos));
      o.robots = static_cast<int>(get_u64(b, pos));
      o.samples = static_cast<int>(get_u64(b, pos));
      const std::uint64_t count = get_u64(b, pos);
      if (count > (b.size() - pos) / sizeof(float)) throw std::runtime_error("checkpoint: parents blob truncated");
      o.xyz.resize(count);
      std::memcpy(o.xyz.data(), b.data() + pos, count * sizeof(float));
      pos += count * sizeof(float);
      population_obs[id] = std::move(o);
    }
  }

  void checkpoint() {
    CheckpointFile c;
    json refs = json::array();
    for (const auto& [id, r] : population_refs) refs.push_back({{"id", id}, {"flight", r.to_json()}});
    const LogOffsets off = dir.offsets();
    c.state = {{"version", kCheckpointVersion},
               {"experiment_name", exp.name},
               {"experiment_hash", experiment_hash(exp)},
               {"stage", stage_name(stage)},
               {"next_task_id", next_task_id},
               {"flights_done", flights_done},
               {"flights_failed", flights_failed},
               {"pretrain", pretrain_report},
               {"ga", ga.to_json()},
               {"population_refs", refs},
               {"champion_min_F", champion_flocking ? champion_flocking->to_json() : json(nullptr)},
               {"champion_min_Y", champion_genetic ? champion_genetic->to_json() : json(nullptr)},
               {"best_flocking_history", best_flocking_history},
               {"best_genetic_history", best_genetic_history},
               {"last_epoch", {{"loss", number_or_null(last_epoch.loss)},
                               {"accuracy", number_or_null(last_epoch.accuracy)},
                               {"windows", last_epoch.windows}}},
               {"offsets", {{"flights", off.flights}, {"generations", off.generations}, {"timings", off.timings}}},
               {"flight_wall_sum_s", flight_wall_sum_s},
               {"run_wall_s", run_wall_s + seconds_since(started)}};
    // NaN in histories becomes null in JSON; restore() maps it back.
    c.blobs["adversary"] = adversary.save_state();
    c.blobs["parents"] = encode_parents();
    const std::string weights = adversary.weights_bytes();
    dir.write_bytes("discriminator.bin", weights);
    write_file_atomic(dir.checkpoint_path(), encode_checkpoint(c));
  }
};

RunLoop::RunLoop(const Experiment& e, RunDirectory& d, Evaluator& ev, ProgressDisplay& disp)
    : s_(std::make_unique<State>(e, d, ev, disp)) {
  d.write_json("experiment.json", to_json(e));
}

RunLoop::~RunLoop() = default;

void RunLoop::add_status_listener(StatusListener l) { s_->listeners.push_back(std::move(l)); }

std::string RunLoop::experiment_hash(const Experiment& e) { return fnv1a_hex(to_json(e).dump()); }

void RunLoop::restore(const CheckpointFile& c) {
  State& s = *s_;
  const json& j = c.state;
  if (j.value("version", 0) != kCheckpointVersion)
    throw std::runtime_error("checkpoint version " + std::to_string(j.value("version", 0)) + " is not supported");
  const std::string want = experiment_hash(s.exp);
  const std::string have = j.value("experiment_hash", std::string());
  if (want != have) {
    throw std::runtime_error("the checkpoint was written by experiment \"" + j.value("experiment_name", std::string("?")) +
                             "\" (hash " + have + "), but this experiment file resolves to \"" + s.exp.name +
                             "\" (hash " + want + "); resume with the same experiment file, or start a new run");
  }
  try {
    s.stage = stage_from(j.at("stage").get<std::string>());
    s.next_task_id = j.at("next_task_id").get<std::uint64_t>();
    s.flights_done = j.at("flights_done").get<std::uint64_t>();
    s.flights_failed = j.at("flights_failed").get<std::uint64_t>();
    s.pretrain_report = j.at("pretrain");
    s.ga = GeneticAlgorithm::from_json(j.at("ga"));
    s.population_refs.clear();
    for (const json& r : j.at("population_refs")) s.population_refs[r.at("id").get<std::uint64_t>()] = FlightRef::from_json(r.at("flight"));
    s.champion_flocking.reset();
    s.champion_genetic.reset();
    if (!j.at("champion_min_F").is_null()) s.champion_flocking = FlightRef::from_json(j.at("champion_min_F"));
    if (!j.at("champion_min_Y").is_null()) s.champion_genetic = FlightRef::from_json(j.at("champion_min_Y"));
    s.best_flocking_history.clear();
    for (const json& v : j.at("best_flocking_history")) s.best_flocking_history.push_back(number_from(v));
    s.best_genetic_history.clear();
    for (const json& v : j.at("best_genetic_history")) s.best_genetic_history.push_back(number_from(v));
    s.last_epoch.loss = number_from(j.at("last_epoch").at("loss"));
    s.last_epoch.accuracy = number_from(j.at("last_epoch").at("accuracy"));
    s.last_epoch.windows = j.at("last_epoch").at("windows").get<int>();
    s.flight_wall_sum_s = j.value("flight_wall_sum_s", 0.0);
    s.run_wall_s = j.value("run_wall_s", 0.0);
  } catch (const json::exception& e) {
    throw std::runtime_error(std::string("checkpoint state is malformed: ") + e.what());
  }
  auto blob = [&](const char* name) -> const std::string& {
    auto it = c.blobs.find(name);
    if (it == c.blobs.end()) throw std::runtime_error(std::string("checkpoint lacks its \"") + name + "\" part");
    return it->second;
  };
  s.adversary.restore_state(blob("adversary"));
  s.decode_parents(blob("parents"));
}

nlohmann::json RunLoop::run() {
  State& s = *s_;
  s.started = Clock::now();
  if (s.stage == Stage::pretrain) {
    s.pretrain();
    s.stage = Stage::initial;
    s.checkpoint();
  }
  if (s.stage == Stage::initial) s.generation(0);
  while (s.ga.generation() < s.exp.ga.generations) s.generation(s.ga.generation() + 1);
  json summary;
  s.finish(summary);
  s.display.finish();
  return summary;
}

}  // namespace privflock
