// SPDX-License-Identifier: MIT
// Tests for engine/setup/mesostructure.cpp, engine/setup/strength_law.cpp and the defects of
// engine/setup/specimen.cpp: aggregates reach their area fraction, follow their grading, never overlap
// and keep their spacing, and come back byte for byte from a seed; the strength laws have the
// moments they claim; voids in mode "break" and notches break exactly their beams before the
// run, which then starts with them broken, out of cracks.csv, and the shipped cube runs as before.
// The beams' values read through the Model's accessors are those it once stored per beam.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>
#include <set>

#include <nlohmann/json.hpp>

#include "engine/run/checkpoint.h"
#include "engine/setup/mesostructure.h"
#include "engine/run/run.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "engine/core/state.h"
#include "engine/setup/strength_law.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

using json = nlohmann::json;

CaseSpec meso_case(double fraction, uint64_t seed, const std::string& grading = "") {
  json j = json::parse(R"({"name": "meso", "specimen": {"width": 0.1, "height": 0.1, "particle_diameter": 0.0025},
                           "loading": {"max_displacement": 1e-4}})");
  j["seed"] = seed;
  j["mesostructure"]["aggregates"]["area_fraction"] = fraction;
  j["mesostructure"]["aggregates"]["grading"] =
      grading.empty() ? json::parse(R"({"type": "fuller", "d_min": 0.004, "d_max": 0.016, "exponent": 0.5})")
                      : json::parse(grading);
  return parse_case(j);
}

double disc(double r) { return std::numbers::pi * r * r; }

TEST(Aggregates, ReachTheAreaFractionWithinTwoPercent) {
  for (double f : {0.2, 0.4, 0.5})
    for (uint64_t seed : {1, 2, 3}) {
      const CaseSpec c = meso_case(f, seed);
      const Aggregates a = place_aggregates(c);
      const double achieved = a.area / (0.1 * 0.1);
      EXPECT_NEAR(achieved / f, 1.0, 0.02) << "fraction " << f << " seed " << seed;
      double sum = 0;
      for (const Aggregate& g : a.list) sum += disc(g.r);
      EXPECT_NEAR(sum, a.area, 1e-12);
      // the model keeps them, and its particles inside are the reinforcing ones
      const Model m = build_specimen(c);
      EXPECT_EQ(m.agg_r.size(), a.list.size());
      EXPECT_DOUBLE_EQ(m.aggregate_area_fraction, achieved);
      int reinforcing = 0;
      for (int p = 0; p < m.np(); ++p) {
        bool inside = false;
        for (const Aggregate& g : a.list) inside |= std::hypot(m.p_x0[p] - g.x, m.p_y0[p] - g.y) < g.r;
        EXPECT_EQ(m.p_type[p] == ParticleType::reinforcing, inside) << p;
        reinforcing += inside;
      }
      // the lattice samples the aggregates: the reinforcing share of the particles is near their area's
      EXPECT_NEAR(double(reinforcing) / m.np(), achieved, 0.05);
    }
}

