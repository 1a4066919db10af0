#include "tools/monitor_render.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <map>
#include <set>

#include "common/dds.hpp"
#include "common/build_info.hpp"

namespace privflock::monitor {

namespace {

using json = nlohmann::json;

double seconds_between(TimePoint from, TimePoint to) { return std::chrono::duration<double>(to - from).count(); }

std::string fmt(const char* format, double v) {
  if (!std::isfinite(v)) return "-";
  char buf[48];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

// "0.4s", "12s", "3m05s", "1h02m"; "?" when negative or not finite.
std::string fmt_duration(double s) {
  if (!std::isfinite(s) || s < 0) return "?";
  char buf[32];
  if (s < 10) std::snprintf(buf, sizeof buf, "%.1fs", s);
  else if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s / 60), static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s / 3600), static_cast<int>(s / 60) % 60);
  return buf;
}

std::string upper(std::string s) {
  for (auto& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

// `s` truncated / padded with spaces to exactly `width` columns.
std::string pad(const std::string& s, int width, bool right_align = false) {
  std::string t = truncate(s, width);
  const int fill = width - display_width(t);
  if (fill <= 0) return t;
  return right_align ? std::string(static_cast<std::size_t>(fill), ' ') + t
                     : t + std::string(static_cast<std::size_t>(fill), ' ');
}

// `left` and `right` on one line of `width`, `left` truncated to make room.
std::string spread(const std::string& left, const std::string& right, int width) {
  const int rw = display_width(right);
  if (rw + 1 >= width) return truncate(left, width);
  return pad(left, width - rw - 1) + " " + right;
}

std::string repeat(const std::string& unit, int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += unit;
  return s;
}

// Evolved generations finished: the history holds generations 0 (the initial
// population) .. k-1, so k-1 of them; without a history, what the current one implies.
std::size_t finished_generations(const idl::RunProgress& p) {
  if (p.phase() == idl::PHASE_DONE) return p.generations_total();
  const std::size_t h = std::min(p.best_flocking_history().size(), p.best_genetic_history().size());
  if (h > 0) return std::min<std::size_t>(h - 1, p.generations_total());
  return p.generation() > 1 ? p.generation() - 1 : 0;
}

// "a, b and c"
std::string joined(const std::vector<std::string>& parts) {
  std::string out;
  for (std::size_t i = 0; i < parts.size(); ++i) {
    if (i > 0) out += i + 1 == parts.size() ? " and " : ", ";
    out += parts[i];
  }
  return out;
}

void render_run(const MonitorState& st, const RunEntry& r, const RenderOptions& o, TimePoint now,
                std::vector<std::string>& out) {
  const idl::RunProgress& p = r.progress;
  const int w = o.width;
  const std::string upsilon = o.unicode ? "\xce\xa5" : "Y";  // Υ
  std::string status = upper(to_string(p.phase()));
  if (r.coordinator_gone && p.phase() != idl::PHASE_DONE && p.phase() != idl::PHASE_FAILED)
    status += " (coordinator gone)";
  out.push_back(spread("Run " + p.experiment_name() + "  id " + p.run_id(), status, w));

  // Three bars: the current batch (this generation's or pretraining's
  // flights), generations (finished / total) and the whole run's flights.
  constexpr int kLabel = 22;  // "  " + 7-column label + " " + 11-column count + " "
  const int cells = std::max(5, w - kLabel - 2 - 5);
  auto bar_line = [&](const char* label, std::uint64_t done, std::uint64_t total) {
    const double f = total > 0 ? static_cast<double>(done) / static_cast<double>(total) : 0.0;
    char count[48];
    std::snprintf(count, sizeof count, "%llu/%llu", static_cast<unsigned long long>(done),
                  static_cast<unsigned long long>(total));
    char pct[16];
    std::snprintf(pct, sizeof pct, " %3d%%", static_cast<int>(std::floor(std::clamp(f, 0.0, 1.0) * 100.0)));
    out.push_back(truncate("  " + pad(label, 7) + " " + pad(count, 11, true) + " [" +
                               progress_bar(f, cells, o.unicode) + "]" + pct,
                           w));
  };
  bar_line("current", p.batch_done(), p.batch_total());  // this generation (or pretraining) batch
  bar_line("gens", finished_generations(p), p.generations_total());  // generations finished
  bar_line("flights", p.flights_done(), p.flights_total());         // the whole run's flights

  out.push_back(truncate("  in generation " + std::to_string(p.generation()) + " of " +
                             std::to_string(p.generations_total()) + "  " + fmt("%.2f", p.flights_per_s()) +
                             " flights/s  ETA " + fmt_duration(p.eta_s()) + "  failed " +
                             std::to_string(p.flights_failed()) + "  heard " +
                             fmt_duration(seconds_between(r.last_heard, now)) + " ago",
                         w));
  out.push_back(truncate("  best F " + fmt("%.4g", p.best_flocking_loss()) + "  best " + upsilon + " " +
                             fmt("%.4g", p.best_genetic_loss()) + "  best P " + fmt("%.4g", p.best_privacy_loss()) +
                             "  held-out " + fmt("%.1f%%", p.discriminator_held_out_accuracy() * 100.0) + " (train " +
                             fmt("%.1f%%", p.discriminator_accuracy() * 100.0) + ")",
                         w));
  const auto& hf = p.best_flocking_history();
  const auto& hg = p.best_genetic_history();
  if (hf.empty() && hg.empty()) {
    out.push_back(truncate("  (no finished generation yet)", w));
  } else {
    const int spark_cells = std::max(4, (w - 14) / 2);
    std::vector<double> vf(hf.begin(), hf.end()), vg(hg.begin(), hg.end());
    out.push_back(truncate("  F " + pad(sparkline(vf, spark_cells, o.unicode), spark_cells) + "    " + upsilon +
                               " " + sparkline(vg, spark_cells, o.unicode),
                           w));
  }
  const std::string digest = p.calibration_digest() == 0 ? "" : "calibration digest " + digest_hex(p.calibration_digest());
  if (!p.coordinator_host().empty())
    out.push_back(truncate("  coordinator on " + p.coordinator_host() + (digest.empty() ? "" : ", " + digest), w));
  else if (!digest.empty())
    out.push_back(truncate("  " + digest, w));
  // Workers this run's coordinator refuses (docs/flock-monitor.md).
  if (const auto refused = st.refused_workers(r); !refused.empty()) {
    std::vector<std::string> named;
    for (const auto& id : refused)
      named.push_back(id + " (digest " + digest_hex(st.workers().at(id).status.calibration_digest()) +
                      (o.unicode ? " \u2260 " : " != ") + digest_hex(p.calibration_digest()) + ")");
    out.push_back(truncate("  ! incompatible: " + joined(named), w));
  }
}

// The STATE column of a worker: its state, LOST / LEFT, or "incompatible"
// when every run still going with a calibration digest refuses it ("... (1 of
// 2 runs)" when only some do).
std::string worker_state(const MonitorState& st, const WorkerEntry& e) {
  if (e.presence != Presence::alive) return upper(to_string(e.presence));
  const std::size_t refusing = st.refusing_runs(e).size();
  if (refusing == 0) return to_string(e.status.state());
  std::size_t judging = 0;  // runs still going that advertise a digest
  for (auto& [id, r] : st.runs())
    judging += r.progress.calibration_digest() != 0 && !r.coordinator_gone &&
               r.progress.phase() != idl::PHASE_DONE && r.progress.phase() != idl::PHASE_FAILED;
  if (refusing >= judging) return "incompatible";
  return "incompatible (" + std::to_string(refusing) + " of " + std::to_string(judging) + " runs)";
}

// A worker's build in 8 columns: the first 7 hex digits of its commit, "*"
// after them when the tree was dirty; "?" when the worker did not say
// (WorkerStatus.build_id: VERSION+COMMIT[-dirty]/ARCH/COMPILER).
std::string short_build(const std::string& id) {
  if (id.empty()) return "?";
  const auto plus = id.find('+');
  const auto slash = id.find('/');
  if (plus == std::string::npos || slash == std::string::npos || slash < plus) return id.substr(0, 8);
  std::string commit = id.substr(plus + 1, slash - plus - 1);
  const bool dirty = commit.ends_with("-dirty");
  if (dirty) commit.resize(commit.size() - 6);
  return commit.substr(0, 7) + (dirty ? "*" : "");
}

void render_workers(const MonitorState& st, const RenderOptions& o, TimePoint now, std::vector<std::string>& out) {
  const int w = o.width;
  std::size_t slots = 0, busy = 0, alive = 0;
  std::map<std::string, int> builds;  // build id -> alive workers running it
  std::map<std::uint64_t, int> digests;  // calibration digest -> alive workers advertising it
  std::set<std::string> listed_builds;  // over every listed worker, lost ones too
  for (auto& [id, e] : st.workers()) {
    const std::string b = e.status.build_id().empty() ? "?" : e.status.build_id();
    listed_builds.insert(b);
    if (e.presence == Presence::alive) {
      ++alive;
      slots += e.status.slots();
      busy += e.status.busy();
      ++builds[b];
      ++digests[e.status.calibration_digest()];
    }
  }
  // The BUILD column (8 wide) when there is room for it, and always when the
  // listed workers run different builds; one build is named above the table.
  const bool build_column = w >= 100 || listed_builds.size() > 1;
  // The STATE column: 8 wide, wider for "incompatible ...".
  std::map<std::string, std::string> states;
  int state_w = 8;
  for (auto& [id, e] : st.workers()) {
    states[id] = worker_state(st, e);
    state_w = std::max(state_w, display_width(states[id]));
  }
  // Fixed columns: slots 5, busy 4, done 7, fl/s 6, fail 5, heard 6, state, plus 8 separators (+ build 8 and 1).
  const int flexible = std::max(12, w - 41 - state_w - (build_column ? 9 : 0));
  const int name_w = std::max(6, flexible * 11 / 20);
  const int host_w = std::max(4, flexible - name_w - 1);
  auto row = [&](const std::string& name, const std::string& host, const std::string& slots, const std::string& busy,
                 const std::string& done, const std::string& rate, const std::string& fail,
                 const std::string& heard, const std::string& build, const std::string& state) {
    return truncate(pad(name, name_w) + " " + pad(host, host_w) + " " + pad(slots, 5, true) + " " +
                        pad(busy, 4, true) + " " + pad(done, 7, true) + " " + pad(rate, 6, true) + " " +
                        pad(fail, 5, true) + " " + pad(heard, 6, true) + " " +
                        (build_column ? pad(build, 8) + " " : std::string()) + state,
                    w);
  };
  out.push_back(truncate("Workers: " + std::to_string(alive) + " alive, " + std::to_string(st.lost_workers()) +
                             " lost, " + std::to_string(busy) + "/" + std::to_string(slots) +
                             " slots busy (lost after " + fmt("%.1f", st.lost_after_s()) + " s silent)",
                         w));
  if (builds.size() == 1) {
    out.push_back(truncate("Build: " + builds.begin()->first, w));
  } else if (builds.size() > 1) {
    // Flights are bit-identical only on one build (docs/design.md "Determinism"): say so.
    out.push_back(truncate("! " + std::to_string(builds.size()) +
                               " different builds (a run is reproducible only on one):",
                           w));
    for (auto& [id, n] : builds)
      out.push_back(truncate("  " + id + "  " + std::to_string(n) + " worker" + (n == 1 ? "" : "s"), w));
  }
  if (digests.size() > 1) {
    // Workers with different calibration digests fly the same spec differently: say so.
    out.push_back(truncate("! " + std::to_string(digests.size()) +
                               " different calibration digests (they fly differently):",
                           w));
    for (auto& [d, n] : digests)
      out.push_back(truncate("  " + (d == 0 ? std::string("none            ") : digest_hex(d)) + "  " +
                                 std::to_string(n) + " worker" + (n == 1 ? "" : "s"),
                             w));
  }
  out.push_back(row("WORKER", "HOST", "SLOTS", "BUSY", "DONE", "FL/S", "FAIL", "HEARD", "BUILD", "STATE"));
  for (auto& [id, e] : st.workers()) {
    const idl::WorkerStatus& s = e.status;
    const std::string& state = states[id];
    out.push_back(row(id, s.host(), std::to_string(s.slots()), std::to_string(s.busy()),
                      std::to_string(s.flights_done()), fmt("%.2f", s.flights_per_s()),
                      std::to_string(s.flights_failed()), fmt_duration(seconds_between(e.last_heard, now)),
                      short_build(s.build_id()), state));
  }
}

// A calibration digest for JSON: 16 hex digits (a JSON number would lose
// bits in most readers), "" for 0 (none advertised).
std::string digest_text(std::uint64_t d) { return d == 0 ? std::string() : digest_hex(d); }

json number_or_null(double v) { return std::isfinite(v) ? json(v) : json(nullptr); }

json doubles(const std::vector<double>& v) {
  json a = json::array();
  for (double x : v) a.push_back(number_or_null(x));
  return a;
}

}  // namespace

int display_width(const std::string& s) {
  int n = 0;
  for (unsigned char c : s) n += (c & 0xC0) != 0x80;
  return n;
}

std::string truncate(const std::string& s, int width) {
  if (width <= 0) return "";
  if (display_width(s) <= width) return s;
  // Keep width - 1 code points, then "~".
  std::string out;
  int n = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if ((c & 0xC0) != 0x80) {
      if (n == width - 1) break;
      ++n;
    }
    out += s[i];
  }
  return out + "~";
}

