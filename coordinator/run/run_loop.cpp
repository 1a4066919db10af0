#include "coordinator/run/run_loop.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include "common/atomic_file.hpp"
#include "common/chromosome.hpp"
#include "common/json_codec.hpp"
#include "common/objective.hpp"
#include "common/rng.hpp"
#include "coordinator/adversary/adversary.hpp"
#include "coordinator/ga/ga.hpp"
#include "coordinator/run/flight_scoring.hpp"
#include "coordinator/run/flight_tasks.hpp"
#include "coordinator/run/population_book.hpp"
#include "coordinator/run/run_checkpoint.hpp"
#include "coordinator/run/run_records.hpp"
#include "worker/simulator.hpp"
#include "worker/trajectory_csv.hpp"

namespace privflock {

namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::vector<double> gene_bounds(bool upper) {
  std::vector<double> v;
  for (const auto& g : kGeneSchema) v.push_back(upper ? g.upper : g.lower);
  return v;
}

// A flight's entry in the population book.
FlightRef flight_ref(const EvalTask& t, int generation, const Chromosome& genes, const ScoredFlight& s) {
  FlightRef r;
  r.task_id = t.task_id;
  r.generation = generation;
  r.index = t.index;
  r.seed = t.spec.seed;
  r.genes = genes;
  r.flocking = s.flocking;
  r.privacy = s.privacy();
  r.genetic = s.genetic;
  return r;
}

}  // namespace

struct RunLoop::State {
  State(const Experiment& e, RunDirectory& d, Evaluator& ev, ProgressDisplay& disp)
      : exp(e),
        dir(d),
        evaluator(ev),
        display(disp),
        ga(e.ga, gene_bounds(false), gene_bounds(true), derive_seed(e.seed, {seed_tag::ga})),
        adversary(e.discriminator, e.flight.robots, derive_seed(e.seed, {seed_tag::adversary})),
        pretrained(e.discriminator, e.flight.robots, derive_seed(e.seed, {seed_tag::adversary})) {}

  const Experiment exp;
  RunDirectory& dir;
  Evaluator& evaluator;
  ProgressDisplay& display;
  std::vector<StatusListener> listeners;

  // Checkpointed.
  RunState state;
  GeneticAlgorithm ga;
  Adversary adversary;
  Adversary pretrained;  // frozen after pretraining: the paper's second P
  PopulationBook book;

  // Not checkpointed.
  Clock::time_point started = Clock::now();

  std::uint64_t flights_total() const { return planned_flights(exp); }

  // --- Progress.

  RunStatus status(RunPhase phase, int generation, std::size_t batch_done, std::size_t batch_total) const {
    RunStatus st;
    ProgressSnapshot& p = st.snapshot;
    const auto& champion_f = book.champion_flocking();
    const auto& champion_y = book.champion_genetic();
    const EpochStats& epoch = state.last_epoch;
    p.phase = phase;
    p.generation = generation;
    p.generations_total = exp.ga.generations;
    p.batch_done = batch_done;
    p.batch_total = batch_total;
    p.flights_done = state.flights_done;
    p.flights_total = flights_total();
    p.best_flocking = champion_f ? champion_f->flocking : std::nan("");
    p.best_genetic = champion_y ? champion_y->genetic : std::nan("");
    p.accuracy = epoch.windows ? epoch.accuracy : std::nan("");
    p.held_out_accuracy = state.last_held_out.accuracy();
    const double elapsed = state.run_wall_s + seconds_since(started);
    st.flights_per_s = elapsed > 0 ? static_cast<double>(state.flights_done) / elapsed : 0;
    if (state.flights_done > 0 && flights_total() >= state.flights_done)
      p.eta_s = static_cast<double>(flights_total() - state.flights_done) / std::max(st.flights_per_s, 1e-9);
    st.best_privacy = champion_y ? champion_y->privacy : std::nan("");
    st.discriminator_loss = epoch.windows ? epoch.mean_loss : std::nan("");
    st.flights_failed = state.flights_failed;
    st.best_flocking_history = state.best_flocking_history;
    st.best_genetic_history = state.best_genetic_history;
    return st;
  }

