// SPDX-License-Identifier: MIT
// Tests for engine/run/static_solver.cpp: the Timoshenko cantilever and the lattice moduli, both
// against closed forms; and of engine/run/static_run.cpp: the stress it writes for each removal and
// the interior and apparent moduli between platens.
#include "engine/run/static_solver.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/run/run.h"
#include "engine/setup/specimen.h"
#include "engine/run/static_run.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

// Tip deflection of a chain of n beams clamped at particle 0 under a tip load P normal to it:
// the element is exact for an end load, so the lattice equals PL^3/(3EI) + 1.2 PL/(GA).
TEST(StaticSolver, TimoshenkoCantileverIsExact) {
  Material mat;
  const double l = 0.005, P = 100.0;
  for (double angle : {0.0, 0.5236, -2.0}) {
    for (int n : {2, 5, 12}) {
      const Model m = test::chain(n, l, angle, mat);
      StaticProblem p = empty_problem(m);
      for (int d = 0; d < 3; ++d) p.prescribed[d] = 0;  // clamp particle 0
      const int tip = n - 1;
      p.load[3 * tip] = -P * std::sin(angle);
      p.load[3 * tip + 1] = P * std::cos(angle);
      const StaticSolution s = solve_static(m, p);
      ASSERT_TRUE(s.ok);
      const double L = (n - 1) * l, h = 0.618 * l, A = m.thickness * h, I = m.thickness * h * h * h / 12;
      const double expected = P * L * L * L / (3 * mat.E * I) + 1.2 * P * L / (mat.G * A);
      const double w = -s.u[3 * tip] * std::sin(angle) + s.u[3 * tip + 1] * std::cos(angle);
      EXPECT_NEAR(w, expected, 1e-6 * expected) << "n=" << n << " angle=" << angle;
      // tip rotation PL^2/(2EI) (shear adds none)
      EXPECT_NEAR(s.u[3 * tip + 2], P * L * L / (2 * mat.E * I), 1e-6 * P * L * L / (2 * mat.E * I));
      // reaction at the clamp balances the load
      EXPECT_NEAR(s.reaction[1], -P * std::cos(angle), 1e-9 * P);
    }
  }
}

struct Moduli {
  double E, nu;
};

// Uniaxial compression between frictionless platens: bottom row held in y (one particle in x
// too), top row moved down by 1e-5 of the height, everything else free.
Moduli lattice_moduli(int particles_across) {
  CaseSpec c;
  const double d = 0.005;
  c.specimen.width = particles_across * d;
  c.specimen.height = particles_across * d;
  const Model m = build_specimen(c);
  StaticProblem p = empty_problem(m);
  const double H = m.top - m.bottom, delta = 1e-5 * H;
  double xmin = INFINITY, xmax = -INFINITY;
  int pin = -1;
  for (int q = 0; q < m.np(); ++q) {
    xmin = std::min(xmin, m.p_x0[q]);
    xmax = std::max(xmax, m.p_x0[q]);
    if (std::abs(m.p_y0[q] - m.p_radius[q] - m.bottom) < 1e-9) {
      p.prescribed[3 * q + 1] = 0;
      if (pin < 0) pin = q, p.prescribed[3 * q] = 0;
    }
    if (std::abs(m.p_y0[q] + m.p_radius[q] - m.top) < 1e-9) p.prescribed[3 * q + 1] = -delta;
  }
  const StaticSolution s = solve_static(m, p);
  EXPECT_TRUE(s.ok);
  double F = 0;
  for (int q = 0; q < m.np(); ++q)
    if (p.prescribed[3 * q + 1] < 0) F -= s.reaction[3 * q + 1];
  // lateral strain from the mean x displacement of the outermost columns at every row
  double left = 0, right = 0;
  int nl = 0, nr = 0;
  for (int q = 0; q < m.np(); ++q) {
    if (std::abs(m.p_x0[q] - xmin) < 1e-9) left += s.u[3 * q], ++nl;
    if (std::abs(m.p_x0[q] - xmax) < 1e-9) right += s.u[3 * q], ++nr;
  }
  // the load spreads over the rows' pitch: the lattice's width is particles x spacing
  const double width = particles_across * d;
  const double ex = (right / nr - left / nl) / (xmax - xmin);
  const double ey = -delta / (H - d);  // centre-to-centre height of the lattice
  return {F / (width * m.thickness) / (-ey), -ex / ey};
}

TEST(StaticSolver, LatticeModuliApproachTheHomogenisation) {
  Material mat;
  CaseSpec c;
  Model one = test::chain(2, 0.005, 0, mat);
  const double kn = one.beam_alpha(0);
  const double kt = 12 * one.beam_s(0) / ((1 + one.beam_beta(0)) * 0.005 * 0.005);
  const double E = 2 * std::sqrt(3.0) * kn * (kn + kt) / ((3 * kn + kt) * one.thickness);
  const double nu = (kn - kt) / (3 * kn + kt);
  EXPECT_NEAR(E / 1e9, 22.4, 0.05);  // the figures for Table 1
  EXPECT_NEAR(nu, 0.253, 0.001);
  double last_err_E = INFINITY, last_err_nu = INFINITY;
  for (int n : {8, 16, 32, 64}) {
    const Moduli mod = lattice_moduli(n);
    const double eE = std::abs(mod.E - E) / E, enu = std::abs(mod.nu - nu) / nu;
    std::printf("  %3d particles across: E = %.3f GPa (error %.2f%%), nu = %.4f (error %.2f%%)\n", n, mod.E / 1e9,
                100 * eE, mod.nu, 100 * enu);
    EXPECT_LT(eE, last_err_E) << n;  // edge particles have fewer beams: the error shrinks with size
    last_err_E = eE;
    last_err_nu = std::min(last_err_nu, enu);
    if (n == 64) {
      EXPECT_LT(eE, 0.02);
      EXPECT_LT(enu, 0.05);
    }
  }
}