std::string progress_bar(double fraction, int cells, bool unicode) {
  if (cells <= 0) return "";
  if (!std::isfinite(fraction)) fraction = 0;
  fraction = std::clamp(fraction, 0.0, 1.0);
  const int full = static_cast<int>(std::floor(fraction * cells + 1e-9));
  return repeat(unicode ? "\xe2\x96\x88" : "#", full) + repeat(unicode ? "\xe2\x96\x91" : ".", cells - full);  // █ ░
}

std::string sparkline(const std::vector<double>& values, int max_cells, bool unicode) {
  static const char* const kBlocks[] = {"\xe2\x96\x81", "\xe2\x96\x82", "\xe2\x96\x83", "\xe2\x96\x84",
                                        "\xe2\x96\x85", "\xe2\x96\x86", "\xe2\x96\x87", "\xe2\x96\x88"};  // ▁..█
  static const char kAscii[] = "_.-:=+*#";
  if (max_cells <= 0 || values.empty()) return "";
  const std::size_t first = values.size() > static_cast<std::size_t>(max_cells) ? values.size() - max_cells : 0;
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = first; i < values.size(); ++i)
    if (std::isfinite(values[i])) {
      lo = std::min(lo, values[i]);
      hi = std::max(hi, values[i]);
    }
  std::string out;
  for (std::size_t i = first; i < values.size(); ++i) {
    const double v = values[i];
    if (!std::isfinite(v)) {
      out += ' ';
      continue;
    }
    const int level = hi > lo ? static_cast<int>(std::lround((v - lo) / (hi - lo) * 7.0)) : 3;
    out += unicode ? std::string(kBlocks[level]) : std::string(1, kAscii[level]);
  }
  return out;
}