  void notify(const RunStatus& st) {
    display.update(st.snapshot);
    for (auto& l : listeners) l(st);
  }

  // Evaluates a batch, counting each flight as it lands; returns outcomes in task order.
  std::vector<EvalOutcome> evaluate(const std::vector<EvalTask>& tasks, RunPhase phase, int generation) {
    notify(status(phase, generation, 0, tasks.size()));
    return evaluator.evaluate(tasks, [&](const EvalOutcome& o, std::size_t done, std::size_t total) {
      ++state.flights_done;
      if (o.result.status != FlightStatus::ok) ++state.flights_failed;
      state.flight_wall_sum_s += o.result.wall_time_s;
      notify(status(phase, generation, done, total));
    });
  }

  void checkpoint() {
    dir.write_bytes("discriminator.bin", adversary.weights_bytes());
    const std::string bytes = encode_run_checkpoint(exp, {state, ga, book, adversary, pretrained},
                                                    state.run_wall_s + seconds_since(started), dir.offsets());
    write_file_atomic(dir.checkpoint_path(), bytes);
  }

  // --- Phases.

  void pretrain() {
    const PretrainConfig& pc = exp.pretrain;
    if (!pc.weights.empty()) {
      adversary.load_weights(pc.weights);
      state.pretrain_report = {{"weights", pc.weights}, {"flights", 0}};
      display.milestone("pretraining: discriminator weights from " + pc.weights);
      dir.write_json("pretrain.json", state.pretrain_report);
      return;
    }
    if (pc.flights == 0) {
      state.pretrain_report = {{"flights", 0}, {"epochs", 0}};
      dir.write_json("pretrain.json", state.pretrain_report);
      return;
    }
    const auto t0 = Clock::now();
    const std::vector<EvalTask> tasks = pretrain_tasks(exp, state.next_task_id);
    display.milestone("pretraining: " + std::to_string(pc.flights) + " flights on " + evaluator.describe());
    const auto outcomes = evaluate(tasks, RunPhase::pretrain, 0);
    const double flights_s = seconds_since(t0);

    const PretrainSplit split = pretrain_split(exp, tasks.size());
    const PretrainData data = pretrain_data(outcomes, split);
    for (std::size_t i = 0; i < tasks.size(); ++i)
      dir.append_flight(pretrain_flight_record(tasks[i], outcomes[i], score_flocking_only(outcomes[i].result, exp.objective),
                                               split.held_out[i], exp.objective));

    const auto t1 = Clock::now();
    const WindowSet held_out_windows = adversary.windows_of(data.test);
    json history = pretrain_epochs(data.train, held_out_windows);
    const double held_out = adversary.accuracy_on(held_out_windows);
    const json held_out_by = held_out_breakdown(tasks, outcomes, data.test_ids);
    state.pretrain_report = {{"flights", pc.flights},
                             {"failed_flights", data.failed},
                             {"crashed_flights_left_out", data.crashed},
                             {"train_flights", data.train_flights},
                             {"test_flights", data.test.size()},
                             {"train_windows", data.train.count()},
                             {"test_windows", held_out_windows.count()},
                             {"epochs", pc.epochs},
                             {"train_loss", number_or_null(state.last_epoch.mean_loss)},
                             {"train_accuracy", number_or_null(state.last_epoch.accuracy)},
                             {"test_accuracy", number_or_null(held_out)},
                             {"test_accuracy_by", held_out_by},
                             {"chance", 1.0 / exp.flight.robots},
                             {"history", history}};
    dir.write_json("pretrain.json", state.pretrain_report);
    dir.append_timing({{"phase", "pretrain"}, {"flights_s", flights_s}, {"training_s", seconds_since(t1)}});
  }

  // Pretraining's data: the training windows, the held-out flights, and the
  // flights left out.
  struct PretrainData {
    WindowSet train;
    std::vector<const FlightResult*> test;
    std::vector<std::size_t> test_ids;  // task positions of `test`
    int failed = 0, crashed = 0, train_flights = 0;
  };

