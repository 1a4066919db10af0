#include "coordinator/run/progress_display.hpp"

#include <unistd.h>

#include <cmath>

#include <spdlog/spdlog.h>

namespace privflock {

std::string format_duration(double s) {
  if (!(s >= 0) || !std::isfinite(s)) return "?";
  const long t = std::lround(s);
  char buf[32];
  if (t >= 3600) std::snprintf(buf, sizeof buf, "%ldh%02ldm", t / 3600, (t / 60) % 60);
  else if (t >= 60) std::snprintf(buf, sizeof buf, "%ldm%02lds", t / 60, t % 60);
  else std::snprintf(buf, sizeof buf, "%lds", t);
  return buf;
}

namespace {
std::string num(double v, const char* f = "%.3f") {
  if (std::isnan(v)) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}
}  // namespace

ProgressDisplay::ProgressDisplay(bool tty) : tty_(tty) {}

bool ProgressDisplay::stderr_is_tty() { return ::isatty(STDERR_FILENO) == 1; }

void ProgressDisplay::update(const ProgressSnapshot& s) {
  last_ = s;
  if (!tty_) return;
  const auto now = std::chrono::steady_clock::now();
  if (bar_shown_ && s.batch_done != s.batch_total && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  constexpr int kWidth = 20;
  const double frac = s.batch_total ? static_cast<double>(s.batch_done) / static_cast<double>(s.batch_total) : 0.0;
  const int filled = static_cast<int>(frac * kWidth);
  std::string bar(static_cast<std::size_t>(filled), '#');
  bar.append(static_cast<std::size_t>(kWidth - filled), '.');
  const bool gen = s.phase == RunPhase::initial || s.phase == RunPhase::evolve;
  const std::string where = gen ? "gen " + std::to_string(s.generation) + "/" + std::to_string(s.generations_total)
                                : s.phase == RunPhase::finished ? "done" : to_string(s.phase);
  std::fprintf(stderr, "\r\033[K%s [%s] %zu/%zu  flights %llu/%llu  F %s  Y %s  held-out %s (train %s)  ETA %s",
               where.c_str(), bar.c_str(), s.batch_done, s.batch_total, static_cast<unsigned long long>(s.flights_done),
               static_cast<unsigned long long>(s.flights_total), num(s.best_flocking).c_str(),
               num(s.best_genetic).c_str(), num(s.held_out_accuracy * 100.0, "%.1f%%").c_str(),
               num(s.accuracy * 100.0, "%.1f%%").c_str(), format_duration(s.eta_s).c_str());
  std::fflush(stderr);
  bar_shown_ = true;
}

void ProgressDisplay::milestone(const std::string& line) {
  if (tty_ && bar_shown_) {
    std::fprintf(stderr, "\r\033[K");
    bar_shown_ = false;
  }
  spdlog::info("{}", line);
  if (tty_) update(last_);
}

void ProgressDisplay::finish() {
  if (tty_ && bar_shown_) {
    std::fprintf(stderr, "\r\033[K");
    std::fflush(stderr);
    bar_shown_ = false;
  }
}

}  // namespace privflock
