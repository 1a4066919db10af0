// In-process evaluator: flights on a pool of threads, one flight per thread.
#pragma once

#include <atomic>

#include "coordinator/cluster/evaluator.hpp"

namespace privflock {

class LocalEvaluator final : public Evaluator {
 public:
  // threads <= 0 means one per hardware core.
  explicit LocalEvaluator(int threads);

  std::vector<EvalOutcome> evaluate(std::span<const EvalTask> tasks, const Progress& progress) override;
  void request_stop() override { stop_.store(true); }
  std::string describe() const override;
  int threads() const { return threads_; }

 private:
  int threads_;                 // constant after construction
  std::atomic<bool> stop_{false};
};

}  // namespace privflock