  PretrainData pretrain_data(const std::vector<EvalOutcome>& outcomes, const PretrainSplit& split) const {
    PretrainData d;
    for (std::size_t k = 0; k < split.order.size(); ++k) {
      const std::size_t i = split.order[k];
      const FlightResult& r = outcomes[i].result;
      if (r.status != FlightStatus::ok) {
        ++d.failed;
        continue;
      }
      // A crashed flight is no flocking to learn from, and its leader is
      // often the one robot still flying: it would teach and flatter the
      // network with a cue that is not motion.
      if (r.stats.crashed_robots > 0) {
        ++d.crashed;
        continue;
      }
      if (k < split.test_count) {
        d.test.push_back(&r);
        d.test_ids.push_back(i);
      } else {
        append_windows(d.train, training_windows(r, i));
        ++d.train_flights;
      }
    }
    return d;
  }

  // Held-out accuracy on subsets of the held-out flights: each trajectory
  // class, and the flights that flock well (F <= κ) or not, with their
  // flight and window counts.
  json held_out_breakdown(const std::vector<EvalTask>& tasks, const std::vector<EvalOutcome>& outcomes,
                          const std::vector<std::size_t>& test_ids) {
    json by = json::object();
    auto add = [&](const std::string& name, auto&& keep) {
      std::vector<const FlightResult*> subset;
      for (const std::size_t i : test_ids)
        if (keep(tasks[i], outcomes[i].result)) subset.push_back(&outcomes[i].result);
      const WindowSet w = adversary.windows_of(subset);
      by[name] = {{"accuracy", number_or_null(adversary.accuracy_on(w))},
                  {"flights", subset.size()},
                  {"windows", w.count()}};
    };
    for (const TrajectoryKind kind : exp.pretrain.trajectories)
      add(to_string(kind), [&](const EvalTask& t, const FlightResult&) { return t.spec.flight.trajectory == kind; });
    auto flocks = [&](const FlightResult& r) { return flocking_loss(r.stats, exp.objective) <= exp.objective.kappa; };
    add("F_at_most_kappa", [&](const EvalTask&, const FlightResult& r) { return flocks(r); });
    add("F_above_kappa", [&](const EvalTask&, const FlightResult& r) { return !flocks(r); });
    return by;
  }

  // Pretraining flight i's training windows: pretrain.windows_per_flight at
  // random starts (seeded per flight), or every disjoint window for 0.
  WindowSet training_windows(const FlightResult& r, std::size_t i) const {
    const int per_flight = exp.pretrain.windows_per_flight;
    if (per_flight == 0) return adversary.windows_of({&r});
    Rng rng(derive_seed(exp.seed, {seed_tag::pretrain_windows, static_cast<std::uint64_t>(i)}));
    return sample_windows(r, exp.discriminator.samples_per_window(), per_flight, rng);
  }

  // Pretraining's epochs on `train`, reporting held-out accuracy on `test`
  // about 15 times; returns that history.
  json pretrain_epochs(const WindowSet& train, const WindowSet& test) {
    const int epochs = exp.pretrain.epochs;
    json history = json::array();
    const int every = std::max(1, epochs / 15);
    state.last_epoch = adversary.pretrain(train, exp.pretrain, [&](int epoch, const EpochStats& r) {
      if (epoch % every != 0 && epoch != epochs) return;
      const double held = adversary.accuracy_on(test);
      history.push_back({{"epoch", epoch}, {"loss", r.mean_loss}, {"train_accuracy", r.accuracy},
                         {"test_accuracy", number_or_null(held)}});
      display.milestone("pretraining epoch " + std::to_string(epoch) + "/" + std::to_string(epochs) + ": loss " +
                        std::to_string(r.mean_loss) + ", train accuracy " + std::to_string(r.accuracy) +
                        (test.count() == 0 ? "" : ", held-out accuracy " + std::to_string(held)));
    });
    return history;
  }

