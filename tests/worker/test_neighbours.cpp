// Spatial neighbourhoods (worker/neighbour_grid.hpp) change no result: whole
// flights pinned by hashes taken with the all-pairs loops before the grid
// existed, and the grid path against the all-pairs reference path, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include "common/atomic_file.hpp"
#include "common/chromosome.hpp"
#include "common/rng.hpp"
#include "common/wire.hpp"
#include "tests/worker/reynolds_params.hpp"
#include "worker/controllers.hpp"
#include "worker/formation.hpp"
#include "worker/metrics.hpp"
#include "worker/neighbour_grid.hpp"
#include "worker/physics_world.hpp"
#include "worker/simulator.hpp"

namespace privflock {
namespace {

// FNV-1a over bytes, from the start state the golden hashes below were taken with.
struct Fnv {
  std::uint64_t h = 1469598103934665603ull;
  void bytes(const void* p, std::size_t n) { h = fnv1a64(std::string_view(static_cast<const char*>(p), n), h); }
  void f64(double x) { bytes(&x, sizeof x); }
  void i64(long long x) { bytes(&x, sizeof x); }
  void vec(const Vec3& v) { f64(v.x), f64(v.y), f64(v.z); }
};

// Everything a flight returns but its wall time, and its full-rate trace.
std::uint64_t flight_hash(const FlightResult& r, const FlightTrace& trace) {
  Fnv f;
  f.i64(static_cast<int>(r.status));
  f.bytes(r.error.data(), r.error.size());
  f.i64(r.robots);
  f.i64(r.leader_id);
  f.i64(r.observation_samples);
  f.bytes(r.observations.data(), r.observations.size() * sizeof(float));
  FlightResult stats_only;
  stats_only.stats = r.stats;
  const auto wire = to_idl(stats_only).stats();
  f.bytes(wire.data(), wire.size() * sizeof(double));
  f.i64(trace.robots);
  f.i64(trace.leader_id);
  for (const TraceSample& s : trace.samples) {
    f.f64(s.t_s);
    f.i64(s.robot);
    f.vec(s.p_W);
    f.vec(s.v_W);
    f.i64(s.is_leader);
    f.i64(s.crashed);
    f.f64(s.tracking_error_m);
  }
  return f.h;
}

// Genes drawn uniformly from the GA's search box (radii 1-20 m, cut-offs 1-5 m).
Genes ga_genes(std::uint64_t seed) {
  Rng rng(seed);
  std::vector<double> v;
  for (const GeneInfo& g : kGeneSchema) v.push_back(rng.uniform(g.lower, g.upper));
  return genes_from_vector(v);
}

struct Case {
  std::string name;
  FlightSpec spec;
};

FlightSpec base_spec(int robots, double flocking_s = 30.0) {
  FlightSpec spec;
  spec.flight.robots = robots;
  spec.flight.flocking_s = flocking_s;
  spec.flight.settle_s = flocking_s < 60.0 ? 10.0 : 60.0;
  spec.genes = hand_tuned_genes(0.0, 0.0);
  spec.seed = 17;
  return spec;
}

// Flights that exercise every neighbourhood: the hand-tuned controller (radii
// 200 m: everyone sees everyone) at several N, GA genes (bounded radii) with
// crashes and with elastic contacts, noise, robots far apart (nobody within
// any radius or the sensing range), and robots held on a lattice whose
// spacing equals every radius, so comparisons sit on their boundaries.
std::vector<Case> cases() {
  std::vector<Case> out;
  for (int n : {2, 9, 30}) out.push_back({"hand_tuned_" + std::to_string(n), base_spec(n)});
  out.push_back({"hand_tuned_100_full", base_spec(100, 180.0)});
  // GA genomes: flocking with a few or no contacts, crashing, and pressing
  // together under elastic contacts.
  for (const auto& [name, n, seed] : {std::tuple{"ga_9", 9, 1009}, {"ga_30", 30, 1030}, {"ga_100", 100, 1001},
                                      {"ga_100_crashes", 100, 1003}, {"ga_100_mostly_crash", 100, 1007}}) {
    FlightSpec s = base_spec(n);
    s.genes = ga_genes(static_cast<std::uint64_t>(seed));
    out.push_back({name, s});
  }
  {
    FlightSpec s = base_spec(30);
    s.genes = ga_genes(1003);
    s.flight.contact = ContactModel::elastic;
    out.push_back({"ga_30_elastic", s});
  }
  {
    FlightSpec s = base_spec(30);
    s.genes = ga_genes(78);
    s.flight.noise.observation_std_m = 0.1;
    s.flight.noise.actuation_std_mps = 0.1;
    out.push_back({"ga_30_noise", s});
  }
  {
    FlightSpec s = base_spec(30);
    s.flight.lattice_spacing_m = 60.0;
    s.genes = ga_genes(79);
    out.push_back({"ga_30_far_apart", s});
  }
  {
    // No random velocities and one altitude: the lattice holds until flocking,
    // its neighbours 3 m apart with every radius and the sensing range 3 m.
    FlightSpec s = base_spec(25);
    s.flight.lattice_spacing_m = 3.0;
    s.flight.min_altitude_m = s.flight.max_altitude_m = 8.0;
    s.flight.random_velocity_mps = 0.0;
    s.flight.sensing_range_m = 3.0;
    s.genes = ga_genes(80);
    s.genes.spread = 1.0;
    s.genes.sep_cutoff_m = s.genes.leader_sep_cutoff_m = 3.0;
    s.genes.ali_radius_m = s.genes.leader_ali_radius_m = 3.0;
    s.genes.coh_radius_m = s.genes.leader_coh_radius_m = 3.0;
    out.push_back({"lattice_at_cutoff_25", s});
  }
  return out;
}

// Hashes of the flights above, first taken with the all-pairs loops before the
// grid existed, retaken once when flights moved from glibc's sin and log to
// common/det_math.hpp (the all-pairs and grid paths still agree bit for bit:
// Neighbours tests below; -ffp-contract=off). A
// mismatch means a flight's result changed; retake them only for a deliberate
// change of the flight model, from the hashes the failures print.
const std::vector<std::pair<std::string, std::uint64_t>> kGolden = {
    {"hand_tuned_2", 0xdc1116a36612ef41ull},
    {"hand_tuned_9", 0x89d963cbd3136de5ull},
    {"hand_tuned_30", 0xb433ede01cecc8b9ull},
    {"hand_tuned_100_full", 0xd1290212ca571c41ull},
    {"ga_9", 0x5dc04998c6187310ull},
    {"ga_30", 0x12cb4b0ece5b30eaull},
    {"ga_100", 0x84d0b248bc55f0b8ull},
    {"ga_100_crashes", 0xe4c8c3942f5bebedull},
    {"ga_100_mostly_crash", 0x6a9bda6f28605ee7ull},
    {"ga_30_elastic", 0x90531fbff6fa0200ull},
    {"ga_30_noise", 0x3857734538b595afull},
    {"ga_30_far_apart", 0x9e6eb65eef9a4ca2ull},
    {"lattice_at_cutoff_25", 0xea96a520ead85983ull},
};

TEST(Neighbours, FlightsMatchTheAllPairsGoldenHashes) {
  for (const Case& c : cases()) {
    FlightTrace trace;
    const FlightResult r = simulate_flight(c.spec, &trace);
    const std::uint64_t h = flight_hash(r, trace);
    bool found = false;
    for (const auto& [name, want] : kGolden) {
      if (name != c.name) continue;
      found = true;
      char got[32];
      std::snprintf(got, sizeof got, "0x%016llxull", static_cast<unsigned long long>(h));
      EXPECT_EQ(h, want) << c.name << ": hash " << got << " (" << r.stats.crashed_robots << " crashed)";
    }
    EXPECT_TRUE(found) << c.name << " has no golden hash";
  }
}

// Every flight above is the same, bit for bit, with the all-pairs loops, the
// grid everywhere and the automatic choice (trace, observations, statistics).
TEST(Neighbours, FlightsAreBitIdenticalOnEveryPath) {
  for (const Case& c : cases()) {
    std::uint64_t want = 0;
    for (NeighbourSearch search : {NeighbourSearch::all_pairs, NeighbourSearch::grid, NeighbourSearch::automatic}) {
      SimulatorOptions options;
      options.neighbours = search;
      FlightTrace trace;
      const FlightResult r = simulate_flight(c.spec, &trace, options);
      ASSERT_EQ(r.status, FlightStatus::ok) << c.name << ": " << r.error;
      const std::uint64_t h = flight_hash(r, trace);
      if (search == NeighbourSearch::all_pairs)
        want = h;
      else
        EXPECT_EQ(h, want) << c.name << " search " << static_cast<int>(search);
    }
  }
}

// ---- The parts, on hand-made positions --------------------------------------

// Positions that stress a cell list: random clouds, flat and collinear flocks,
// lattices whose spacing is the radius (pairs exactly at the cut-off, robots
// exactly on cell boundaries), coincident robots, robots far apart and a
// lone robot far from a tight group.
std::vector<std::vector<Vec3>> layouts(int n, std::uint64_t seed) {
  Rng rng(seed);
  std::vector<std::vector<Vec3>> out;
  auto add = [&](auto f) {
    std::vector<Vec3> p;
    for (int i = 0; i < n; ++i) p.push_back(f(i));
    out.push_back(std::move(p));
  };
  add([&](int) { return Vec3{rng.uniform(-20, 20), rng.uniform(-20, 20), rng.uniform(6, 12)}; });
  add([&](int) { return Vec3{rng.uniform(-5, 5), rng.uniform(-5, 5), 8.0}; });
  add([&](int i) { return Vec3{3.0 * i, 0.0, 8.0}; });
  const int side = std::max(1, static_cast<int>(std::ceil(std::cbrt(n))));
  add([&](int i) { return Vec3{3.0 * (i % side), 3.0 * ((i / side) % side), 3.0 * (i / (side * side))}; });
  add([&](int i) { return Vec3{2.0 * (i % side), 2.0 * (i / side), 0.0}; });
  add([&](int i) { return Vec3{1.0 * (i % 4), 0.0, 0.0}; });  // coincident robots
  add([&](int i) { return Vec3{100.0 * i, -50.0 * i, 10.0 + i}; });
  add([&](int i) {
    return i == n - 1 ? Vec3{500, 500, 500} : Vec3{rng.uniform(0, 2), rng.uniform(0, 2), rng.uniform(0, 2)};
  });
  {
    std::vector<Vec3> d = diamond_formation(n, 4.0);
    if (static_cast<int>(d.size()) == n) {
      for (Vec3& q : d) q.z = 8.0;
      out.push_back(d);
    }
  }
  return out;
}

bool same_bits(std::span<const Vec3> a, std::span<const Vec3> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(Vec3)) == 0;
}
bool same_bits(std::span<const double> a, std::span<const double> b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

ReynoldsParams reynolds(double cutoff, double ali, double coh) { return test_reynolds_params(cutoff, ali, coh); }

const std::vector<int> kCounts{1, 2, 3, 9, 30, 100, 257};

// The controllers' commands through the grid equal the all-pairs pass for
// every layout, radius (0, the lattice spacings, GA-sized, covering the
// flock, mixed between leader and followers) and leader choice.
TEST(Neighbours, ControllerGridEqualsAllPairs) {
  const std::vector<std::pair<ReynoldsParams, ReynoldsParams>> params{
      {reynolds(3, 200, 200), reynolds(3, 200, 200)},   // hand-tuned
      {reynolds(3, 3, 3), reynolds(2, 2, 2)},           // radii = lattice spacings
      {reynolds(1, 20, 10), reynolds(5, 1, 20)},        // GA box corners
      {reynolds(0, 0, 0), reynolds(0, 0, 0)},           // nothing in reach
      {reynolds(5, 200, 4), reynolds(1, 4, 200)},       // one term covers the flock, the other not
      {reynolds(3, 1e9, 1e9), reynolds(3, 1e9, 1e9)}};
  int checked = 0;
  for (int n : kCounts) {
    for (const std::vector<Vec3>& p : layouts(n, 100 + static_cast<std::uint64_t>(n))) {
      Rng rng(7);
      std::vector<Vec3> v;
      for (int i = 0; i < n; ++i) v.push_back({rng.uniform(-2, 2), rng.uniform(-2, 2), rng.uniform(-1, 1)});
      for (const auto& [follower, lead] : params) {
        for (int leader : {-1, 0, n - 1, n / 2}) {
          std::vector<Vec3> want(p.size()), got(p.size()), got_auto(p.size());
          FlockController all(follower, lead, 1.0, NeighbourSearch::all_pairs);
          FlockController grid(follower, lead, 1.0, NeighbourSearch::grid);
          FlockController automatic(follower, lead, 1.0, NeighbourSearch::automatic);
          const Vec3 target{50, 10, 8};
          all.commands(p, v, leader, target, want);
          grid.commands(p, v, leader, target, got);
          automatic.commands(p, v, leader, target, got_auto);
          ASSERT_TRUE(same_bits(want, got)) << "n " << n << " leader " << leader << " cut-off " << follower.sep_cutoff_m;
          ASSERT_TRUE(same_bits(want, got_auto)) << "n " << n << " leader " << leader;
          // And the per-robot reference functions.
          for (int i = 0; i < n; ++i) {
            const Vec3 one = i == leader ? leader_command(p, v, i, lead, target, 1.0) : follower_command(p, v, i, follower);
            ASSERT_EQ(std::memcmp(&one, &got[static_cast<std::size_t>(i)], sizeof(Vec3)), 0) << "robot " << i;
          }
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 1000);
}

// Nearest-neighbour and nearest-flying distances and proximity connectivity
// through the grid equal the all-pairs loops, for every layout, crash pattern
// and range (including ranges equal to the lattice spacings).
TEST(Neighbours, MetricsGridEqualsAllPairs) {
  NeighbourGrid grid;
  std::vector<int> scratch, graph;
  for (int n : kCounts) {
    for (const std::vector<Vec3>& p : layouts(n, 200 + static_cast<std::uint64_t>(n))) {
      const auto size = static_cast<std::size_t>(n);
      std::vector<double> want(size), got(size);
      if (n >= 2) {
        nearest_neighbour_distances(p, want);
        nearest_neighbour_distances(p, got, grid);
        ASSERT_TRUE(same_bits(want, got)) << "n " << n;
        const std::vector<double> nn = want;
        Rng rng(5);
        std::vector<std::vector<std::uint8_t>> patterns{std::vector<std::uint8_t>(size, 0),
                                                        std::vector<std::uint8_t>(size, 1)};
        std::vector<std::uint8_t> one_flying(size, 1), random(size);
        one_flying[size / 2] = 0;
        for (auto& c : random) c = rng.uniform() < 0.4;
        patterns.push_back(one_flying);
        patterns.push_back(random);
        for (const auto& crashed : patterns) {
          nearest_flying_distances(p, crashed, want);
          nearest_flying_distances(p, crashed, nn, got, grid, scratch);
          ASSERT_TRUE(same_bits(want, got)) << "n " << n;
        }
      }
      for (double range : {0.0, 1.0, 2.0, 3.0, 3.0 * std::sqrt(2.0), 10.0, 1e4}) {
        EXPECT_EQ(proximity_connected(p, range, graph), proximity_connected(p, range, graph, grid))
            << "n " << n << " range " << range;
      }
    }
  }
}

// The accumulated statistics are the same on both paths, crashes included.
TEST(Neighbours, MetricsAccumulatorGridEqualsAllPairs) {
  for (int n : {2, 30, 100}) {
    MetricsAccumulator all(n, 10.0, 50, kAlignmentEpsilon, NeighbourSearch::all_pairs);
    MetricsAccumulator grid(n, 10.0, 50, kAlignmentEpsilon, NeighbourSearch::grid);
    Rng rng(9);
    std::vector<std::uint8_t> crashed(static_cast<std::size_t>(n), 0);
    for (int k = 0; k < 50; ++k) {
      std::vector<Vec3> p, v;
      for (int i = 0; i < n; ++i) {
        p.push_back({rng.uniform(-15, 15) + k, rng.uniform(-15, 15), rng.uniform(0.25, 12)});
        v.push_back({rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1)});
      }
      if (k % 10 == 9) crashed[static_cast<std::size_t>(rng.uniform() * n)] = 1;
      all.add_sample(p, v, 0.1 * k, crashed);
      grid.add_sample(p, v, 0.1 * k, crashed);
    }
    FlightResult a, b;
    a.stats = all.stats(3);
    b.stats = grid.stats(3);
    const auto wa = to_idl(a).stats(), wb = to_idl(b).stats();
    ASSERT_EQ(wa.size(), wb.size());
    EXPECT_EQ(std::memcmp(wa.data(), wb.data(), wa.size() * sizeof(double)), 0) << "n " << n;
  }
}

// The free-flight bound through the grid sends exactly the same steps to
// Bullet as the all-pairs bound: two worlds driven alike (robots pushed
// together and apart, some crashed to rest on the ground) stay identical.
TEST(Neighbours, FreeFlightBoundGridEqualsAllPairs) {
  for (int n : {2, 30, 100}) {
    const RobotModel robot;
    std::vector<Vec3> start = diamond_formation(n, 1.5);
    for (Vec3& q : start) q.z = 3.0;
    PhysicsWorld all(robot, start, 240.0), grid(robot, start, 240.0);
    all.set_neighbour_search(NeighbourSearch::all_pairs);
    grid.set_neighbour_search(NeighbourSearch::grid);
    Rng rng(11);
    std::vector<Vec3> pa(start), va(start.size()), pg(start.size()), vg(start.size());
    std::vector<Vec3> force(start.size());
    for (long s = 0; s < 4000; ++s) {
      if (s % 240 == 0) {
        // Every other second towards the flock's centre, else at random.
        for (std::size_t i = 0; i < force.size(); ++i) {
          const Vec3 in = Vec3{0, 0, 3} - pa[i];
          force[i] = (s / 240) % 2 == 1 ? in * (3.0 / (norm(in) + 1e-3)) + Vec3{0, 0, kGravityMps2}
                                        : Vec3{rng.uniform(-6, 6), rng.uniform(-6, 6), kGravityMps2 + rng.uniform(-3, 3)};
        }
        if (s > 0 && s % 960 == 0 && n > 2) {  // now and then a robot crashes
          const int i = static_cast<int>(rng.uniform() * n);
          all.rest(i, {pa[static_cast<std::size_t>(i)].x, pa[static_cast<std::size_t>(i)].y, robot.radius_m});
          grid.rest(i, {pa[static_cast<std::size_t>(i)].x, pa[static_cast<std::size_t>(i)].y, robot.radius_m});
        }
      }
      for (int i = 0; i < n; ++i) {
        if (all.resting(i)) continue;
        all.apply_force(i, force[static_cast<std::size_t>(i)]);
        grid.apply_force(i, force[static_cast<std::size_t>(i)]);
      }
      all.step();
      grid.step();
      all.read_state(pa, va);
      grid.read_state(pg, vg);
      ASSERT_EQ(all.bullet_steps(), grid.bullet_steps()) << "n " << n << " step " << s;
      ASSERT_EQ(all.free_steps_ahead(), grid.free_steps_ahead()) << "n " << n << " step " << s;
      ASSERT_TRUE(same_bits(pa, pg) && same_bits(va, vg)) << "n " << n << " step " << s;
    }
    EXPECT_GT(all.bullet_steps(), 0) << "n " << n;
    EXPECT_LT(all.bullet_steps(), 4000) << "n " << n;
  }
}

// A grid bins every robot once, keeps indices ascending within a cell, and
// its blocks hold every pair within the cell width it was built for.
TEST(Neighbours, GridBlocksHoldEveryPairWithinTheRadius) {
  NeighbourGrid grid;
  for (int n : kCounts) {
    for (const std::vector<Vec3>& p : layouts(n, 300 + static_cast<std::uint64_t>(n))) {
      for (double r : {0.0, 0.5, 2.0, 3.0, 7.5, 1e3}) {
        ASSERT_TRUE(grid.build(p, r, 8 * n));
        for (int i = 0; i < n; ++i) {
          std::vector<int> block;
          grid.for_block(grid.member_cell(i), [&](int j) { block.push_back(j); });
          for (int j = 0; j < n; ++j) {
            const double d2 = norm2(p[static_cast<std::size_t>(i)] - p[static_cast<std::size_t>(j)]);
            if (d2 <= r * r) {
              ASSERT_NE(std::find(block.begin(), block.end(), j), block.end()) << "n " << n << " r " << r;
            }
          }
        }
        std::vector<int> all;
        const NeighbourGrid::Cell c = grid.member_cell(0);
        for (int k = 0; k <= grid.last_ring(c); ++k) grid.for_ring(c, k, [&](int j) { all.push_back(j); });
        std::sort(all.begin(), all.end());
        ASSERT_EQ(static_cast<int>(all.size()), n);
        for (int j = 0; j < n; ++j) ASSERT_EQ(all[static_cast<std::size_t>(j)], j);
      }
    }
  }
  // Non-finite positions: no grid (callers fall back to all pairs).
  const std::vector<Vec3> bad{{0, 0, 0}, {std::numeric_limits<double>::quiet_NaN(), 0, 0}};
  EXPECT_FALSE(grid.build(bad, 1.0, 16));
  const std::vector<Vec3> huge{{-1e308, 0, 0}, {1e308, 0, 0}};  // the extent overflows
  EXPECT_FALSE(grid.build(huge, 1.0, 16));
}

}  // namespace
}  // namespace privflock