TEST(Aggregates, FollowTheGradingPerFraction) {
  const std::string sieve =
      R"({"type": "sieve", "fractions": [{"d_min": 0.004, "d_max": 0.008, "fraction": 0.3},
                                          {"d_min": 0.008, "d_max": 0.012, "fraction": 0.3},
                                          {"d_min": 0.012, "d_max": 0.016, "fraction": 0.4}]})";
  for (const std::string& g : {std::string(), sieve})
    for (uint64_t seed : {1, 5, 9}) {
      const CaseSpec c = meso_case(0.4, seed, g);
      const std::vector<GradingFraction> fr = grading_fractions(c.mesostructure.aggregates);
      double total = 0;
      for (const GradingFraction& f : fr) total += f.fraction;
      EXPECT_NEAR(total, 1.0, 1e-12);
      const Aggregates a = place_aggregates(c);
      ASSERT_EQ(a.fraction_area.size(), fr.size());
      for (const Aggregate& x : a.list) {  // every diameter inside its fraction
        EXPECT_GE(2 * x.r, fr[x.fraction].d_min * (1 - 1e-12));
        EXPECT_LE(2 * x.r, fr[x.fraction].d_max * (1 + 1e-12));
      }
      // largest first, each fraction's shortfall carried to the next: the cumulative area misses
      // its cumulative share by at most half an aggregate of the fraction reached
      double want = 0, got = 0;
      for (size_t k = 0; k < fr.size(); ++k) {
        want += fr[k].fraction * a.target_area;
        got += a.fraction_area[k];
        EXPECT_LE(std::abs(got - want), 0.5 * disc(0.5 * fr[k].d_max) + 1e-15) << "fraction " << k << " " << g;
        // and each fraction holds its share to within the largest aggregates of it and the one before
        const double slack = 0.5 * disc(0.5 * fr[k].d_max) + (k ? 0.5 * disc(0.5 * fr[k - 1].d_max) : 0.0);
        EXPECT_NEAR(a.fraction_area[k], fr[k].fraction * a.target_area, slack + 1e-15) << k;
      }
    }
  // Fuller: P(d) = (d/d_max)^0.5 renormalised over [4, 16] mm, 4 geometric fractions, largest first
  const std::vector<GradingFraction> fr = grading_fractions(meso_case(0.4, 1).mesostructure.aggregates);
  ASSERT_EQ(fr.size(), 4u);
  auto P = [](double d) { return (std::sqrt(d) - std::sqrt(0.004)) / (std::sqrt(0.016) - std::sqrt(0.004)); };
  EXPECT_NEAR(fr[0].d_max, 0.016, 1e-15);
  EXPECT_NEAR(fr[0].d_min, 0.004 * std::pow(4.0, 0.75), 1e-15);
  EXPECT_NEAR(fr[0].fraction, 1 - P(fr[0].d_min), 1e-12);
  EXPECT_NEAR(fr[3].fraction, P(fr[3].d_max), 1e-12);
}

TEST(Aggregates, NeverOverlapAndKeepTheirSpacing) {
  for (double s : {0.0, 0.001, 0.002})
    for (uint64_t seed : {1, 2, 3, 4}) {
      CaseSpec c = meso_case(0.4, seed);
      c.mesostructure.aggregates.min_spacing = s;
      const Aggregates a = place_aggregates(c);
      ASSERT_GT(a.list.size(), 20u);
      for (size_t i = 0; i < a.list.size(); ++i) {
        const Aggregate& g = a.list[i];
        EXPECT_GE(g.x - g.r, 0.0);
        EXPECT_LE(g.x + g.r, 0.1);
        EXPECT_GE(g.y - g.r, 0.0);
        EXPECT_LE(g.y + g.r, 0.1);
        if (i > 0) {
          EXPECT_LE(g.r, a.list[i - 1].r);  // placed largest first
        }
        for (size_t j = 0; j < i; ++j)
          EXPECT_GE(std::hypot(g.x - a.list[j].x, g.y - a.list[j].y), g.r + a.list[j].r + s) << i << " " << j;
      }
    }
}

template <class T>
bool same_bytes(const std::vector<T>& a, const std::vector<T>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0;
}

// A scattered meso case (Gaussian strengths and stiffnesses, Weibull aggregates, voids, bond
// defects), on both lattices: the section from the chord and from the radii.
json scattered_meso(bool random) {
  json j = json::parse(R"({"name": "m", "seed": 4, "specimen": {"width": 0.06, "height": 0.06, "particle_diameter": 0.0025},
    "materials": {"matrix": {"strength_law": "gaussian", "strength_cv": 0.2, "stiffness_cv": 0.1},
                  "reinforcing": {"strength_law": "weibull", "weibull_modulus": 5}},
    "mesostructure": {"aggregates": {"area_fraction": 0.4}},
    "defects": {"prebroken_bond_fraction": 0.1, "voids": {"count": 3, "radius_min": 0.002, "radius_max": 0.004, "mode": "break"}}})");
  if (random) {
    j["specimen"]["packing"] = "random";
    j["specimen"]["diameter_spread"] = 0.3;
    j["solver"]["dt_fraction"] = 0.9;
  }
  return j;
}

