#include "coordinator/cluster/local_evaluator.hpp"

#include <algorithm>
#include <exception>
#include <mutex>
#include <thread>

#include "worker/simulator.hpp"

namespace privflock {

LocalEvaluator::LocalEvaluator(int threads)
    : threads_(threads > 0 ? threads : std::max(1, static_cast<int>(std::thread::hardware_concurrency()))) {}

std::string LocalEvaluator::describe() const {
  return std::to_string(threads_) + " local thread" + (threads_ == 1 ? "" : "s");
}

std::vector<EvalOutcome> LocalEvaluator::evaluate(std::span<const EvalTask> tasks, const Progress& progress) {
  std::vector<EvalOutcome> outcomes(tasks.size());
  std::atomic<std::size_t> next{0};
  std::mutex progress_mutex;  // serialises progress calls and `done`
  std::size_t done = 0;

  auto work = [&] {
    for (;;) {
      if (stop_.load()) return;
      const std::size_t i = next.fetch_add(1);
      if (i >= tasks.size()) return;
      EvalOutcome& out = outcomes[i];
      out.task_id = tasks[i].task_id;
      out.worker = "local";
      try {
        out.result = simulate_flight(tasks[i].spec);
      } catch (const std::exception& e) {  // simulate_flight reports errors as values; belt and braces
        out.result = FlightResult{};
        out.result.status = FlightStatus::error;
        out.result.error = e.what();
      }
      std::lock_guard lock(progress_mutex);
      ++done;
      if (progress) progress(out, done, tasks.size());
    }
  };

  const int n = std::min<int>(threads_, static_cast<int>(std::max<std::size_t>(tasks.size(), 1)));
  {
    std::vector<std::jthread> pool;
    for (int t = 1; t < n; ++t) pool.emplace_back(work);
    work();
  }
  if (stop_.load() && done < tasks.size()) throw EvaluationStopped();
  return outcomes;
}

}  // namespace privflock