  // One generation: 0 evaluates the initial population, g ≥ 1 evolves.
  void generation(int g) {
    const auto t0 = Clock::now();
    const bool initial = g == 0;
    const RunPhase phase = initial ? RunPhase::initial : RunPhase::evolve;
    const std::vector<Chromosome> xs = initial ? ga.random_population() : ga.make_offspring();
    std::vector<std::uint64_t> offspring_ids = initial ? std::vector<std::uint64_t>{} : ga.offspring_ids();
    const std::vector<EvalTask> tasks = generation_tasks(exp, xs, g, state.next_task_id);
    const auto outcomes = evaluate(tasks, phase, g);
    const double flights_s = seconds_since(t0);

    // Score in task order with the adversary as it was before this generation's epoch.
    const auto t1 = Clock::now();
    std::vector<ScoredFlight> scores;
    std::vector<double> genetic;
    std::vector<FlightRef> refs;
    for (std::size_t i = 0; i < tasks.size(); ++i) {
      scores.push_back(score_flight(outcomes[i].result, adversary, pretrained, exp.objective));
      genetic.push_back(scores.back().genetic);
      dir.append_flight(flight_record(tasks[i], outcomes[i], phase, scores.back(), exp.objective));
      refs.push_back(flight_ref(tasks[i], g, xs[i], scores.back()));
    }
    if (!initial && exp.ga.rescore_parents) rescore_parents();
    for (std::size_t i = 0; i < tasks.size(); ++i)
      if (scores[i].ok) book.consider_champion(refs[i]);
    if (initial)
      ga.set_population(xs, genetic);
    else
      ga.reinsert(genetic);
    if (initial) offspring_ids = ga.ids();  // the initial population's ids, in order
    book.replace_population(ga.ids(), offspring_ids, refs, outcomes);
    const double scoring_s = seconds_since(t1);

    // One discriminator epoch on the newest qualifying flights (task order).
    const auto t2 = Clock::now();
    for (std::size_t i = 0; i < tasks.size(); ++i)
      if (scores[i].ok && scores[i].flocking <= exp.discriminator.train_f_threshold)
        adversary.archive_flight(outcomes[i].result);
    state.last_epoch = adversary.train_generation();
    const double training_s = seconds_since(t2);

    record_generation(g, offspring_ids, tasks, xs, scores);
    // The timing line goes before the checkpoint so that a resume keeps it.
    dir.append_timing({{"generation", g}, {"flights_s", flights_s}, {"scoring_s", scoring_s},
                       {"training_s", training_s}, {"wall_s", seconds_since(t0)}});
    state.phase = RunPhase::evolve;
    checkpoint();
    log_generation(g);
    notify(status(phase, g, tasks.size(), tasks.size()));
  }

  void record_generation(int g, const std::vector<std::uint64_t>& offspring_ids, const std::vector<EvalTask>& tasks,
                         const std::vector<Chromosome>& xs, const std::vector<ScoredFlight>& scores) {
    const auto& champion_f = book.champion_flocking();
    state.best_flocking_history.push_back(champion_f ? champion_f->flocking : std::nan(""));
    state.best_genetic_history.push_back(ga.best_score());
    state.last_held_out = held_out_tally(scores);
    if (g >= 1) state.held_out_evolved += state.last_held_out;
    const std::vector<int> archive_labels = adversary.archive_labels();
    GenerationRecord r;
    r.generation = g;
    r.offspring_ids = offspring_ids;
    r.tasks = tasks;
    r.genes = xs;
    r.scores = scores;
    r.population_ids = ga.ids();
    r.population_scores = ga.scores();
    r.best = ga.best_index();
    r.book = &book;
    r.epoch = state.last_epoch;
    r.archived_flights = adversary.archived_flights();
    r.held_out = state.last_held_out;
    r.archive_labels = archive_labels;
    r.flights_done = state.flights_done;
    r.flights_failed = state.flights_failed;
    dir.append_generation(generation_record(r));
  }

