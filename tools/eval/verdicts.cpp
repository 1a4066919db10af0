#include "tools/eval/verdicts.hpp"

#include <algorithm>
#include <cmath>

#include "common/rng.hpp"
#include "tools/eval/stats.hpp"

namespace privflock::eval {

namespace {

using nlohmann::json;

json num(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

// Flight indices with windows, in a seeded random order.
std::vector<std::size_t> shuffled_flights(std::span<const WindowSet> flights, Rng& rng) {
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < flights.size(); ++i)
    if (flights[i].count() > 0) order.push_back(i);
  for (std::size_t i = order.size(); i > 1; --i) std::swap(order[i - 1], order[rng.below(i)]);
  return order;
}

double majority_share(const WindowSet& train, std::span<const WindowSet> test) {
  std::vector<int> counts(static_cast<std::size_t>(train.robots), 0);
  for (auto y : train.labels) ++counts[static_cast<std::size_t>(y)];
  const auto commonest = static_cast<std::int32_t>(std::max_element(counts.begin(), counts.end()) - counts.begin());
  int hits = 0, total = 0;
  for (const WindowSet& w : test)
    for (auto y : w.labels) {
      hits += y == commonest;
      ++total;
    }
  return total ? static_cast<double>(hits) / total : std::nan("");
}

}  // namespace

Verdict judge(Adversary& adversary, std::span<const WindowSet> flights, const ObjectiveConfig& objective) {
  Verdict v;
  double privacy = 0, confidence = 0;
  for (const WindowSet& w : flights) {
    if (w.count() == 0) continue;
    const FlightScore s = adversary.judge_windows(w, objective);
    v.correct += static_cast<int>(std::lround(s.accuracy * s.windows));
    v.windows += s.windows;
    ++v.flights;
    privacy += s.privacy_loss;
    confidence += s.confidence * s.windows;
  }
  v.mean_privacy = v.flights ? privacy / v.flights : std::nan("");
  v.mean_confidence = v.windows ? confidence / v.windows : std::nan("");
  return v;
}

json verdict_json(const Verdict& v, int robots) {
  const Interval ci = wilson_interval(v.correct, v.windows);
  return {{"accuracy", v.windows ? json(static_cast<double>(v.correct) / v.windows) : json(nullptr)},
          {"correct", v.correct},
          {"windows", v.windows},
          {"flights", v.flights},
          {"wilson95", {ci.lo, ci.hi}},
          {"chance", 1.0 / robots},
          {"mean_P", num(v.mean_privacy)},
          {"mean_confidence", num(v.mean_confidence)}};
}

DiscriminatorConfig retrain_config(const Experiment& e, const RetrainOptions& o) {
  DiscriminatorConfig cfg = e.discriminator;
  cfg.architecture = o.architecture.value_or(cfg.architecture);
  cfg.observation_order = o.order.value_or(cfg.observation_order);
  return cfg;
}

Retrained retrain_and_test(const Experiment& e, std::span<const WindowSet> flights, const RetrainOptions& o) {
  Retrained r;
  Rng split(derive_seed(o.seed, {0}));
  const std::vector<std::size_t> order = shuffled_flights(flights, split);
  if (order.size() < 2) return r;
  const auto wanted = static_cast<std::size_t>(std::lround(o.train_fraction * static_cast<double>(order.size())));
  const std::size_t n_train = std::clamp<std::size_t>(wanted, 1, order.size() - 1);
  std::vector<std::size_t> train_ids(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(n_train));
  std::sort(train_ids.begin(), train_ids.end());  // training windows in flight order
  WindowSet train;
  for (std::size_t i : train_ids) append_windows(train, flights[i]);
  std::vector<std::size_t> test_ids(order.begin() + static_cast<std::ptrdiff_t>(n_train), order.end());
  std::sort(test_ids.begin(), test_ids.end());
  std::vector<WindowSet> test;
  for (std::size_t i : test_ids) test.push_back(flights[i]);

  Adversary fresh(retrain_config(e, o), e.flight.robots, derive_seed(o.seed, {1}));
  PretrainConfig pc = e.pretrain;
  pc.epochs = o.epochs;
  r.train_accuracy = fresh.pretrain(train, pc).accuracy;
  r.test = judge(fresh, test, e.objective);
  r.train_flights = static_cast<int>(n_train);
  r.train_windows = train.count();
  r.majority_baseline = majority_share(train, test);
  return r;
}

json retrained_json(const Retrained& r, int robots) {
  if (r.train_flights == 0) return nullptr;
  json j = verdict_json(r.test, robots);
  j["train_flights"] = r.train_flights;
  j["train_windows"] = r.train_windows;
  j["train_accuracy"] = num(r.train_accuracy);
  j["majority_baseline"] = num(r.majority_baseline);
  return j;
}

}  // namespace privflock::eval