TEST(Aggregates, BeamValuesAreThoseOnceStoredPerBeam) {
  // model_hash runs over every beam's rest vector, section and Eq. 7 values in the layout of the
  // per-beam arrays; these are the hashes the build that stored them (9eb2a5d) wrote into its
  // checkpoints of these two cases
  const std::pair<bool, uint64_t> golden[] = {{false, 0x8cb76500b96393f7ull}, {true, 0xc300c04d61edbd10ull}};
  for (auto [random, hash] : golden) {
    const CaseSpec c = parse_case(scattered_meso(random));
    const Model m = build_specimen(c);
    EXPECT_EQ(model_hash(m), hash) << (random ? "random" : "hexagonal");
    // one Eq. 7 record per material, a strength factor per beam
    EXPECT_LE(m.strengths.size(), 3u);
    ASSERT_EQ(m.b_strength_factor.size(), static_cast<size_t>(m.nb()));
    std::set<double> factors(m.b_strength_factor.begin(), m.b_strength_factor.end());
    EXPECT_GT(factors.size(), static_cast<size_t>(m.nb() / 2));
    for (int b = 0; b < m.nb(); ++b) {
      const Material& mat = c.materials[static_cast<int>(m.b_type[b])];
      const double f = m.b_strength_factor[b];
      EXPECT_TRUE(m.beam_eta(b) == mat.eta && m.beam_xi(b) == mat.xi) << b;
      EXPECT_TRUE(m.beam_tensile(b) == mat.tensile_strength * f && m.beam_compressive(b) == mat.compressive_strength * f) << b;
      const double h = random ? 0.618 * (m.p_radius[m.b_i[b]] + m.p_radius[m.b_j[b]]) : 0.618 * m.beam_length(b);
      EXPECT_TRUE(m.beam_area(b) == m.thickness * h && m.beam_modulus(b) == m.thickness * h * h / 6.0) << b;
      EXPECT_EQ(m.beam_length(b), std::hypot(m.beam_dx0(b), m.beam_dy0(b))) << b;
    }
    // the adjacency's other end, from the beam's two ends
    for (int p = 0; p < m.np(); ++p)
      for (int k = m.adj_start[p]; k < m.adj_start[p + 1]; ++k) {
        const int b = m.adj_beam[k], q = m.other_end(k, p);
        EXPECT_TRUE((m.b_i[b] == p && m.b_j[b] == q) || (m.b_j[b] == p && m.b_i[b] == q)) << p;
      }
  }
}

TEST(Aggregates, SameSeedSameMesostructureByteForByte) {
  json j = json::parse(R"({"name": "m", "seed": 4, "specimen": {"width": 0.06, "height": 0.06, "particle_diameter": 0.0025},
    "materials": {"matrix": {"strength_law": "gaussian", "strength_cv": 0.2, "stiffness_cv": 0.1},
                  "reinforcing": {"strength_law": "weibull", "weibull_modulus": 5}},
    "mesostructure": {"aggregates": {"area_fraction": 0.4}},
    "defects": {"prebroken_bond_fraction": 0.1, "voids": {"count": 3, "radius_min": 0.002, "radius_max": 0.004, "mode": "break"}}})");
  const Model a = build_specimen(parse_case(j)), b = build_specimen(parse_case(j));
  EXPECT_TRUE(same_bytes(a.agg_x, b.agg_x) && same_bytes(a.agg_y, b.agg_y) && same_bytes(a.agg_r, b.agg_r));
  EXPECT_TRUE(same_bytes(a.p_type, b.p_type) && same_bytes(a.b_type, b.b_type));
  EXPECT_TRUE(same_bytes(a.b_strength_factor, b.b_strength_factor) && same_bytes(a.sections, b.sections) &&
              same_bytes(a.b_section, b.b_section));
  EXPECT_TRUE(same_bytes(a.b_prebroken, b.b_prebroken) && same_bytes(a.void_r, b.void_r));
  j["seed"] = 5;
  const Model c = build_specimen(parse_case(j));
  EXPECT_FALSE(same_bytes(a.agg_x, c.agg_x));
  EXPECT_FALSE(same_bytes(a.p_type, c.p_type));
  EXPECT_FALSE(same_bytes(a.b_strength_factor, c.b_strength_factor));
  // aggregates draw from their own stream: the voids of a seed stay where they were without them
  j["seed"] = 4;
  j["mesostructure"]["aggregates"]["area_fraction"] = 0;
  const Model d = build_specimen(parse_case(j));
  EXPECT_TRUE(same_bytes(a.void_x, d.void_x));
}