// The hexagonal lattice's closed-form plane modulus for Table 1 (22.4 GPa): Eq. 1-6's axial and
// shear stiffness of one beam, homogenised (the test above checks the lattice approaches it).
double closed_form_modulus() {
  Material mat;
  Model one = test::chain(2, 0.005, 0, mat);
  const double kn = one.beam_alpha(0);
  const double kt = 12 * one.beam_s(0) / ((1 + one.beam_beta(0)) * 0.005 * 0.005);
  return 2 * std::sqrt(3.0) * kn * (kn + kt) / ((3 * kn + kt) * one.thickness);
}

// a run of the static solver on cases/cube.json with `sets` applied to it
nlohmann::json static_cube_run(const test::TempDir& tmp, const std::string& name, const nlohmann::json& sets) {
  nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/cube.json");
  j.merge_patch(sets);
  j["solver"]["type"] = "static";
  j["output"]["frames"] = 0;
  j["output"]["snapshots"] = 0;
  RunOptions o;
  o.quiet = true;
  o.out_dir = tmp.str(name);
  const RunResult r = run_case(parse_case(j), o);
  EXPECT_EQ(r.status, "completed");
  return nlohmann::json::parse(test::read_file(tmp.str(name + "/summary.json")));
}

// The static solver finds each removal's displacement from a probe solve (Eq. 7 is linear in the
// displacement); cracks.csv's sigma_Pa is the Eq. 7 stress at the removal's displacement. A
// removal that needed more load (its displacement past the last one's) breaks its beam exactly at
// its strength: sigma_Pa / strength_Pa = 1 to round-off (measured 2.2e-16 on the cube: at the
// 1e-9 m probe the co-rotational kernel's geometric terms, of the order of the probe over a beam
// length, 2e-7, times the stress, scale with it too, and the file keeps 17 digits), so the bound
// is 1e-9, not a few %: the error it guards against was a factor of 1e5 (issue 25: the file said
// 289.5 Pa for a 3.06e7 Pa beam), but any scaling slip shows at 1e-9. A removal within an
// avalanche (the weakened lattice failing at the same displacement) is at or past its strength.
TEST(StaticRun, CracksHoldEachBeamsStressAtItsRemoval) {
  test::TempDir tmp("static_sigma");
  static_cube_run(tmp, "cube", nlohmann::json::object());
  std::istringstream in(test::read_file(tmp.str("cube/cracks.csv")));
  std::string line;
  std::getline(in, line);
  ASSERT_EQ(line, "step,time_s,displacement_m,beam,i,j,x_m,y_m,type,mode,sigma_Pa,strength_Pa");
  double last = 0, worst = 0;
  int single = 0, avalanche = 0;
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string v; std::getline(ls, v, ',');) f.push_back(v);
    ASSERT_EQ(f.size(), 12u) << line;
    const double d = std::stod(f[2]), sigma = std::stod(f[10]), strength = std::stod(f[11]);
    ASSERT_GT(strength, 0) << line;
    if (d > last) {
      ++single;
      worst = std::max(worst, std::abs(sigma / strength - 1));
      EXPECT_NEAR(sigma / strength, 1.0, 1e-9) << line;
    } else {
      ++avalanche;
      EXPECT_GE(sigma / strength, 1.0 - 1e-9) << line;
    }
    last = d;
  }
  std::printf("  %d single removals (largest |sigma / strength - 1| %.2g), %d in avalanches\n", single, worst, avalanche);
  EXPECT_GE(single, 3);  // 5 on the cube (the others, 60, in avalanches)
}

// summary.json's two moduli on a 300 x 300 mm block (60 particles across, frictional platens):
// the interior one, between gauge lines a quarter of the height in from the platens, is the
// lattice's closed form within 10 % (the lattice of this size is within 2 %, the test above),
// while the apparent one, platen to platen, is lower (the platen contacts' springs in series).
TEST(StaticRun, InteriorModulusIsTheLatticesApparentIsLower) {
  test::TempDir tmp("static_moduli");
  const double E = closed_form_modulus();
  const nlohmann::json s = static_cube_run(
      tmp, "block", {{"specimen", {{"width", 0.3}, {"height", 0.3}}}, {"loading", {{"max_displacement", 1e-6}}}});
  const double apparent = s["apparent_modulus_Pa"], interior = s["interior_modulus_Pa"];
  std::printf("  300 mm block: apparent %.4g Pa, interior %.4g Pa (gauge %.4g m), closed form %.4g Pa\n", apparent, interior,
              s["interior_gauge_length_m"].get<double>(), E);
  EXPECT_EQ(apparent, s["young_modulus_Pa"].get<double>());
  EXPECT_NEAR(interior, E, 0.10 * E);
  EXPECT_LT(apparent, 0.95 * interior);  // 19.8 against 22.1 GPa
  // the gauge's inset from the platens (docs/numerics.md): the interior modulus against it, on the
  // cube and the block
  for (double width : {0.06, 0.3}) {
    nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/cube.json");
    j["specimen"]["width"] = j["specimen"]["height"] = width;
    const CaseSpec c = parse_case(j);
    const Model m = build_specimen(c);
    std::printf("  %.0f mm:", width * 1e3);
    for (double inset : {0.05, 0.1, 0.15, 0.2, 0.25, 0.3, 0.35, 0.4, 0.45})
      std::printf(" %.2f: %.2f", inset, compression_moduli(m, c, inset).interior_Pa / 1e9);
    std::printf(" GPa (apparent %.2f)\n", compression_moduli(m, c).apparent_Pa / 1e9);
  }
}

}  // namespace
}  // namespace bp2d
