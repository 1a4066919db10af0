#include "common/chromosome.hpp"

#include <cmath>
#include <sstream>

#include "common/config.hpp"

namespace privflock {

const std::array<GeneInfo, kGeneCount> kGeneSchema{{
    {"spread", 1.0, 2.0},
    {"leader_y", -1.0, 1.0},
    {"leader_x", -1.0, 1.0},
    {"omega", 0.5, 1.5},
    {"leader_sep_weight", 0.0, 1.0},
    {"leader_ali_weight", 0.0, 1.0},
    {"leader_coh_weight", 0.0, 2.0},
    {"leader_sep_cutoff_m", 1.0, 5.0},
    {"leader_ali_radius_m", 1.0, 20.0},
    {"leader_coh_radius_m", 1.0, 20.0},
    {"sep_weight", 0.5, 1.5},
    {"ali_weight", 0.5, 1.5},
    {"coh_weight", 0.5, 1.5},
    {"sep_cutoff_m", 1.0, 5.0},
    {"ali_radius_m", 1.0, 20.0},
    {"coh_radius_m", 1.0, 20.0},
}};

namespace {

// Field pointers in schema order, so struct <-> vector stays one table.
constexpr std::array<double Genes::*, kGeneCount> kFields{
    &Genes::spread,           &Genes::leader_y,          &Genes::leader_x,
    &Genes::omega,            &Genes::leader_sep_weight, &Genes::leader_ali_weight,
    &Genes::leader_coh_weight, &Genes::leader_sep_cutoff_m, &Genes::leader_ali_radius_m,
    &Genes::leader_coh_radius_m, &Genes::sep_weight,     &Genes::ali_weight,
    &Genes::coh_weight,       &Genes::sep_cutoff_m,      &Genes::ali_radius_m,
    &Genes::coh_radius_m,
};

Genes from_vector(std::span<const double> v, bool check_bounds) {
  if (v.size() != kGeneCount) {
    std::ostringstream os;
    os << "genes: expected " << kGeneCount << " values, got " << v.size();
    throw ConfigError(os.str());
  }
  Genes g;
  for (std::size_t i = 0; i < kGeneCount; ++i) {
    const GeneInfo& info = kGeneSchema[i];
    const double x = v[i];
    if (!std::isfinite(x)) {
      std::ostringstream os;
      os << "gene " << info.name << " (index " << i << ") must be finite, got " << x;
      throw ConfigError(os.str());
    }
    if (check_bounds && (x < info.lower || x > info.upper)) {
      std::ostringstream os;
      os.precision(17);
      os << "gene " << info.name << " (index " << i << ") must be in [" << info.lower << ", "
         << info.upper << "], got " << x;
      throw ConfigError(os.str());
    }
    g.*kFields[i] = x;
  }
  return g;
}

}  // namespace

std::vector<double> to_vector(const Genes& g) {
  std::vector<double> v(kGeneCount);
  for (std::size_t i = 0; i < kGeneCount; ++i) v[i] = g.*kFields[i];
  return v;
}

Genes genes_from_vector(std::span<const double> v) { return from_vector(v, true); }

Genes genes_from_vector_unbounded(std::span<const double> v) { return from_vector(v, false); }

Genes hand_tuned_genes(double leader_x, double leader_y) {
  Genes g;
  g.spread = 1.0;
  g.leader_x = leader_x;
  g.leader_y = leader_y;
  g.omega = 1.0;
  g.leader_sep_weight = 0.3;
  g.leader_ali_weight = 0.3;
  g.leader_coh_weight = 0.3;
  g.leader_sep_cutoff_m = 3.0;
  g.leader_ali_radius_m = 200.0;
  g.leader_coh_radius_m = 200.0;
  g.sep_weight = 1.25;
  g.ali_weight = 1.0;
  g.coh_weight = 0.75;
  g.sep_cutoff_m = 3.0;
  g.ali_radius_m = 200.0;
  g.coh_radius_m = 200.0;
  return g;
}

}  // namespace privflock
