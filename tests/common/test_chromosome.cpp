// The chromosome schema: conversions and the gene validation that names the gene.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "common/chromosome.hpp"
#include "common/config.hpp"

using namespace privflock;

namespace {
std::string error_of(const std::vector<double>& v) {
  try {
    genes_from_vector(v);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}
std::vector<double> midpoints() {
  std::vector<double> v;
  for (const auto& g : kGeneSchema) v.push_back(0.5 * (g.lower + g.upper));
  return v;
}
}  // namespace

// Vector -> struct -> vector is the identity, in schema order.
TEST(Chromosome, RoundTrip) {
  const std::vector<double> v = midpoints();
  EXPECT_EQ(to_vector(genes_from_vector(v)), v);
  EXPECT_EQ(genes_from_vector(v).omega, 1.0);
  EXPECT_EQ(kGeneSchema[3].name, "omega");
}

// Out of bounds, NaN and wrong count are rejected with the gene's name.
TEST(Chromosome, ValidationNamesGene) {
  auto v = midpoints();
  v[6] = 2.5;
  EXPECT_NE(error_of(v).find("leader_coh_weight"), std::string::npos) << error_of(v);
  EXPECT_NE(error_of(v).find("[0, 2]"), std::string::npos);
  v = midpoints();
  v[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(error_of(v).find("spread"), std::string::npos);
  EXPECT_NE(error_of(std::vector<double>(15, 1.0)).find("expected 16"), std::string::npos);
}

// The hand-tuned controller has the paper's values and is outside the GA box (radii 200).
TEST(Chromosome, HandTuned) {
  const Genes g = hand_tuned_genes(0.5, -0.5);
  EXPECT_EQ(g.sep_weight, 1.25);
  EXPECT_EQ(g.coh_weight, 0.75);
  EXPECT_EQ(g.ali_radius_m, 200.0);
  EXPECT_EQ(g.leader_x, 0.5);
  EXPECT_THROW(genes_from_vector(to_vector(g)), ConfigError);
  EXPECT_NO_THROW(genes_from_vector_unbounded(to_vector(g)));
}
