#include "worker/controllers.hpp"

#include <cmath>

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
                                 double omega)
    : follower_(follower), leader_(leader), omega_(omega) {}

void FlockController::commands(std::span<const Vec3> p, std::span<const Vec3> v, int leader,
                               const Vec3& leader_target_W, std::span<Vec3> cmd) {
  const int n = count_of(p);
  acc_.assign(static_cast<std::size_t>(n), Accum{});
  // Pairs (a, b), a < b, outer index ascending: robot i receives contributions
  // from j < i, then itself (alignment/cohesion), then j > i, in index order.
  for (int a = 0; a < n; ++a) {
    const ReynoldsParams& pa = (a == leader) ? leader_ : follower_;
    Accum& A = acc_[a];
    A.ali += v[a];
    ++A.ali_n;
    A.coh += p[a];
    ++A.coh_n;
    for (int b = a + 1; b < n; ++b) {
      const ReynoldsParams& pb = (b == leader) ? leader_ : follower_;
      Accum& B = acc_[b];
      const Vec3 diff = p[a] - p[b];  // a away from b
      const double d2 = norm2(diff);
      const bool sep_a = d2 < pa.sep_cutoff_m * pa.sep_cutoff_m;
      const bool sep_b = d2 < pb.sep_cutoff_m * pb.sep_cutoff_m;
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
      if (d2 <= pa.ali_radius_m * pa.ali_radius_m) {
        A.ali += v[b];
        ++A.ali_n;
      }
      if (d2 <= pb.ali_radius_m * pb.ali_radius_m) {
        B.ali += v[a];
        ++B.ali_n;
      }
      if (d2 <= pa.coh_radius_m * pa.coh_radius_m) {
        A.coh += p[b];
        ++A.coh_n;
      }
      if (d2 <= pb.coh_radius_m * pb.coh_radius_m) {
        B.coh += p[a];
        ++B.coh_n;
      }
    }
  }
  for (int i = 0; i < n; ++i) {
    const ReynoldsParams& prm = (i == leader) ? leader_ : follower_;
    const Accum& A = acc_[i];
    const Vec3 sep = finish_separation(A.sep, A.sep_n, prm.pos2v_scale);
    const Vec3 ali = finish_alignment(A.ali, A.ali_n, v[i]);
    const Vec3 coh = finish_cohesion(A.coh, A.coh_n, p[i], prm.pos2v_scale);
    if (i == leader) {
      const Vec3 pursuit = normalized(leader_target_W - p[i]) * omega_;
      cmd[i] = combine_leader(prm, pursuit, sep, ali, coh);
    } else {
      cmd[i] = combine(prm, sep, ali, coh);
    }
  }
}

}  // namespace privflock
