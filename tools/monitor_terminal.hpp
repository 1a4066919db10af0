// The terminal under flock-monitor's dashboard: alternate screen, hidden
// cursor, stdin in raw mode (no echo, no line buffering; Ctrl-C still raises
// SIGINT), all restored by restore() or the destructor. SIGINT / SIGTERM / SIGHUP
// only set a flag (quit_requested()); the caller's loop restores and exits.
// One per process; main thread only.
#pragma once

#include <string>

namespace privflock::monitor {

class Terminal {
 public:
  // Takes over stdout (must be a tty) and, when it is a tty, stdin.
  Terminal();
  ~Terminal();
  Terminal(const Terminal&) = delete;
  Terminal& operator=(const Terminal&) = delete;

  // Columns and rows of stdout's terminal (80 × 24 when unknown).
  int width() const;
  int height() const;
  // Replaces the screen's contents with `frame` (lines separated by '\n').
  void draw(const std::string& frame);
  // Waits up to `timeout_ms` for a key; the key, or -1 (timeout / no tty / signal).
  int read_key(int timeout_ms);
  // True once SIGINT, SIGTERM or SIGHUP arrived.
  static bool quit_requested();
  // Leaves the alternate screen, shows the cursor, restores stdin's mode. Idempotent.
  void restore();

  static bool stdout_is_tty();

 private:
  bool raw_stdin_ = false;
  bool restored_ = false;
  bool stdin_gone_ = false;
  struct Saved;
  Saved* saved_ = nullptr;  // original termios (owned)
};

}  // namespace privflock::monitor
