// What a researcher sees while a run goes: on a terminal, one status line
// redrawn in place (generation, flights, best F, best Υ, discriminator
// accuracy, ETA); otherwise plain spdlog lines at milestones.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

namespace privflock {

struct ProgressSnapshot {
  std::string phase;              // "pretrain", "gen", "done"
  int generation = 0;             // current generation (1-based), 0 in pretraining
  int generations_total = 0;
  std::size_t batch_done = 0;     // flights finished in this batch
  std::size_t batch_total = 0;
  std::uint64_t flights_done = 0; // whole run so far
  std::uint64_t flights_total = 0;
  double best_flocking = 0;       // best F so far (NaN: none yet)
  double best_genetic = 0;        // best Υ so far (NaN: none yet)
  double accuracy = 0;            // discriminator accuracy (NaN: unknown)
  double eta_s = -1;              // < 0 unknown
};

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
