// The 16-gene chromosome (docs/design.md "The chromosome"): names, bounds, the
// hand-tuned controller, and validation of gene vectors from users or the wire.
#pragma once

#include <array>
#include <cstddef>
#include <span>
#include <string_view>
#include <vector>

namespace privflock {

inline constexpr std::size_t kGeneCount = 16;

struct GeneInfo {
  std::string_view name;  // as in JSON and error messages
  double lower;
  double upper;
};

// Schema order; bounds from the reference implementation.
extern const std::array<GeneInfo, kGeneCount> kGeneSchema;

// Named view of a chromosome. Field order = schema order.
struct Genes {
  double spread = 1.0;              // lattice spacing multiplier, [1, 2]
  // The leader's place in the formation, as the reference maps its genes 1
  // and 2 ("frontness", "sideness"): gene 1 picks across the direction of
  // travel (y), gene 2 along it (x).
  double leader_y = 0.0;            // gene 1, i_l^y, [-1, 1]
  double leader_x = 0.0;            // gene 2, i_l^x, [-1, 1]
  double omega = 1.0;               // ω, leader's trajectory-following weight, [0.5, 1.5]
  double leader_sep_weight = 0.3;   // [0, 1]
  double leader_ali_weight = 0.3;   // [0, 1]
  double leader_coh_weight = 0.3;   // [0, 2]
  double leader_sep_cutoff_m = 3.0;  // [1, 5]
  double leader_ali_radius_m = 20.0;  // [1, 20]
  double leader_coh_radius_m = 20.0;  // [1, 20]
  double sep_weight = 1.25;         // followers, [0.5, 1.5]
  double ali_weight = 1.0;          // [0.5, 1.5]
  double coh_weight = 0.75;         // [0.5, 1.5]
  double sep_cutoff_m = 3.0;        // [1, 5]
  double ali_radius_m = 20.0;       // [1, 20]
  double coh_radius_m = 20.0;       // [1, 20]
};

// Vector <-> struct, schema order. from_vector throws ConfigError on a wrong
// count, a non-finite value or a gene outside its bounds, naming the gene.
std::vector<double> to_vector(const Genes& g);
Genes genes_from_vector(std::span<const double> v);
// As genes_from_vector but without the bounds check (the hand-tuned controller
// uses radii of 200 m, outside the GA's search box); still rejects count/NaN.
Genes genes_from_vector_unbounded(std::span<const double> v);

// The paper's hand-tuned controller (pretraining flights): leader weights
// 0.3/0.3/0.3, cut-offs 3, follower weights 1.25/1.0/0.75, radii 200 m, ω 1,
// spread 1, and the given leader position in the formation.
Genes hand_tuned_genes(double leader_x, double leader_y);

}  // namespace privflock