TEST(Aggregates, AnUnreachableFractionIsRefusedNamingTheKey) {
  CaseSpec c = meso_case(0.7, 1);
  c.mesostructure.aggregates.min_spacing = 0.003;
  c.mesostructure.aggregates.max_tries = 2000;
  try {
    place_aggregates(c);
    FAIL() << "placed 70 % with 3 mm spacing";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("mesostructure.aggregates.area_fraction"), std::string::npos) << e.what();
  }
  EXPECT_THROW(test::spec_from(R"({"mesostructure": {"aggregates": {"area_fraction": 0.4, "grading": {"d_max": 0.1}}}})"), CaseError);
  EXPECT_THROW(test::spec_from(R"({"mesostructure": {"aggregates": {"area_fraction": 0.4, "grading": {"d_min": 1e-6}}}})"), CaseError);
  EXPECT_THROW(test::spec_from(R"({"mesostructure": {"aggregates": {"grading": {"type": "sieve"}}}})"), CaseError);
}

TEST(StrengthLaw, WeibullFitReturnsItsModulus) {
  Material m;
  m.strength_law = StrengthLaw::weibull;
  for (double k : {3.0, 6.0, 12.0}) {
    m.weibull_modulus = k;
    Rng rng(42);
    std::vector<double> x(100000);
    for (double& v : x) v = strength_factor(m, rng);
    // maximum likelihood: 1/k = sum x^k ln x / sum x^k - mean ln x, by Newton on k
    double mean_log = 0;
    for (double v : x) mean_log += std::log(v) / x.size();
    double est = 1;
    for (int it = 0; it < 100; ++it) {
      double s0 = 0, s1 = 0, s2 = 0;
      for (double v : x) {
        const double p = std::pow(v, est), l = std::log(v);
        s0 += p, s1 += p * l, s2 += p * l * l;
      }
      const double g = s1 / s0 - 1 / est - mean_log;
      const double dg = s2 / s0 - (s1 / s0) * (s1 / s0) + 1 / (est * est);
      est -= g / dg;
    }
    EXPECT_NEAR(est / k, 1.0, 0.03) << k;
    // the strength is the scale: 63.2 % of the beams are weaker than it
    const double below = std::count_if(x.begin(), x.end(), [](double v) { return v < 1.0; }) / double(x.size());
    EXPECT_NEAR(below, 1 - std::exp(-1.0), 0.005);
  }
}

TEST(StrengthLaw, GaussianHasItsCoefficientOfVariation) {
  Material m;
  m.strength_law = StrengthLaw::gaussian;
  for (double cv : {0.05, 0.1, 0.2}) {
    m.strength_cv = cv;
    Rng rng(7);
    double s = 0, s2 = 0, lowest = INFINITY;
    const int n = 100000;
    for (int k = 0; k < n; ++k) {
      const double v = strength_factor(m, rng);
      s += v, s2 += v * v, lowest = std::min(lowest, v);
    }
    const double mean = s / n, sd = std::sqrt(s2 / n - mean * mean);
    EXPECT_NEAR(mean, 1.0, 0.005);
    EXPECT_NEAR(sd / mean / cv, 1.0, 0.02) << cv;
    EXPECT_GE(lowest, kGaussianFloor);
  }
  // stiffness scatter the same way; none drawn without it
  Material e;
  Rng a(3), b(3);
  EXPECT_EQ(stiffness_factor(e, a), 1.0);
  EXPECT_EQ(a.next(), b.next());
}

