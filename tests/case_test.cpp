// SPDX-License-Identifier: MIT
// Tests for engine/setup/case.cpp and engine/setup/specimen.cpp: defaults, overrides, the packing and voids.
#include "engine/setup/case.h"

#include <gtest/gtest.h>

#include <cmath>

#include <nlohmann/json.hpp>

#include "engine/setup/specimen.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

TEST(Case, DefaultsAreTable1) {
  const CaseSpec c = test::spec_from(R"({"name": "x"})");
  EXPECT_EQ(c.materials[0].E, 28e9);
  EXPECT_EQ(c.materials[0].G, 13e9);
  EXPECT_EQ(c.materials[0].tensile_strength, 31e6);
  EXPECT_EQ(c.materials[0].compressive_strength, 250e6);
  EXPECT_EQ(c.contact.normal_stiffness, 2.6e8);
  EXPECT_EQ(c.contact.friction_angle_deg, 45);
  EXPECT_EQ(c.specimen.particle_diameter, 0.005);
  EXPECT_EQ(c.specimen.density, 7845);
}

TEST(Case, MatrixSetsEveryBeamTypeUnlessTold) {
  const CaseSpec c = test::spec_from(R"({"materials": {"matrix": {"E": 1e9}, "bond": {"E": 2e9}}})");
  EXPECT_EQ(c.materials[0].E, 1e9);
  EXPECT_EQ(c.materials[1].E, 1e9);
  EXPECT_EQ(c.materials[2].E, 2e9);
}

TEST(Case, OverridesByPath) {
  nlohmann::json j = nlohmann::json::parse(R"({"name": "x", "specimen": {"width": 0.06}})");
  apply_override(j, "specimen.width=0.1");
  apply_override(j, "failure.enabled=false");
  apply_override(j, "name=other");
  const CaseSpec c = parse_case(j);
  EXPECT_EQ(c.specimen.width, 0.1);
  EXPECT_FALSE(c.failure.enabled);
  EXPECT_EQ(c.name, "other");
  EXPECT_THROW(apply_override(j, "noequals"), CaseError);
}

TEST(Case, RoundTripsThroughItsEffectiveJson) {
  const CaseSpec c = test::spec_from(R"({"name": "rt", "loading": {"lateral_restraint": true}, "seed": 9})");
  const CaseSpec d = parse_case(to_json(c));
  EXPECT_EQ(to_json(c).dump(), to_json(d).dump());
}

TEST(Specimen, HexagonalPackingOfTheCube) {
  const CaseSpec c = test::spec_from(R"({"name": "cube"})");
  const Model m = build_specimen(c);
  // 13 rows of 12 and 11 discs fill 60 x 60 mm; 150 particles
  EXPECT_EQ(m.np(), 7 * 12 + 6 * 11);
  // beams: 7 x 11 + 6 x 10 horizontal, 12 x 22 inclined
  EXPECT_EQ(m.nb(), 7 * 11 + 6 * 10 + 12 * 22);
  for (int b = 0; b < m.nb(); ++b) {
    EXPECT_LT(m.b_i[b], m.b_j[b]);
    EXPECT_NEAR(m.beam_length(b), 0.005, 1e-12);
  }
  EXPECT_NEAR(m.right - m.left, 0.06, 1e-12);
  EXPECT_LE(m.top - m.bottom, 0.06);
  int interior = 0;
  for (int p = 0; p < m.np(); ++p) interior += (m.adj_start[p + 1] - m.adj_start[p]) == 6;
  // six beams: rows 1..11 minus each row's end discs; 5 rows of 12 keep 10, 6 rows of 11 keep 9
  EXPECT_EQ(interior, 5 * 10 + 6 * 9);
}

TEST(Specimen, VoidsAreSeededEmptyAndInside) {
  const CaseSpec c = test::spec_from(R"({"name": "v", "seed": 4, "specimen": {"height": 0.15},
                                         "defects": {"voids": {"count": 5, "radius": 0.006}}})");
  const Model a = build_specimen(c), b = build_specimen(c);
  ASSERT_EQ(a.voids_placed, 5);
  EXPECT_EQ(a.void_x, b.void_x);  // same seed, same voids
  EXPECT_EQ(a.np(), b.np());
  const Model full = build_specimen(test::spec_from(R"({"name": "v", "specimen": {"height": 0.15}})"));
  EXPECT_LT(a.np(), full.np());
  for (int v = 0; v < 5; ++v) {
    EXPECT_GE(a.void_x[v] - 0.006, 0.0);
    EXPECT_LE(a.void_x[v] + 0.006, 0.06);
    for (int p = 0; p < a.np(); ++p) EXPECT_GE(std::hypot(a.p_x0[p] - a.void_x[v], a.p_y0[p] - a.void_y[v]), 0.006);
  }
  CaseSpec other = c;
  other.seed = 5;
  EXPECT_NE(build_specimen(other).void_x, a.void_x);
}

}  // namespace
}  // namespace bp2d