std::string render_dashboard(const MonitorState& st, const RenderOptions& opt, TimePoint now) {
  RenderOptions o = opt;
  o.width = std::max(o.width, 40);
  std::vector<std::string> lines;
  std::size_t runs_shown = 0;
  for (auto& [id, r] : st.runs())
    if (o.run_filter.empty() || id == o.run_filter) ++runs_shown;

  std::string left = "flock-monitor  domain " + std::to_string(o.domain) + "  " + std::to_string(runs_shown) +
                     (runs_shown == 1 ? " run  " : " runs  ") + std::to_string(st.workers().size()) +
                     (st.workers().size() == 1 ? " worker" : " workers");
  std::string right = o.clock.empty() ? "q quits" : o.clock + "  q quits";
  lines.push_back(spread(left, right, o.width));
  const std::string rule = repeat(o.unicode ? "\xe2\x94\x80" : "-", o.width);  // ─
  lines.push_back(rule);

  if (runs_shown == 0) {
    lines.push_back(o.run_filter.empty() ? "no runs on domain " + std::to_string(o.domain) + " yet"
                                         : truncate("run " + o.run_filter + " not seen on domain " +
                                                        std::to_string(o.domain) + " yet",
                                                    o.width));
  } else {
    bool first = true;
    for (auto& [id, r] : st.runs()) {
      if (!o.run_filter.empty() && id != o.run_filter) continue;
      if (!first) lines.push_back("");
      first = false;
      render_run(st, r, o, now, lines);
    }
  }
  lines.push_back(rule);
  if (st.workers().empty())
    lines.push_back("no workers on domain " + std::to_string(o.domain) + " yet");
  else
    render_workers(st, o, now, lines);

  if (o.height > 0 && lines.size() > static_cast<std::size_t>(o.height)) {
    const std::size_t keep = static_cast<std::size_t>(std::max(0, o.height - 1));
    const std::size_t more = lines.size() - keep;
    lines.resize(keep);
    lines.push_back(truncate("... " + std::to_string(more) + " more lines (enlarge the terminal)", o.width));
  }
  std::string out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (i) out += '\n';
    out += lines[i];
  }
  return out;
}

