#include "tools/monitor_render.hpp"

#include <cmath>
#include <sstream>

#include <gtest/gtest.h>

namespace privflock::monitor {
namespace {

using namespace std::chrono_literals;

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::istringstream in(s);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

MonitorState busy_state(const TimePoint t0) {
  MonitorState s(3.0);
  idl::RunProgress p;
  p.run_id("run-with-a-rather-long-identifier-that-will-not-fit-0123456789-abcdefghijklmnop");
  p.experiment_name("paper-reproduction");
  p.phase(idl::PHASE_EVOLVING);
  p.generation(3);
  p.generations_total(8);
  p.flights_done(40);
  p.flights_total(108);
  p.flights_per_s(2.31);
  p.best_flocking_loss(-0.4123);
  p.best_genetic_loss(-0.35);
  p.best_privacy_loss(0.81);
  p.discriminator_accuracy(0.612);
  p.discriminator_held_out_accuracy(0.341);
  p.eta_s(29);
  p.best_flocking_history({0.9, 0.5, -0.41});  // generations 0 (initial population), 1, 2
  p.best_genetic_history({0.8, 0.4, -0.35});
  s.on_run_sample(p, "c", t0);
  idl::WorkerStatus w;
  w.worker_id("a-worker-name-that-is-much-too-long-for-its-column");
  w.host("a-host-name-that-is-also-too-long.example.org");
  w.slots(16);
  w.busy(12);
  w.flights_done(123456);
  w.flights_per_s(3.5);
  w.state(idl::WORKER_BUSY);
  s.on_worker_sample(w, "w", t0);
  w.worker_id("w2");
  s.on_worker_sample(w, "w2", t0);
  return s;
}

// Every line fits 80 columns (unicode and ASCII), long names are truncated, both bars and both accuracies show.
TEST(MonitorRender, FitsEightyColumnsWithBars) {
  const TimePoint t0{};
  MonitorState s = busy_state(t0);
  for (bool unicode : {true, false}) {
    RenderOptions o;
    o.width = 80;
    o.unicode = unicode;
    o.clock = "12:00:00";
    const std::string text = render_dashboard(s, o, t0 + 1s);
    for (const auto& l : lines_of(text)) EXPECT_LE(display_width(l), 80) << l;
    EXPECT_NE(text.find("paper-reproduction"), std::string::npos) << text;
    EXPECT_NE(text.find(unicode ? "\xe2\x96\x88" : "[####"), std::string::npos) << text;  // a filled bar
    EXPECT_NE(text.find("2/8"), std::string::npos);  // generations 1 and 2 of 8 finished
    EXPECT_NE(text.find("in generation 3 of 8"), std::string::npos);
    EXPECT_NE(text.find("40/108"), std::string::npos);
    EXPECT_NE(text.find("a-worker-name"), std::string::npos);
    EXPECT_EQ(text.find("a-worker-name-that-is-much-too-long-for-its-column"), std::string::npos);
    EXPECT_NE(text.find(unicode ? "best \xce\xa5" : "best Y"), std::string::npos);
    EXPECT_NE(text.find("held-out 34.1% (train 61.2%)"), std::string::npos) << text;
  }
}

// Wider terminals use the room; narrow ones are clamped but still bounded.
TEST(MonitorRender, OtherWidths) {
  const TimePoint t0{};
  MonitorState s = busy_state(t0);
  for (int w : {40, 100, 132}) {
    RenderOptions o;
    o.width = w;
    for (const auto& l : lines_of(render_dashboard(s, o, t0))) EXPECT_LE(display_width(l), w) << l;
  }
}

// The workers' build: one build is named above the table (no column at 80
// columns); different builds are flagged, listed with their worker counts, and
// each worker's commit shows in a BUILD column ("*" = dirty tree, "?" = not
// advertised); the JSON snapshot carries build_id.
TEST(MonitorRender, WorkerBuilds) {
  const TimePoint t0{};
  MonitorState s(3.0);
  idl::WorkerStatus w;
  w.slots(2);
  w.worker_id("w1");
  w.build_id("0.1.0+57f6ecf9a1b2/x86-64-v3/gcc-12.2.0");
  s.on_worker_sample(w, "w1", t0);
  w.worker_id("w2");
  s.on_worker_sample(w, "w2", t0);
  RenderOptions o;
  o.width = 80;
  std::string text = render_dashboard(s, o, t0);
  EXPECT_NE(text.find("Build: 0.1.0+57f6ecf9a1b2/x86-64-v3/gcc-12.2.0"), std::string::npos) << text;
  EXPECT_EQ(text.find("BUILD"), std::string::npos) << text;
  EXPECT_EQ(text.find("different builds"), std::string::npos) << text;
  o.width = 120;
  EXPECT_NE(render_dashboard(s, o, t0).find("BUILD"), std::string::npos);

  w.worker_id("w3");
  w.build_id("0.1.0+0123456789ab-dirty/baseline/gcc-12.2.0");
  s.on_worker_sample(w, "w3", t0);
  w.worker_id("w4");
  w.build_id("");
  s.on_worker_sample(w, "w4", t0);
  o.width = 80;
  text = render_dashboard(s, o, t0);
  for (const auto& l : lines_of(text)) EXPECT_LE(display_width(l), 80) << l;
  EXPECT_NE(text.find("! 3 different builds"), std::string::npos) << text;
  EXPECT_NE(text.find("  0.1.0+57f6ecf9a1b2/x86-64-v3/gcc-12.2.0  2 workers"), std::string::npos) << text;
  EXPECT_NE(text.find("  0.1.0+0123456789ab-dirty/baseline/gcc-12.2.0  1 worker"), std::string::npos) << text;
  EXPECT_NE(text.find("BUILD"), std::string::npos) << text;
  EXPECT_NE(text.find(" 57f6ecf "), std::string::npos) << text;
  EXPECT_NE(text.find(" 0123456* "), std::string::npos) << text;
  EXPECT_NE(text.find(" ?  "), std::string::npos) << text;
  const auto j = snapshot_json(s, 73, t0);
  ASSERT_EQ(j["workers"].size(), 4u);
  EXPECT_EQ(j["workers"][2]["build_id"], "0.1.0+0123456789ab-dirty/baseline/gcc-12.2.0");
  EXPECT_EQ(j["workers"][3]["build_id"], "");
}

// Workers refused for their calibration digest: the run names them with both
// digests, their state says "incompatible", different digests are flagged
// above the table; the JSON snapshot carries the digests and who refuses whom.
TEST(MonitorRender, IncompatibleWorkers) {
  const TimePoint t0{};
  MonitorState s(3.0);
  idl::RunProgress p;
  p.run_id("r1");
  p.experiment_name("tiny");
  p.phase(idl::PHASE_EVOLVING);
  p.calibration_digest(0x066840eee9941db3ull);
  s.on_run_sample(p, "c", t0);
  idl::WorkerStatus w;
  w.slots(1);
  w.worker_id("good");
  w.calibration_digest(0x066840eee9941db3ull);
  s.on_worker_sample(w, "good", t0);
  w.worker_id("odd");
  w.calibration_digest(0x793040eee9941db2ull);
  s.on_worker_sample(w, "odd", t0);
  RenderOptions o;
  o.width = 132;
  std::string text = render_dashboard(s, o, t0);
  EXPECT_NE(text.find("  calibration digest 066840eee9941db3"), std::string::npos) << text;
  EXPECT_NE(text.find("  ! incompatible: odd (digest 793040eee9941db2 \u2260 066840eee9941db3)\n"), std::string::npos)
      << text;
  EXPECT_NE(text.find("! 2 different calibration digests"), std::string::npos) << text;
  EXPECT_NE(text.find("  793040eee9941db2  1 worker"), std::string::npos) << text;
  std::string odd_row, good_row;
  for (const auto& l : lines_of(text)) {
    if (l.starts_with("odd ")) odd_row = l;
    if (l.starts_with("good ")) good_row = l;
  }
  EXPECT_TRUE(odd_row.ends_with(" incompatible")) << odd_row;
  EXPECT_TRUE(good_row.ends_with(" idle")) << good_row;
  o.unicode = false;
  o.width = 60;
  text = render_dashboard(s, o, t0);
  for (const auto& l : lines_of(text)) EXPECT_LE(display_width(l), 60) << l;
  EXPECT_NE(text.find("! incompatible: odd (digest 793040eee9941db2 != 066840ee"), std::string::npos) << text;
  auto j = snapshot_json(s, 73, t0);
  EXPECT_EQ(j["runs"][0]["calibration_digest"], "066840eee9941db3");
  EXPECT_EQ(j["runs"][0]["incompatible_workers"], nlohmann::json::array({"odd"}));
  EXPECT_EQ(j["workers"][0]["worker_id"], "good");
  EXPECT_EQ(j["workers"][0]["incompatible_runs"], nlohmann::json::array());
  EXPECT_EQ(j["workers"][1]["calibration_digest"], "793040eee9941db2");
  EXPECT_EQ(j["workers"][1]["incompatible_runs"], nlohmann::json::array({"r1"}));
  // A second run, of an older coordinator (no digest), judges nothing; one with
  // the odd digest accepts it: "1 of 2 runs".
  p.run_id("r2");
  p.calibration_digest(0x793040eee9941db2ull);
  s.on_run_sample(p, "c2", t0);
  o.width = 132;
  int odd_rows = 0;
  for (const auto& l : lines_of(render_dashboard(s, o, t0))) {
    if (!l.starts_with("odd ")) continue;
    ++odd_rows;
    EXPECT_TRUE(l.ends_with(" incompatible (1 of 2 runs)")) << l;
  }
  EXPECT_EQ(odd_rows, 1);
  j = snapshot_json(s, 73, t0);
  EXPECT_EQ(j["workers"][0]["incompatible_runs"], nlohmann::json::array({"r2"}));
  w.worker_id("none");
  w.calibration_digest(0);
  s.on_worker_sample(w, "none", t0);
  EXPECT_EQ(snapshot_json(s, 73, t0)["workers"][1]["calibration_digest"], "");
}

// An empty domain says so, for runs and workers separately; a --run filter names the run.
TEST(MonitorRender, NothingYet) {
  MonitorState s;
  RenderOptions o;
  o.domain = 73;
  const std::string text = render_dashboard(s, o, TimePoint{});
  EXPECT_NE(text.find("no runs on domain 73 yet"), std::string::npos) << text;
  EXPECT_NE(text.find("no workers on domain 73 yet"), std::string::npos) << text;
  o.run_filter = "r9";
  EXPECT_NE(render_dashboard(s, o, TimePoint{}).find("run r9 not seen on domain 73 yet"), std::string::npos);
}

// A lost worker is shown as LOST and counted in the summary.
TEST(MonitorRender, LostWorkerShown) {
  const TimePoint t0{};
  MonitorState s = busy_state(t0);
  s.on_writer_gone("w2", "writer unmatched", t0 + 1s);
  const std::string text = render_dashboard(s, RenderOptions{}, t0 + 2s);
  EXPECT_NE(text.find("LOST"), std::string::npos) << text;
  EXPECT_NE(text.find("1 alive, 1 lost"), std::string::npos) << text;
}

// Height limit: the frame is cut with a note instead of scrolling the terminal.
TEST(MonitorRender, HeightLimit) {
  const TimePoint t0{};
  MonitorState s = busy_state(t0);
  RenderOptions o;
  o.height = 6;
  auto l = lines_of(render_dashboard(s, o, t0));
  ASSERT_EQ(l.size(), 6u);
  EXPECT_NE(l.back().find("more lines"), std::string::npos);
}

// Bars and sparklines: sizes, clamping, scaling from min to max.
TEST(MonitorRender, BarAndSparkline) {
  EXPECT_EQ(progress_bar(0.5, 10, false), "#####.....");
  EXPECT_EQ(progress_bar(2.0, 4, false), "####");
  EXPECT_EQ(progress_bar(-1, 4, false), "....");
  EXPECT_EQ(display_width(progress_bar(0.3, 20, true)), 20);
  EXPECT_EQ(sparkline({1, 2, 3}, 10, false), "_=#");
  EXPECT_EQ(sparkline({1, 2, 3, 4, 5}, 2, false), "_#");  // the last values only
  EXPECT_EQ(sparkline({}, 10, true), "");
  EXPECT_EQ(sparkline({0.0, 1.0}, 10, true), "\xe2\x96\x81\xe2\x96\x88");
  EXPECT_EQ(truncate("abcdef", 4), "abc~");
  EXPECT_EQ(truncate("\xce\xa5\xce\xa5\xce\xa5", 2), "\xce\xa5~");
}

// The JSON snapshot carries every IDL field plus the monitor's own, NaN as null.
TEST(MonitorRender, SnapshotJson) {
  const TimePoint t0{};
  MonitorState s = busy_state(t0);
  s.on_writer_gone("w2", "writer unmatched", t0 + 1s);
  auto j = snapshot_json(s, 150, t0 + 2s);
  EXPECT_EQ(j["domain"], 150);
  ASSERT_EQ(j["runs"].size(), 1u);
  auto& r = j["runs"][0];
  for (const char* k : {"run_id", "experiment_name", "phase", "generation", "generations_total", "flights_done",
                        "flights_total", "flights_failed", "flights_per_s", "best_flocking_loss",
                        "best_genetic_loss", "best_privacy_loss", "discriminator_loss", "discriminator_accuracy",
                        "discriminator_held_out_accuracy", "eta_s", "coordinator_host", "best_flocking_history", "best_genetic_history",
                        "seconds_since_heard", "coordinator_gone", "calibration_digest", "incompatible_workers"})
    EXPECT_TRUE(r.contains(k)) << k;
  EXPECT_EQ(r["phase"], "evolving");
  EXPECT_EQ(r["generation"], 3);
  EXPECT_TRUE(r["discriminator_loss"].is_null() || r["discriminator_loss"].is_number());
  EXPECT_DOUBLE_EQ(r["discriminator_held_out_accuracy"].get<double>(), 0.341);
  EXPECT_DOUBLE_EQ(r["discriminator_accuracy"].get<double>(), 0.612);
  ASSERT_EQ(j["workers"].size(), 2u);
  auto& w = j["workers"][1];
  for (const char* k : {"worker_id", "host", "pid", "version", "build_id", "calibration_digest", "incompatible_runs", "slots", "busy", "free_slots", "prefetch", "accepting", "flights_done",
                        "flights_failed", "flights_per_s", "state", "sequence_number", "seconds_since_heard",
                        "lost", "presence"})
    EXPECT_TRUE(w.contains(k)) << k;
  EXPECT_EQ(w["worker_id"], "w2");
  EXPECT_EQ(w["lost"], true);
  EXPECT_DOUBLE_EQ(w["seconds_since_heard"].get<double>(), 2.0);
  EXPECT_EQ(snapshot_json(s, 150, t0, "other")["runs"].size(), 0u);
}

// Before a run's first generation is judged its held-out accuracy is unknown: "-" on the dashboard, null in JSON.
TEST(MonitorRender, UnknownHeldOutAccuracy) {
  MonitorState s;
  idl::RunProgress p;
  p.run_id("r");
  p.phase(idl::PHASE_PRETRAINING);
  p.discriminator_accuracy(0.5);
  p.discriminator_held_out_accuracy(std::nan(""));
  s.on_run_sample(p, "c", TimePoint{});
  EXPECT_NE(render_dashboard(s, RenderOptions{}, TimePoint{}).find("held-out - (train 50.0%)"), std::string::npos);
  EXPECT_TRUE(snapshot_json(s, 73, TimePoint{})["runs"][0]["discriminator_held_out_accuracy"].is_null());
}

}  // namespace
}  // namespace privflock::monitor
