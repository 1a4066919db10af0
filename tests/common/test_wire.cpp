// DDS types: CDR serialisation and the internal <-> wire conversions round-trip,
// and received results are judged before use.
#include <cmath>
#include <cstring>
#include <limits>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fastdds/rtps/common/SerializedPayload.h>
#include <fastrtps/types/TypeObjectFactory.h>
#include <privflock_idl/flightPubSubTypes.h>
#include <privflock_idl/statusPubSubTypes.h>

#include "common/dds.hpp"
#include "common/wire.hpp"

using namespace privflock;
namespace pdds = privflock::dds;

namespace {

template <class PubSub, class T>
T cdr_round_trip(const T& in) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<T*>(&in))());
  EXPECT_TRUE(type.serialize(const_cast<T*>(&in), &payload));
  T out;
  EXPECT_TRUE(type.deserialize(&payload, &out));
  return out;
}

FlightResult sample_result() {
  FlightResult r;
  r.leader_id = 4;
  r.robots = 9;
  r.observation_samples = 3;
  r.observations.resize(3 * 9 * 3);
  for (std::size_t i = 0; i < r.observations.size(); ++i) r.observations[i] = 0.1f * static_cast<float>(i) - 2.0f;
  r.stats.alignment_mean = 0.987654321;
  r.stats.tracking_error_var = 1e-7;
  r.stats.collisions = 2;
  r.stats.min_separation_m = 0.61;
  r.stats.connected_fraction = 0.95;
  r.stats.contact_steps = 17;
  r.stats.crashed_robots = 3;
  r.stats.first_crash_s = 42.125;
  r.stats.leader_crashed = true;
  r.wall_time_s = 0.07;
  return r;
}

}  // namespace

// A flight spec survives internal -> IDL -> CDR -> IDL -> internal exactly.
TEST(Wire, FlightSpecRoundTrip) {
  FlightSpec spec;
  spec.flight.robots = 12;
  spec.flight.trajectory = TrajectoryKind::chevron;
  spec.flight.robot.drag_per_s = 0.1 + 1e-16;  // a double that needs all 17 digits
  spec.genes = hand_tuned_genes(0.3, -0.7);
  spec.seed = 0xFFFFFFFFFFFFFFFFull;
  spec.observation_hz = 2.0;
  spec.leader_id = 11;
  idl::FlightTask task;
  task.run_id("r");
  task.task_id(7);
  task.spec(to_idl(spec));
  const idl::FlightTask back = cdr_round_trip<idl::FlightTaskPubSubType>(task);
  EXPECT_EQ(back, task);
  const FlightSpec out = from_idl(back.spec());
  EXPECT_EQ(to_json(out.flight), to_json(spec.flight));
  EXPECT_EQ(out.flight.robot.drag_per_s, spec.flight.robot.drag_per_s);
  EXPECT_EQ(to_vector(out.genes), to_vector(spec.genes));
  EXPECT_EQ(out.seed, spec.seed);
  EXPECT_EQ(out.leader_id, 11);
}

// A worker decodes each run's flight section once (FlightSectionCache): a warm
// cache gives the spec from_idl gives, a changed section is decoded again, a bad
// one throws as without the cache and is not kept, and the checks outside the
// section (genes, leader, rate) still run on every spec.
TEST(Wire, FlightSectionCacheDecodesAsWithout) {
  FlightSectionCache cache;
  FlightSpec spec;
  spec.flight.robots = 12;
  spec.flight.robot.drag_per_s = 0.1 + 1e-16;
  spec.genes = hand_tuned_genes(0.3, -0.7);
  spec.seed = 5;
  const idl::FlightSpec a = to_idl(spec);
  for (int i = 0; i < 2; ++i) {  // cold, then warm
    const FlightSpec out = from_idl(a, cache);
    EXPECT_EQ(to_json(out.flight), to_json(from_idl(a).flight));
    EXPECT_EQ(out.flight.robot.drag_per_s, spec.flight.robot.drag_per_s);
    EXPECT_EQ(out.seed, 5u);
    EXPECT_EQ(cache.json, a.flight_json());
  }
  idl::FlightSpec b = a;
  b.genes({1.0, 2.0});  // same section, bad genes: still refused
  EXPECT_THROW(from_idl(b, cache), ConfigError);
  b = a;
  b.leader_id(11);
  EXPECT_EQ(from_idl(b, cache).leader_id, 11);
  b.leader_id(12);  // robots = 12 comes from the cached section
  EXPECT_THROW(from_idl(b, cache), ConfigError);

  spec.flight.robots = 7;  // another section replaces the cached one
  const idl::FlightSpec c = to_idl(spec);
  EXPECT_EQ(from_idl(c, cache).flight.robots, 7);
  EXPECT_EQ(cache.json, c.flight_json());

  idl::FlightSpec bad = a;
  bad.flight_json(R"({"robots": 1})");
  try {
    from_idl(bad, cache);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.flight.robots"), std::string::npos) << e.what();
  }
  EXPECT_EQ(cache.json, "");  // nothing kept from the bad section
  EXPECT_EQ(from_idl(a, cache).flight.robots, 12);
}