json snapshot_json(const MonitorState& st, int domain, TimePoint now, const std::string& run_filter) {
  json runs = json::array();
  for (auto& [id, r] : st.runs()) {
    if (!run_filter.empty() && id != run_filter) continue;
    const idl::RunProgress& p = r.progress;
    runs.push_back({{"run_id", p.run_id()},
                    {"run_key", dds::key_hex(p.run_key())},
                    {"experiment_name", p.experiment_name()},
                    {"phase", to_string(p.phase())},
                    {"generation", p.generation()},
                    {"generations_total", p.generations_total()},
                    {"batch_done", p.batch_done()},
                    {"batch_total", p.batch_total()},
                    {"flights_done", p.flights_done()},
                    {"flights_total", p.flights_total()},
                    {"flights_failed", p.flights_failed()},
                    {"flights_per_s", number_or_null(p.flights_per_s())},
                    {"best_flocking_loss", number_or_null(p.best_flocking_loss())},
                    {"best_genetic_loss", number_or_null(p.best_genetic_loss())},
                    {"best_privacy_loss", number_or_null(p.best_privacy_loss())},
                    {"discriminator_loss", number_or_null(p.discriminator_loss())},
                    {"discriminator_accuracy", number_or_null(p.discriminator_accuracy())},
                    {"discriminator_held_out_accuracy", number_or_null(p.discriminator_held_out_accuracy())},
                    {"eta_s", number_or_null(p.eta_s())},
                    {"coordinator_host", p.coordinator_host()},
                    {"best_flocking_history", doubles(p.best_flocking_history())},
                    {"best_genetic_history", doubles(p.best_genetic_history())},
                    {"seconds_since_heard", seconds_between(r.last_heard, now)},
                    {"coordinator_gone", r.coordinator_gone},
                    {"calibration_digest", digest_text(p.calibration_digest())},
                    {"incompatible_workers", st.refused_workers(r)}});
  }
  json workers = json::array();
  for (auto& [id, e] : st.workers()) {
    const idl::WorkerStatus& s = e.status;
    workers.push_back({{"worker_id", s.worker_id()},
                       {"worker_key", dds::key_hex(s.worker_key())},
                       {"host", s.host()},
                       {"pid", s.pid()},
                       {"version", s.version()},
                       {"build_id", s.build_id()},
                       {"calibration_digest", digest_text(s.calibration_digest())},
                       {"incompatible_runs", st.refusing_runs(e)},
                       {"slots", s.slots()},
                       {"busy", s.busy()},
                       {"free_slots", s.free_slots()},
                       {"prefetch", s.prefetch()},
                       {"accepting", s.accepting()},
                       {"flights_done", s.flights_done()},
                       {"flights_failed", s.flights_failed()},
                       {"flights_per_s", number_or_null(s.flights_per_s())},
                       {"state", to_string(s.state())},
                       {"sequence_number", s.sequence_number()},
                       {"seconds_since_heard", seconds_between(e.last_heard, now)},
                       {"lost", e.presence == Presence::lost},
                       {"presence", to_string(e.presence)},
                       {"gone_reason", e.gone_reason}});
  }
  return {{"domain", domain}, {"lease_s", st.lease_s()}, {"runs", runs}, {"workers", workers}};
}

json event_json(const MonitorEvent& e) {
  json j{{"event", to_string(e.kind)}, {"id", e.id}, {"text", e.text}};
  if (e.kind == EventKind::generation_finished) {
    j["generation"] = e.generation;
    j["best_flocking_loss"] = number_or_null(e.best_flocking_loss);
    j["best_genetic_loss"] = number_or_null(e.best_genetic_loss);
  }
  return j;
}

}  // namespace privflock::monitor
