// What a researcher sees while a run goes: on a terminal, one status line
// redrawn in place (generation, flights, best F, best Υ, the discriminator's
// held-out accuracy on the last generation's flights and its training
// accuracy, ETA); otherwise plain spdlog lines at milestones.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include "coordinator/run/run_status.hpp"

namespace privflock {

// Not thread-safe: the run loop's thread (or a progress callback it
// serialises) calls it.
class ProgressDisplay {
 public:
  // tty: redraw one line on stderr; otherwise log milestones only.
  explicit ProgressDisplay(bool tty);
  static bool stderr_is_tty();

  // Redraws the bar (at most ~10 times a second on a terminal).
  void update(const ProgressSnapshot& s);
  // Prints a line that stays (a finished generation, a phase change), above the bar.
  void milestone(const std::string& line);
  // Clears the bar before the program prints anything else.
  void finish();

 private:
  bool tty_;
  bool bar_shown_ = false;
  std::chrono::steady_clock::time_point last_draw_{};
  ProgressSnapshot last_;
};

// "1h02m", "3m05s", "12s", "?" for negative.
std::string format_duration(double seconds);

}  // namespace privflock