TEST(StrengthLaw, UniformIsTodaysScatterDrawForDraw) {
  Material m;
  m.strength_scatter = 0.05;
  Rng a(0x5eedbea3ull), b(0x5eedbea3ull);
  for (int k = 0; k < 1000; ++k) EXPECT_EQ(strength_factor(m, a), 1.0 + 0.05 * b.uniform(-1.0, 1.0));
  m.strength_scatter = 0;
  EXPECT_EQ(strength_factor(m, a), 1.0);
  EXPECT_EQ(a.next(), b.next());  // no draw without scatter
}

TEST(StrengthLaw, CaseRefusesParametersOfAnotherLaw) {
  EXPECT_THROW(test::spec_from(R"({"materials": {"matrix": {"strength_law": "weibull", "strength_cv": 0.1}}})"), CaseError);
  EXPECT_THROW(test::spec_from(R"({"materials": {"matrix": {"strength_law": "weibull"}}})"), CaseError);
  EXPECT_THROW(test::spec_from(R"({"materials": {"bond": {"strength_law": "gaussian", "strength_scatter": 0.1}}})"), CaseError);
  // a law in "reinforcing" with the scatter "matrix" set is fine: the scatter is the matrix's
  const CaseSpec c = test::spec_from(
      R"({"materials": {"matrix": {"strength_scatter": 0.05}, "reinforcing": {"strength_law": "weibull", "weibull_modulus": 8}}})");
  EXPECT_EQ(c.materials[1].strength_law, StrengthLaw::weibull);
  EXPECT_EQ(c.materials[2].strength_law, StrengthLaw::uniform);
  const CaseSpec d = parse_case(to_json(c));
  EXPECT_EQ(to_json(c).dump(), to_json(d).dump());
}

CaseSpec voided(const std::string& mode) {
  return test::spec_from(R"({"name": "v", "seed": 7, "specimen": {"height": 0.15},
                             "defects": {"voids": {"count": 6, "radius": 0.005, "mode": ")" + mode + R"("}}})");
}

TEST(Defects, VoidsInModeBreakBreakTheirBeamsAndRemoveNoParticle) {
  const Model removed = build_specimen(voided("remove"));
  const Model broken = build_specimen(voided("break"));
  const Model intact = build_specimen(test::spec_from(R"({"name": "v", "seed": 7, "specimen": {"height": 0.15}})"));
  ASSERT_LT(removed.np(), intact.np());
  EXPECT_EQ(broken.np(), intact.np());  // no particle removed
  EXPECT_EQ(broken.nb(), intact.nb());
  EXPECT_EQ(broken.void_x, removed.void_x);
  int pre = 0;
  for (int b = 0; b < broken.nb(); ++b) pre += broken.b_prebroken[b] == Prebroken::voids;
  EXPECT_GT(pre, 0);
  // exactly the beams "remove" drops: those with an end inside a void
  EXPECT_EQ(broken.nb() - pre, removed.nb());
  State s;
  s.reset(broken);
  EXPECT_EQ(s.prebroken_beams, pre);
  EXPECT_EQ(s.broken_beams, 0);
  int loose = 0;
  for (int p = 0; p < broken.np(); ++p) loose += s.intact_beams[p] == 0;
  EXPECT_EQ(loose, intact.np() - removed.np());  // the particles inside hang by no beam
  for (int b = 0; b < broken.nb(); ++b)
    EXPECT_EQ(s.beam_status[b] == BeamStatus::prebroken, broken.b_prebroken[b] != Prebroken::no);
  // a range of sizes, placed largest first, each within its range
  const CaseSpec sized = test::spec_from(R"({"name": "v", "seed": 3, "specimen": {"height": 0.15},
      "defects": {"voids": {"count": 8, "radius_min": 0.003, "radius_max": 0.007}}})");
  const Model m = build_specimen(sized);
  ASSERT_EQ(m.void_r.size(), 8u);
  for (size_t v = 0; v < 8; ++v) {
    EXPECT_GE(m.void_r[v], 0.003);
    EXPECT_LE(m.void_r[v], 0.007);
    if (v) {
      EXPECT_LE(m.void_r[v], m.void_r[v - 1]);
    }
    for (size_t w = 0; w < v; ++w)
      EXPECT_GE(std::hypot(m.void_x[v] - m.void_x[w], m.void_y[v] - m.void_y[w]), m.void_r[v] + m.void_r[w] + 0.005);
  }
  EXPECT_THROW(test::spec_from(R"({"defects": {"voids": {"count": 1, "radius": 0.004, "radius_min": 0.003, "radius_max": 0.005}}})"), CaseError);
  EXPECT_THROW(test::spec_from(R"({"solver": {"type": "static"}, "defects": {"voids": {"count": 1, "mode": "break"}}})"), CaseError);
}

