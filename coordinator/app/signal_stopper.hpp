// SIGINT / SIGTERM for a coordinator: handled on one thread of their own,
// which asks the attached evaluator to stop; a second signal exits at once
// (exit 130; the last checkpoint is intact).
#pragma once

#include <signal.h>

#include <atomic>
#include <thread>

#include "coordinator/cluster/evaluator.hpp"

namespace privflock {

class SignalStopper {
 public:
  // Blocks SIGINT and SIGTERM in every thread: construct it before any other
  // thread starts (threads inherit the mask).
  SignalStopper();
  ~SignalStopper();
  SignalStopper(const SignalStopper&) = delete;
  SignalStopper& operator=(const SignalStopper&) = delete;

  // True once a signal came.
  bool stopping() const { return stopping_.load(); }
  // The evaluator to stop (nullptr: none); a signal that came earlier stops
  // it at once. Any thread.
  void attach(Evaluator* ev);

 private:
  sigset_t set_{};
  std::thread thread_;
  std::atomic<bool> done_{false}, stopping_{false};
  std::atomic<Evaluator*> evaluator_{nullptr};
};

}  // namespace privflock
