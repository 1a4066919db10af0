// flock-monitor's outputs of a MonitorState: the dashboard as text for a given
// terminal width, and the JSON snapshot (--once --json) / event lines (--follow).
// Pure functions of their arguments (the time included), so they are unit-tested.
#pragma once

#include <string>

#include <nlohmann/json.hpp>

#include "tools/monitor_state.hpp"

namespace privflock::monitor {

struct RenderOptions {
  int width = 80;          // terminal columns; every line is at most this wide (>= 40 assumed, less is clamped)
  int height = 0;          // terminal rows; 0 = no limit. Lines beyond are replaced by "... N more lines"
  bool unicode = true;     // block characters and Υ; false = plain ASCII ('#', '.', "Y")
  int domain = 73;         // shown in the header and the "nothing yet" messages
  std::string run_filter;  // only this run ("" = every run)
  std::string clock;       // wall-clock text for the header (e.g. "12:03:44"); "" = none
};

// The dashboard: lines separated by '\n' (no trailing newline, no escapes),
// each at most `width` columns (counting one column per code point).
std::string render_dashboard(const MonitorState& state, const RenderOptions& options, TimePoint now);

// A bar of `cells` columns filled to `fraction` (clamped to [0, 1]).
std::string progress_bar(double fraction, int cells, bool unicode);
// One character per value, scaled from the min to the max of `values`; the last
// `max_cells` values only. Non-finite values are shown as a space.
std::string sparkline(const std::vector<double>& values, int max_cells, bool unicode);
// Columns a UTF-8 string takes (one per code point).
int display_width(const std::string& s);
// `s` cut to at most `width` columns, ending in "~" when cut.
std::string truncate(const std::string& s, int width);

// {"domain", "runs": [every RunProgress field + "seconds_since_heard",
// "coordinator_gone", "incompatible_workers"], "workers": [every WorkerStatus
// field + "seconds_since_heard", "lost", "presence", "gone_reason",
// "incompatible_runs"]}. Enums as lower-case names, NaN as null, calibration
// digests as 16 hex digits ("" for none).
nlohmann::json snapshot_json(const MonitorState& state, int domain, TimePoint now,
                             const std::string& run_filter = "");
// One event as JSON: {"event", "id", "text", ...}; `timestamp` is added by the caller.
nlohmann::json event_json(const MonitorEvent& e);

}  // namespace privflock::monitor