TEST(Defects, ANotchBreaksExactlyTheBeamsCrossingIt) {
  // rows of the cube are at y = 2.5 + k 4.33 mm: y = 30 mm lies between rows 6 (28.5) and 7 (32.8)
  const CaseSpec c = test::spec_from(
      R"({"name": "n", "defects": {"notches": [{"x0": 0.012, "y0": 0.03, "x1": 0.041, "y1": 0.03}]}})");
  const Model m = build_specimen(c);
  int expected = 0, got = 0;
  for (int b = 0; b < m.nb(); ++b) {
    const int i = m.b_i[b], j = m.b_j[b];
    const double yi = m.p_y0[i], yj = m.p_y0[j];
    bool crosses = false;
    if ((yi - 0.03) * (yj - 0.03) < 0) {
      const double x = m.p_x0[i] + (0.03 - yi) / (yj - yi) * (m.p_x0[j] - m.p_x0[i]);
      crosses = x >= 0.012 && x <= 0.041;
    }
    expected += crosses;
    got += m.b_prebroken[b] == Prebroken::notch;
    EXPECT_EQ(m.b_prebroken[b] == Prebroken::notch, crosses) << b;
  }
  // inclined beams between the two rows under a 29 mm cut: about 2 per 5 mm
  EXPECT_GE(expected, 10);
  EXPECT_EQ(got, expected);
  // an inclined notch: the same as the direct test on every beam
  const CaseSpec d = test::spec_from(
      R"({"name": "n", "defects": {"notches": [{"x0": -0.01, "y0": 0.0, "x1": 0.07, "y1": 0.06}]}})");
  const Model n = build_specimen(d);
  int any = 0;
  for (int b = 0; b < n.nb(); ++b) {
    EXPECT_EQ(n.b_prebroken[b] == Prebroken::notch, beam_crosses(n, b, d.defects.notches[0])) << b;
    any += n.b_prebroken[b] != Prebroken::no;
  }
  EXPECT_GT(any, 20);
}

TEST(Defects, AFractionOfTheBondBeamsStartsBroken) {
  json j = json::parse(R"({"name": "b", "specimen": {"particle_diameter": 0.0025},
                           "mesostructure": {"aggregates": {"area_fraction": 0.4}}, "defects": {"prebroken_bond_fraction": 0.25}})");
  const Model m = build_specimen(parse_case(j));
  int bond = 0, pre = 0, other = 0;
  for (int b = 0; b < m.nb(); ++b) {
    bond += m.b_type[b] == BeamType::bond;
    pre += m.b_prebroken[b] == Prebroken::bond;
    other += m.b_prebroken[b] == Prebroken::bond && m.b_type[b] != BeamType::bond;
  }
  ASSERT_GT(bond, 100);
  EXPECT_EQ(pre, static_cast<int>(std::llround(0.25 * bond)));
  EXPECT_EQ(other, 0);
}

