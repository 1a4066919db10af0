// flock-monitor: watches the runs and the worker pool of a DDS domain
// (docs/design.md "DDS"; docs/flock-monitor.md). Three modes:
//   (default)      live dashboard on the terminal, redrawn about twice a second;
//   --once [--json] waits until discovery settles, prints one snapshot, exits;
//   --follow [--json] one line per event (run appeared / phase / generation,
//                  worker joined / lost / left / incompatible with a run), for logs.
// It only reads: it never writes on the domain.
#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <iostream>
#include <optional>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "common/cli.hpp"
#include "common/config.hpp"
#include "common/dds.hpp"
#include "common/dds_security.hpp"
#include "tools/monitor_dds.hpp"
#include "tools/monitor_render.hpp"
#include "tools/monitor_state.hpp"
#include "tools/monitor_terminal.hpp"

namespace privflock::monitor {
namespace {

struct Options {
  std::optional<int> domain;   // unset: FLOCK_DOMAIN, else 73
  std::string profile;         // Fast DDS XML profiles file
  std::string security;        // DDS Security node folder ("" = plain DDS)
  std::string run;             // only this run ("" = all)
  double lease_s = 3.0;        // the workers' liveliness lease (s)
  bool once = false;
  bool json = false;
  bool follow = false;
  bool ascii = false;
  double timeout_s = 10.0;     // --once: give up when nothing arrived by then
  double settle_s = 1.0;       // --once: quiet time without a new run / worker / writer
  double refresh_s = 0.5;      // dashboard redraw period
};

std::atomic<bool> g_stop{false};
extern "C" void on_stop(int) { g_stop.store(true); }

bool locale_is_utf8() {
  for (const char* var : {"LC_ALL", "LC_CTYPE", "LANG"}) {
    const char* v = std::getenv(var);
    if (!v || !*v) continue;
    std::string s = v;
    for (auto& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return s.find("utf-8") != std::string::npos || s.find("utf8") != std::string::npos;
  }
  return false;
}

std::string wall_clock(bool with_date) {
  using namespace std::chrono;
  const auto now = system_clock::now();
  const std::time_t t = system_clock::to_time_t(now);
  std::tm tm{};
  localtime_r(&t, &tm);
  char buf[64];
  if (!with_date) {
    std::strftime(buf, sizeof buf, "%H:%M:%S", &tm);
    return buf;
  }
  const auto ms = duration_cast<milliseconds>(now.time_since_epoch()).count() % 1000;
  char zone[8];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  std::strftime(zone, sizeof zone, "%z", &tm);
  char out[96];
  std::snprintf(out, sizeof out, "%s.%03lld%s", buf, static_cast<long long>(ms), zone);
  return out;
}

int run_once(DdsFeed& feed, const Options& o) {
  const auto start = Clock::now();
  const auto timeout = std::chrono::duration<double>(o.timeout_s);
  const auto settle = std::chrono::duration<double>(o.settle_s);
  bool seen = false;
  while (!g_stop.load()) {
    const auto now = Clock::now();
    seen = feed.with_state([&](const MonitorState& s) {
      return o.run.empty() ? s.samples_seen() > 0 : s.runs().count(o.run) > 0;
    });
    if (seen && now - feed.last_discovery() >= settle) break;
    if (now - start >= timeout) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  if (!seen) {
    if (o.run.empty())
      std::fprintf(stderr, "flock-monitor: no runs and no workers seen on domain %d within %.1f s\n", feed.domain(),
                   o.timeout_s);
    else
      std::fprintf(stderr, "flock-monitor: run %s not seen on domain %d within %.1f s\n", o.run.c_str(),
                   feed.domain(), o.timeout_s);
    return 1;
  }
  const auto now = Clock::now();
  std::string out = feed.with_state([&](MonitorState& s) {
    s.tick(now);
    if (o.json) return snapshot_json(s, feed.domain(), now, o.run).dump();
    RenderOptions r;
    r.domain = feed.domain();
    r.unicode = !o.ascii && locale_is_utf8();
    r.run_filter = o.run;
    r.clock = wall_clock(false);
    return render_dashboard(s, r, now);
  });
  std::printf("%s\n", out.c_str());
  return 0;
}

int run_follow(DdsFeed& feed, const Options& o) {
  std::fprintf(stderr, "flock-monitor: following domain %d (workers lost after %.1f s without a heartbeat)\n",
               feed.domain(), feed.with_state([](MonitorState& s) { return s.lost_after_s(); }));
  while (!g_stop.load()) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    const auto events = feed.with_state([&](MonitorState& s) {
      s.tick(Clock::now());
      return s.take_events();
    });
    for (const auto& e : events) {
      if (!o.run.empty() && e.kind <= EventKind::run_coordinator_gone && e.id != o.run) continue;
      const std::string stamp = wall_clock(true);
      if (o.json) {
        auto j = event_json(e);
        j["timestamp"] = stamp;
        std::printf("%s\n", j.dump().c_str());
      } else {
        std::printf("%s  %s\n", stamp.c_str(), e.text.c_str());
      }
    }
    if (!events.empty()) std::fflush(stdout);
  }
  return 0;
}

int run_dashboard(DdsFeed& feed, const Options& o) {
  if (!Terminal::stdout_is_tty()) {
    std::fprintf(stderr, "flock-monitor: stdout is not a terminal; use --follow or --once [--json]\n");
    return 2;
  }
  Terminal term;
  RenderOptions r;
  r.domain = feed.domain();
  r.unicode = !o.ascii && locale_is_utf8();
  r.run_filter = o.run;
  const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(o.refresh_s));
  bool quit = false;
  while (!quit && !Terminal::quit_requested()) {
    r.width = term.width();
    r.height = term.height();
    r.clock = wall_clock(false);
    const auto now = Clock::now();
    term.draw(feed.with_state([&](MonitorState& s) {
      s.tick(now);
      s.take_events();  // the dashboard shows state, not events
      return render_dashboard(s, r, now);
    }));
    const auto next = now + period;
    while (!quit && !Terminal::quit_requested()) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count();
      if (left <= 0) break;
      const int key = term.read_key(static_cast<int>(left));
      if (key == 'q' || key == 'Q' || key == 3 /* Ctrl-C without ISIG */) quit = true;
    }
  }
  term.restore();
  return 0;
}

}  // namespace
}  // namespace privflock::monitor