  void log_generation(int g) {
    const FlightRef& best = book.at(ga.ids()[ga.best_index()]);
    const auto& champion_f = book.champion_flocking();
    char buf[256];
    std::snprintf(buf, sizeof buf,
                  "generation %d/%d: best Y %.4f (F %.4f, P %.4f), champion F %.4f, disc held-out %.1f%% (train %.1f%%)",
                  g, exp.ga.generations, ga.best_score(), best.flocking, best.privacy,
                  champion_f ? champion_f->flocking : std::nan(""), 100.0 * state.last_held_out.accuracy(),
                  100.0 * state.last_epoch.accuracy);
    display.milestone(buf);
  }

  // `rescore_parents`: P and Υ of every parent from its stored windows,
  // judged by the current discriminator; F is unchanged.
  void rescore_parents() {
    ga.set_scores(book.rescore(ga.ids(), ga.scores(),
                               [&](const FlightResult& r) { return adversary.judge(r, exp.objective); },
                               exp.objective));
  }

  // A champion re-simulated at full rate into champions/NAME.csv.
  json resimulate(const std::optional<FlightRef>& ref, const std::string& name) {
    if (!ref) return nullptr;
    FlightTrace trace;
    const FlightSpec spec = flight_spec(exp, ref->genes, ref->seed, exp.flight.trajectory, true);
    const FlightResult r = simulate_flight(spec, &trace);
    const std::string csv = "champions/" + name + ".csv";
    dir.write_bytes(csv, trajectory_csv(trace));
    json j = ref->record();
    j["csv"] = csv;
    j["leader"] = r.leader_id;
    j["resimulated_F"] =
        number_or_null(r.status == FlightStatus::ok ? flocking_loss(r.stats, exp.objective) : std::nan(""));
    return j;
  }

  json finish() {
    const auto t0 = Clock::now();
    const json summary = {
        {"experiment", exp.name},
        {"generations", ga.generation()},
        {"flights_done", state.flights_done},
        {"flights_failed", state.flights_failed},
        {"pretrain", state.pretrain_report},
        {"champion_min_F", resimulate(book.champion_flocking(), "min_F")},
        {"champion_min_Y", resimulate(book.champion_genetic(), "min_Y")},
        {"best", {{"genes", ga.best()}, {"Y", number_or_null(ga.best_score())}}},
        {"discriminator", discriminator_summary(state.last_epoch, state.last_held_out, state.held_out_evolved,
                                                exp.flight.robots)}};
    dir.write_json("summary.json", summary);
    state.phase = RunPhase::finished;
    checkpoint();
    dir.append_timing({{"phase", "finish"}, {"wall_s", seconds_since(t0)},
                       {"run_wall_s", state.run_wall_s + seconds_since(started)},
                       {"flight_wall_sum_s", state.flight_wall_sum_s}});
    return summary;
  }
};

RunLoop::RunLoop(const Experiment& e, RunDirectory& d, Evaluator& ev, ProgressDisplay& disp)
    : s_(std::make_unique<State>(e, d, ev, disp)) {
  d.write_json("experiment.json", to_json(e));
}

RunLoop::~RunLoop() = default;

void RunLoop::add_status_listener(StatusListener l) { s_->listeners.push_back(std::move(l)); }

void RunLoop::restore(const CheckpointFile& c) {
  State& s = *s_;
  restore_run_checkpoint(c, s.exp, s.state, s.ga, s.book, s.adversary, s.pretrained);
}

nlohmann::json RunLoop::run() {
  State& s = *s_;
  s.started = Clock::now();
  if (s.state.phase == RunPhase::pretrain) {
    s.pretrain();
    const std::string pretrained = s.adversary.weights_bytes();
    s.pretrained.set_weights(pretrained, "pretrained");
    s.dir.write_bytes("pretrained.bin", pretrained);
    s.state.phase = RunPhase::initial;
    s.checkpoint();
  }
  if (s.state.phase == RunPhase::initial) s.generation(0);
  while (s.ga.generation() < s.exp.ga.generations) s.generation(s.ga.generation() + 1);
  json summary = s.finish();
  s.notify(s.status(RunPhase::finished, s.ga.generation(), 0, 0));
  s.display.finish();
  return summary;
}

}  // namespace privflock