// A run with pre-broken beams: they start broken (status 3 in the snapshots), are neither in
// cracks.csv nor in broken_beams, and the lazy Box2D bodies give the very bytes of eager ones.
TEST(Defects, PrebrokenBeamsStartTheRunBrokenAndContactCapable) {
  test::TempDir tmp("meso_run");
  const std::string text = R"({"name": "pb", "seed": 2, "specimen": {"height": 0.08},
      "materials": {"matrix": {"strength_scatter": 0.05}},
      "defects": {"voids": {"count": 2, "radius": 0.006, "mode": "break"},
                  "notches": [{"x0": 0.01, "y0": 0.04, "x1": 0.03, "y1": 0.055}]},
      "loading": {"max_displacement": 3e-4}, "solver": {"dt": 0.9e-6}, "output": {"snapshots": 2}})";
  const CaseSpec c = test::spec_from(text);
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.str("lazy");
  const RunResult r = run_case(c, o);
  ASSERT_EQ(r.status, "completed");
  o.out_dir = tmp.str("eager");
  o.lazy_bodies = false;
  ASSERT_EQ(run_case(c, o).status, "completed");
  for (const char* f : {"curve.csv", "cracks.csv", "snapshots/snap_0000.bin", "snapshots/snap_0002.bin"})
    EXPECT_EQ(test::read_file(tmp.str(std::string("lazy/") + f)), test::read_file(tmp.str(std::string("eager/") + f))) << f;
  const json s = json::parse(test::read_file(tmp.str("lazy/summary.json")));
  const int pre = s["prebroken_beams"].get<int>();
  EXPECT_GT(pre, 20);
  EXPECT_EQ(pre, s["prebroken_by_source"]["voids"].get<int>() + s["prebroken_by_source"]["notches"].get<int>());
  EXPECT_GT(s["prebroken_by_source"]["notches"].get<int>(), 0);
  const std::string cracks = test::read_file(tmp.str("lazy/cracks.csv"));
  EXPECT_EQ(static_cast<int>(std::count(cracks.begin(), cracks.end(), '\n')) - 1, s["broken_beams"].get<int>());
  EXPECT_EQ(s["broken_beams"].get<int>(), s["broken_by_type"]["matrix"].get<int>());
  // the first snapshot (step 0) holds the pre-broken beams as 3, nothing else broken
  const std::string snap = test::read_file(tmp.str("lazy/snapshots/snap_0000.bin"));
  const int nb = s["beams"].get<int>();
  ASSERT_GE(snap.size(), static_cast<size_t>(nb));
  const std::string status = snap.substr(snap.size() - nb);
  EXPECT_EQ(std::count(status.begin(), status.end(), '\3'), pre);
  EXPECT_EQ(std::count(status.begin(), status.end(), '\0'), nb - pre);
  // the particles of pre-broken beams are bodies from step 0: the pairs across a void or notch touch
  Simulation sim(build_specimen(c), c, {});
  EXPECT_GT(sim.contact_stats().bodies, 0);
  for (int k = 0; k < 200; ++k) sim.step();
  EXPECT_FALSE(sim.contact_stats().missed);
}

// The shipped cube, run by this build, gives main's curve.csv byte for byte (FNV-1a 64 of the
// file written by the build of main before the meso-structure, 270631 bytes).
TEST(Mesostructure, ShippedCubeCurveUnchanged) {
  test::TempDir tmp("meso_cube");
  CaseSpec c = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/cube.json"));
  c.output.frames = 0;
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.str("cube");
  ASSERT_EQ(run_case(c, o).status, "completed");
  const std::string curve = test::read_file(tmp.str("cube/curve.csv"));
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char ch : curve) h = (h ^ ch) * 0x100000001b3ull;
  EXPECT_EQ(curve.size(), 270631u);
  EXPECT_EQ(h, 0x7cd240ec9ed67967ull);
}

}  // namespace
}  // namespace bp2d
