#include "worker/controllers.hpp"

#include <algorithm>
#include <cmath>
#include <bit>
#include <cstdint>
#include <tuple>
#include <utility>

namespace privflock {

ReynoldsParams follower_params(const Genes& g) {
  return {g.sep_weight,   g.ali_weight,   g.coh_weight,      g.sep_cutoff_m,
          g.ali_radius_m, g.coh_radius_m, kPos2VelocityScale};
}

ReynoldsParams leader_params(const Genes& g) {
  return {g.leader_sep_weight,   g.leader_ali_weight,   g.leader_coh_weight, g.leader_sep_cutoff_m,
          g.leader_ali_radius_m, g.leader_coh_radius_m, kPos2VelocityScale};
}

namespace {

int count_of(std::span<const Vec3> p) { return static_cast<int>(p.size()); }

Vec3 finish_separation(Vec3 sum, int n, double scale) {
  if (n == 0) return {};
  sum /= static_cast<double>(n);
  return normalized(sum) * scale;
}

Vec3 finish_alignment(Vec3 sum, int n, const Vec3& v_self) {
  sum += v_self;
  return sum / static_cast<double>(n + 1);
}

Vec3 finish_cohesion(Vec3 sum, int n, const Vec3& p_self, double scale) {
  const Vec3 centroid = sum / static_cast<double>(n);
  return normalized(centroid - p_self) * scale;
}

Vec3 combine(const ReynoldsParams& prm, const Vec3& sep, const Vec3& ali, const Vec3& coh) {
  return prm.sep_weight * sep + prm.ali_weight * ali + prm.coh_weight * coh;
}

// The leader skips zero-weight terms, as the reference does.
Vec3 combine_leader(const ReynoldsParams& prm, const Vec3& pursuit, const Vec3& sep,
                    const Vec3& ali, const Vec3& coh) {
  Vec3 out = pursuit;
  if (prm.sep_weight != 0.0) out += prm.sep_weight * sep;
  if (prm.ali_weight != 0.0) out += prm.ali_weight * ali;
  if (prm.coh_weight != 0.0) out += prm.coh_weight * coh;
  return out;
}

}  // namespace

Vec3 separation_term(std::span<const Vec3> p, int i, const ReynoldsParams& prm) {
  Vec3 sum;
  int n = 0;
  for (int j = 0; j < count_of(p); ++j) {
    if (j == i) continue;
    const Vec3 diff = p[i] - p[j];
    const double d2 = norm2(diff);
    if (d2 > 0.0 && d2 < prm.sep_cutoff_m * prm.sep_cutoff_m) {
      sum += diff * (1.0 / std::sqrt(d2));
      ++n;
    }
  }
  return finish_separation(sum, n, prm.pos2v_scale);
}

Vec3 alignment_term(std::span<const Vec3> p, std::span<const Vec3> v, int i,
                    const ReynoldsParams& prm) {
  Vec3 sum;
  int n = 0;
  for (int j = 0; j < count_of(p); ++j) {
    if (j != i && !(norm2(p[i] - p[j]) <= prm.ali_radius_m * prm.ali_radius_m)) continue;
    sum += v[j];
    ++n;
  }
  return finish_alignment(sum, n, v[i]);
}

Vec3 cohesion_term(std::span<const Vec3> p, int i, const ReynoldsParams& prm) {
  Vec3 sum;
  int n = 0;
  for (int j = 0; j < count_of(p); ++j) {
    if (j != i && !(norm2(p[i] - p[j]) <= prm.coh_radius_m * prm.coh_radius_m)) continue;
    sum += p[j];
    ++n;
  }
  return finish_cohesion(sum, n, p[i], prm.pos2v_scale);
}

Vec3 follower_command(std::span<const Vec3> p, std::span<const Vec3> v, int i,
                      const ReynoldsParams& prm) {
  return combine(prm, separation_term(p, i, prm), alignment_term(p, v, i, prm),
                 cohesion_term(p, i, prm));
}

Vec3 leader_command(std::span<const Vec3> p, std::span<const Vec3> v, int leader,
                    const ReynoldsParams& prm, const Vec3& target_W, double omega) {
  const Vec3 pursuit = normalized(target_W - p[leader]) * omega;
  return combine_leader(prm, pursuit, separation_term(p, leader, prm),
                        alignment_term(p, v, leader, prm), cohesion_term(p, leader, prm));
}

FlockController::FlockController(const ReynoldsParams& follower, const ReynoldsParams& leader,
                                 double omega, NeighbourSearch search)
    : follower_(follower), leader_(leader), omega_(omega), search_(search) {}

// Below this many robots the all-pairs pass is as cheap as binning them.
constexpr int kGridMinRobots = 24;
// Above this share of N² block candidates (each robot's 3x3x3 block summed
// over robots), the grid prunes too little to pay for itself (automatic).
constexpr double kGridMaxBlockShare = 0.5;

void FlockController::commands(std::span<const Vec3> p, std::span<const Vec3> v, int leader,
                               const Vec3& leader_target_W, std::span<Vec3> cmd) {
  const bool try_grid = search_ == NeighbourSearch::grid ||
                        (search_ == NeighbourSearch::automatic && count_of(p) >= kGridMinRobots);
  if (try_grid && commands_grid(p, v, leader, leader_target_W, cmd)) return;
  commands_all_pairs(p, v, leader, leader_target_W, cmd);
}

// Inlined into both passes (the all-pairs pass of a small flock pays for a call).
[[gnu::always_inline]] inline Vec3 FlockController::finish(int i, int leader, const Vec3& leader_target_W, std::span<const Vec3> p,
                             std::span<const Vec3> v, const Vec3& sep_sum, int sep_n, const Vec3& ali_sum, int ali_n,
                             const Vec3& coh_sum, int coh_n) const {
  const ReynoldsParams& prm = (i == leader) ? leader_ : follower_;
  const Vec3 sep = finish_separation(sep_sum, sep_n, prm.pos2v_scale);
  const Vec3 ali = finish_alignment(ali_sum, ali_n, v[i]);
  const Vec3 coh = finish_cohesion(coh_sum, coh_n, p[i], prm.pos2v_scale);
  if (i == leader) {
    const Vec3 pursuit = normalized(leader_target_W - p[i]) * omega_;
    return combine_leader(prm, pursuit, sep, ali, coh);
  }
  return combine(prm, sep, ali, coh);
}

// One pass over robot pairs (a, b), a < b, outer index ascending: robot i
// receives contributions from j < i, then itself (alignment/cohesion), then
// j > i, in index order. partners(a, f) calls f(b) for b > a ascending: every
// b (the all-pairs pass) or the candidates of a's block (the grid pass, which
// leaves out pairs no test can pass). With kMayCover, a class's alignment /
// cohesion term with *_all set is left out (the caller sets it to the
// flock-wide sum); the all-pairs pass computes every term.
template <bool kMayCover, class Partners>
void FlockController::pair_pass(std::span<const Vec3> p, std::span<const Vec3> v, int leader, const Terms& follower,
                                const Terms& lead, Partners&& partners) {
  const int n = count_of(p);
  acc_.assign(static_cast<std::size_t>(n), Accum{});
  for (int a = 0; a < n; ++a) {
    const Terms& ta = (a == leader) ? lead : follower;
    Accum& A = acc_[a];
    if (!(kMayCover && ta.ali_all)) {
      A.ali += v[a];
      ++A.ali_n;
    }
    if (!(kMayCover && ta.coh_all)) {
      A.coh += p[a];
      ++A.coh_n;
    }
    partners(a, [&](int b) {
      const Terms& tb = (b == leader) ? lead : follower;
      Accum& B = acc_[b];
      const Vec3 diff = p[a] - p[b];  // a away from b
      const double d2 = norm2(diff);
      const bool sep_a = d2 < ta.sep2;
      const bool sep_b = d2 < tb.sep2;
      if (d2 > 0.0 && (sep_a || sep_b)) {
        const double inv_d = 1.0 / std::sqrt(d2);
        if (sep_a) {
          A.sep += diff * inv_d;
          ++A.sep_n;
        }
        if (sep_b) {
          B.sep += (-1.0 * diff) * inv_d;
          ++B.sep_n;
        }
      }
      if (!(kMayCover && ta.ali_all) && d2 <= ta.ali2) {
        A.ali += v[b];
        ++A.ali_n;
      }
      if (!(kMayCover && tb.ali_all) && d2 <= tb.ali2) {
        B.ali += v[a];
        ++B.ali_n;
      }
      if (!(kMayCover && ta.coh_all) && d2 <= ta.coh2) {
        A.coh += p[b];
        ++A.coh_n;
      }
      if (!(kMayCover && tb.coh_all) && d2 <= tb.coh2) {
        B.coh += p[a];
        ++B.coh_n;
      }
    });
  }
}

FlockController::Terms FlockController::terms_of(const ReynoldsParams& prm) {
  return {prm.sep_cutoff_m * prm.sep_cutoff_m, prm.ali_radius_m * prm.ali_radius_m,
          prm.coh_radius_m * prm.coh_radius_m, false, false};
}

bool FlockController::commands_grid(std::span<const Vec3> p, std::span<const Vec3> v, int leader,
                                    const Vec3& leader_target_W, std::span<Vec3> cmd) {
  const int n = count_of(p);
  if (n == 0) return true;
  Vec3 lo = p[0], hi = p[0];
  for (const Vec3& q : p) {
    if (!is_finite(q)) return false;
    lo = {std::min(lo.x, q.x), std::min(lo.y, q.y), std::min(lo.z, q.z)};
    hi = {std::max(hi.x, q.x), std::max(hi.y, q.y), std::max(hi.z, q.z)};
  }
  // No pair is farther apart than the bounding box's diagonal; the margin
  // covers the rounding of every pair's squared distance.
  const double diag2 = norm2(hi - lo) * (1.0 + 1e-9);
  const bool has_leader = leader >= 0 && leader < n;
  const bool has_followers = n > (has_leader ? 1 : 0);
  Terms follower = terms_of(follower_), lead = terms_of(leader_);
  double reach = 0;  // the largest distance a test must still see
  bool need_ali_sum = false, need_coh_sum = false;
  for (auto [t, prm, present] : {std::tuple{&follower, &follower_, has_followers}, {&lead, &leader_, has_leader}}) {
    if (!present) continue;
    t->ali_all = diag2 <= t->ali2;
    t->coh_all = diag2 <= t->coh2;
    reach = std::max(reach, prm->sep_cutoff_m);
    if (t->ali_all) need_ali_sum = true; else reach = std::max(reach, prm->ali_radius_m);
    if (t->coh_all) need_coh_sum = true; else reach = std::max(reach, prm->coh_radius_m);
  }
  if (!grid_.build(p, reach, std::max(27, 8 * n))) return false;
  // The blocks' candidates against the all-pairs pass's N² / 2 pairs.
  if (search_ == NeighbourSearch::automatic &&
      static_cast<double>(grid_.block_pairs()) > kGridMaxBlockShare * static_cast<double>(n) * n) {
    return false;
  }
  // Candidates b > a of a's block, ascending: a bit per robot.
  const std::size_t words = static_cast<std::size_t>(n + 63) / 64;
  bits_.assign(words, 0);
  pair_pass<true>(p, v, leader, follower, lead, [&](int a, auto&& f) {
    std::size_t last = 0;
    grid_.for_block(grid_.member_cell(a), [&](int b) {
      if (b <= a) return;
      const auto w = static_cast<std::size_t>(b) / 64;
      bits_[w] |= std::uint64_t{1} << (b % 64);
      last = std::max(last, w);
    });
    for (std::size_t w = static_cast<std::size_t>(a) / 64; w <= last; ++w) {
      std::uint64_t word = bits_[w];
      bits_[w] = 0;
      while (word != 0) {
        f(static_cast<int>(w * 64) + std::countr_zero(word));
        word &= word - 1;
      }
    }
  });
  // Flock-wide sums in index order: every robot's all-pairs sum when its
  // radius covers every pair.
  Vec3 ali_all_sum, coh_all_sum;
  if (need_ali_sum)
    for (const Vec3& vj : v.first(static_cast<std::size_t>(n))) ali_all_sum += vj;
  if (need_coh_sum)
    for (const Vec3& pj : p) coh_all_sum += pj;
  for (int i = 0; i < n; ++i) {
    Accum& A = acc_[i];
    const Terms& t = (i == leader) ? lead : follower;
    if (t.ali_all) A.ali = ali_all_sum, A.ali_n = n;
    if (t.coh_all) A.coh = coh_all_sum, A.coh_n = n;
    cmd[i] = finish(i, leader, leader_target_W, p, v, A.sep, A.sep_n, A.ali, A.ali_n, A.coh, A.coh_n);
  }
  return true;
}

void FlockController::commands_all_pairs(std::span<const Vec3> p, std::span<const Vec3> v, int leader,
                                         const Vec3& leader_target_W, std::span<Vec3> cmd) {
  const int n = count_of(p);
  pair_pass<false>(p, v, leader, terms_of(follower_), terms_of(leader_), [n](int a, auto&& f) {
    for (int b = a + 1; b < n; ++b) f(b);
  });
  for (int i = 0; i < n; ++i) {
    const Accum& A = acc_[i];
    cmd[i] = finish(i, leader, leader_target_W, p, v, A.sep, A.sep_n, A.ali, A.ali_n, A.coh, A.coh_n);
  }
}

}  // namespace privflock