// The generated type registration, patched to run once per process
// (cmake/OnceTypeRegistration.cmake), still registers every type: the factory
// knows them after samples are constructed (that it runs only once is not
// observable here; bench_dds shows the cost).
TEST(Wire, GeneratedTypesStayRegistered) {
  idl::FlightResult first;
  (void)first;
  auto* factory = eprosima::fastrtps::types::TypeObjectFactory::get_instance();
  for (const char* name : {"privflock::idl::FlightSpec", "privflock::idl::FlightTask", "privflock::idl::FlightResult"}) {
    EXPECT_NE(factory->get_type_object(name, true), nullptr) << name;
    EXPECT_NE(factory->get_type_identifier(name, true), nullptr) << name;
  }
  idl::WorkerStatus status;
  (void)status;
  EXPECT_NE(factory->get_type_object("privflock::idl::WorkerStatus", true), nullptr);
}

// The result codec's move overload gives the same sample as the copying one.
TEST(Wire, FlightResultMoveEncodesAsCopy) {
  FlightResult r = sample_result();
  r.error = "kept";  // the worker logs it after encoding
  const idl::FlightResult copied = to_idl(r);
  const idl::FlightResult moved = to_idl(std::move(r));
  EXPECT_EQ(copied, moved);
  EXPECT_EQ(r.error, "kept");  // only the observations are taken
}

// A spec with a bad flight section or gene count is rejected naming the field.
TEST(Wire, BadSpecNamesField) {
  idl::FlightSpec w = to_idl(FlightSpec{});
  w.flight_json(R"({"robots": 1})");
  try {
    from_idl(w);
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("spec.flight.robots"), std::string::npos) << e.what();
  }
  w = to_idl(FlightSpec{});
  w.genes({1.0, 2.0});
  EXPECT_THROW(from_idl(w), ConfigError);
  w = to_idl(FlightSpec{});
  w.flight_json("{not json");
  EXPECT_THROW(from_idl(w), ConfigError);
  w = to_idl(FlightSpec{});
  w.leader_id(9);  // N = 9 robots: 0..8
  EXPECT_THROW(from_idl(w), ConfigError);
}

// A worker given a flight JSON with an overflowing number or a duplicate key gets a ConfigError naming the key.
TEST(Wire, HostileFlightJsonIsConfigError) {
  idl::FlightSpec w = to_idl(FlightSpec{});
  auto error_of = [&](const std::string& text) -> std::string {
    w.flight_json(text);
    try {
      from_idl(w);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_NE(error_of(R"({"flocking_s": 1e309})").find("number 1e309 at spec.flight.flocking_s is outside"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"robots": 5, "robots": 5})").find("duplicate key \"robots\" at spec.flight.robots"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"robots": 5})"), "");
}

// A spec's observation rate must be in discriminator.rate_hz's range: 6e-35 Hz (found by fuzzing) made the
// worker's observation stride overflow a long.
TEST(Wire, ObservationRateInSchemaRange) {
  idl::FlightSpec w = to_idl(FlightSpec{});
  for (double bad : {6.23e-35, 0.0, -2.0, 1000.0, std::nan("")}) {
    w.observation_hz(bad);
    try {
      from_idl(w);
      ADD_FAILURE() << "accepted " << bad;
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("spec.observation_hz must be in [0.01, 100]"), std::string::npos)
          << e.what();
    }
  }
  w.observation_hz(0.01);
  EXPECT_EQ(from_idl(w).observation_hz, 0.01);
}

// The counts (collisions, contact steps, crashed robots) must be whole numbers in [0, INT_MAX]
// (fuzzing found 1e294) and leader-crashed 0 or 1: result_problem refuses others and from_idl
// converts them without undefined behaviour.
TEST(Wire, CountsMustBeCounts) {
  const std::size_t first_count = kWireStatsCount - 4;  // collisions; then contact steps, crashed robots
  for (std::size_t i = first_count; i + 1 < kWireStatsCount; ++i) {
    for (double bad : {1.27734e+294, -1.0, 2.5, 2147483648.0}) {
      idl::FlightResult w = to_idl(sample_result());
      auto stats = w.stats();
      stats[i] = bad;
      w.stats(stats);
      EXPECT_NE(result_problem(w, 9, 3).find("(a count) is not a whole number"), std::string::npos) << i << " " << bad;
      const FlightStats got = from_idl(w).stats;
      EXPECT_EQ(i == first_count ? got.collisions : i == first_count + 1 ? got.contact_steps : got.crashed_robots, -1);
    }
  }
  idl::FlightResult w = to_idl(sample_result());
  auto stats = w.stats();
  stats[first_count] = 2147483647.0;
  w.stats(stats);
  EXPECT_EQ(result_problem(w, 9, 3), "");
  EXPECT_EQ(from_idl(w).stats.collisions, 2147483647);
  stats.back() = 0.5;
  w.stats(stats);
  EXPECT_NE(result_problem(w, 9, 3).find("(leader crashed) is neither 0 nor 1"), std::string::npos);
}