namespace privflock::monitor {
namespace {

// Parses the command line into `o`; -1 to go on, else the exit code.
int parse_options(int argc, char** argv, Options& o) {
  CLI::App app{
      "flock-monitor: watches privflock runs and the worker pool on a DDS domain.\n"
      "Default: a live dashboard (q or Ctrl-C quits). --once [--json]: one snapshot. --follow: one line per event.\n"
      "It reads the TRANSIENT_LOCAL topics privflock/progress and privflock/workers, so it shows the current\n"
      "state at once even when started in the middle of a run. It never writes on the domain."};
  app.add_option("--domain", o.domain,
                 "DDS domain id, 0..232 (default: $FLOCK_DOMAIN, else 73; must match the coordinator's and workers')")
      ->check(CLI::Range(0, 232));
  app.add_option("--profile", o.profile,
                 "Fast DDS XML profiles file whose default participant profile sets transports and discovery "
                 "(default: $FASTRTPS_DEFAULT_PROFILES_FILE, else loopback only: SHM + UDP on 127.0.0.1)")
      ->check(CLI::ExistingFile);
  app.add_option("--security", o.security,
                 "DDS Security: this monitor's folder made by deploy/security/make-pki.sh (nodes/monitor-N); "
                 "bad or expired files are refused (exit 2). Not with a Discovery Server");
  app.add_option("--run", o.run, "Show only this run id (default: every run on the domain)");
  app.add_option("--lease", o.lease_s,
                 "The workers' liveliness lease in seconds (flock-worker --lease): a worker not heard for "
                 "1.5 x this is shown as lost (default: 3)")
      ->check(CLI::Range(0.1, 3600.0));
  auto* once = app.add_flag("--once", o.once,
                            "Wait until discovery settles, print one snapshot (the dashboard as plain text, or JSON "
                            "with --json) and exit: 0 when something was seen, 1 when nothing within --timeout");
  auto* follow = app.add_flag("--follow", o.follow,
                              "Print one timestamped line per event (run appeared / changed phase / finished a "
                              "generation / finished; worker joined / lost / left / back / refused by a run for its calibration "
                              "digest) until SIGINT or SIGTERM");
  once->excludes(follow);
  app.add_flag("--json", o.json,
               "With --once: one JSON object {domain, lease_s, runs:[...], workers:[...]}; with --follow: one JSON "
               "object per line");
  app.add_option("--timeout", o.timeout_s,
                 "--once: seconds to wait for the first run or worker before giving up (default: 10)")
      ->check(CLI::Range(0.1, 3600.0));
  app.add_option("--settle", o.settle_s,
                 "--once: discovery has settled once this many seconds pass with no new run, worker or writer "
                 "(default: 1)")
      ->check(CLI::Range(0.0, 60.0));
  app.add_option("--refresh", o.refresh_s, "Dashboard redraw period in seconds (default: 0.5)")
      ->check(CLI::Range(0.05, 60.0));
  app.add_flag("--ascii", o.ascii,
               "Plain ASCII dashboard ('#' bars, \"Y\" for Upsilon); the default uses Unicode when the locale is UTF-8");
  return privflock::parse_command_line(app, argc, argv);
}

}  // namespace
}  // namespace privflock::monitor

int main(int argc, char** argv) {
  using namespace privflock::monitor;
  namespace dds = privflock::dds;
  using privflock::ClusterConfig;
  Options o;
  if (const int code = parse_options(argc, argv, o); code >= 0) return code;
  if (o.json && !o.once && !o.follow) {
    std::fprintf(stderr, "flock-monitor: --json needs --once or --follow\n");
    return 2;
  }
  int domain = 0;
  try {
    domain = dds::resolve_domain(o.domain, ClusterConfig{}.domain);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flock-monitor: %s\n", e.what());
    return 2;
  }
  std::signal(SIGINT, on_stop);
  std::signal(SIGTERM, on_stop);
  try {
    if (!o.security.empty()) dds::check_security_dir(o.security);
    DdsFeed feed(dds::ParticipantSettings{domain, o.profile, o.lease_s, "flock-monitor", o.security}, o.lease_s);
    if (o.once) return run_once(feed, o);
    if (o.follow) return run_follow(feed, o);
    return run_dashboard(feed, o);
  } catch (const dds::SecurityError& e) {
    std::fprintf(stderr, "flock-monitor: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "flock-monitor: %s\n", e.what());
    return 1;
  }
}
