#include "coordinator/app/signal_stopper.hpp"

#include <csignal>
#include <cstdio>
#include <cstdlib>

namespace privflock {

SignalStopper::SignalStopper() {
  sigemptyset(&set_);
  sigaddset(&set_, SIGINT);
  sigaddset(&set_, SIGTERM);
  // A shell starts background jobs with SIGINT ignored, and an ignored signal
  // is discarded before sigwait() can see it: restore the default first.
  std::signal(SIGINT, SIG_DFL);
  std::signal(SIGTERM, SIG_DFL);
  pthread_sigmask(SIG_BLOCK, &set_, nullptr);
  thread_ = std::thread([this] {
    int sig = 0;
    while (sigwait(&set_, &sig) == 0) {
      if (done_.load()) return;
      if (stopping_.exchange(true)) {
        std::fprintf(stderr, "\nsecond signal: exiting now (the last checkpoint is intact)\n");
        std::_Exit(130);
      }
      std::fprintf(stderr, "\nstopping: abandoning the flights in progress ...\n");
      if (Evaluator* ev = evaluator_.load()) ev->request_stop();
    }
  });
}

SignalStopper::~SignalStopper() {
  done_.store(true);
  pthread_kill(thread_.native_handle(), SIGTERM);
  thread_.join();
}

void SignalStopper::attach(Evaluator* ev) {
  evaluator_.store(ev);
  if (ev && stopping_.load()) ev->request_stop();
}

}  // namespace privflock