// A flight result survives internal -> IDL -> CDR -> IDL -> internal bit for bit.
TEST(Wire, FlightResultRoundTrip) {
  const FlightResult r = sample_result();
  idl::FlightResult w = to_idl(r);
  w.run_id("run");
  w.task_id(99);
  w.worker_id("w");
  const idl::FlightResult back = cdr_round_trip<idl::FlightResultPubSubType>(w);
  EXPECT_EQ(back, w);
  const FlightResult out = from_idl(back);
  EXPECT_EQ(out.leader_id, r.leader_id);
  EXPECT_EQ(out.stats.alignment_mean, r.stats.alignment_mean);
  EXPECT_EQ(out.stats.collisions, 2);
  EXPECT_EQ(out.stats.connected_fraction, 0.95);
  EXPECT_EQ(out.stats.contact_steps, 17);
  EXPECT_EQ(out.stats.crashed_robots, 3);
  EXPECT_EQ(out.stats.first_crash_s, 42.125);
  EXPECT_TRUE(out.stats.leader_crashed);
  ASSERT_EQ(out.observations.size(), r.observations.size());
  EXPECT_EQ(0, std::memcmp(out.observations.data(), r.observations.data(), r.observations.size() * sizeof(float)));
  EXPECT_EQ(result_problem(back, 9, 3), "");
}

// Malformed results are named: NaN stats, wrong sample count, bad leader, short payload.
TEST(Wire, ResultProblems) {
  idl::FlightResult w = to_idl(sample_result());
  EXPECT_NE(result_problem(w, 9, 4).find("observation_samples"), std::string::npos);
  EXPECT_NE(result_problem(w, 8, 3).find("robots"), std::string::npos);
  auto stats = w.stats();
  stats[0] = std::numeric_limits<double>::quiet_NaN();
  w.stats(stats);
  EXPECT_NE(result_problem(w, 9, 3).find("not finite"), std::string::npos);
  w = to_idl(sample_result());
  w.leader_id(9);
  EXPECT_NE(result_problem(w, 9, 3).find("leader_id"), std::string::npos);
  w = to_idl(sample_result());
  w.observations(std::vector<float>(5));
  EXPECT_NE(result_problem(w, 9, 3).find("observations"), std::string::npos);
  w.status(idl::RESULT_ERROR);
  EXPECT_EQ(result_problem(w, 9, 3), "");
}

// Status and progress types serialise (they carry keys and sequences).
TEST(Wire, StatusTypesCdrRoundTrip) {
  idl::WorkerStatus s;
  s.worker_id("host-1/123");
  s.slots(4);
  s.free_slots(3);
  s.prefetch(2);
  s.accepting(5);
  s.version("0.1.0");
  s.build_id("0.1.0+57f6ecf9a1b2-dirty/x86-64-v3/gcc-12.2.0");
  s.state(idl::WORKER_BUSY);
  pdds::set_key(s);
  EXPECT_EQ(cdr_round_trip<idl::WorkerStatusPubSubType>(s), s);
  idl::RunProgress p;
  p.run_id("run");
  pdds::set_key(p);
  p.phase(idl::PHASE_EVOLVING);
  p.best_flocking_history({3.0, 2.0, 1.5});
  EXPECT_EQ(cdr_round_trip<idl::RunProgressPubSubType>(p), p);
}

// Pins the status keys (idl/status.idl): FNV-1a 128 of the id, and the key
// hash Fast DDS sends with a dispose is that key itself, not an MD5 digest
// another vendor could not turn back into a key.
TEST(Wire, StatusKeysAreTheirOwnKeyHash) {
  EXPECT_EQ(pdds::key_hex(pdds::status_key("")), "6c62272e07bb014262b821756295c58d");  // FNV-1a 128 test vectors
  EXPECT_EQ(pdds::key_hex(pdds::status_key("a")), "d228cb696f1a8caf78912b704e4a8964");
  EXPECT_EQ(pdds::key_hex(pdds::status_key("foobar")), "343e1662793c64bf6f0d3597ba446f18");
  idl::WorkerStatus s;
  s.worker_id("lab-pc:4711-with-a-name-longer-than-sixteen-bytes");
  EXPECT_FALSE(pdds::key_matches(s));
  pdds::set_key(s);
  EXPECT_EQ(s.worker_key(), pdds::status_key(s.worker_id()));
  EXPECT_TRUE(pdds::key_matches(s));
  idl::WorkerStatusPubSubType type;
  eprosima::fastrtps::rtps::InstanceHandle_t handle;
  ASSERT_TRUE(type.getKey(&s, &handle, false));
  EXPECT_EQ(std::memcmp(handle.value, s.worker_key().data(), 16), 0);

  idl::RunProgress p;
  p.run_id("tiny-20250101-120301-0123abcd");
  pdds::set_key(p);
  EXPECT_TRUE(pdds::key_matches(p));
  p.run_id("another run");
  EXPECT_FALSE(pdds::key_matches(p));
  idl::RunProgressPubSubType progress_type;
  ASSERT_TRUE(progress_type.getKey(&p, &handle, false));
  EXPECT_EQ(std::memcmp(handle.value, p.run_key().data(), 16), 0);
}
