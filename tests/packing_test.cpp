// SPDX-License-Identifier: MIT
// Tests for engine/setup/packing.cpp and the irregular lattice built on it: the packing holds no
// overlap and its sizes, the triangulation bonds every touching pair, the same seed gives the
// same lattice, its modulus approaches the closed form as it grows, its critical-step bound is
// safe against the exact limit, and a random specimen runs past its peak from the command line.
#include "engine/setup/packing.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <set>

#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "engine/step/stability.h"
#include "engine/run/static_solver.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

CaseSpec random_case(double across, double spread, uint64_t seed = 1) {
  CaseSpec c;
  c.seed = seed;
  c.specimen.width = c.specimen.height = across * c.specimen.particle_diameter;
  c.specimen.packing = PackingType::random;
  c.specimen.diameter_spread = spread;
  return c;
}

TEST(Packing, NoOverlapInsideTheWallsSizesInRange) {
  for (double spread : {0.0, 0.3, 0.6}) {
    RandomPackingSpec s;
    s.width = 0.1, s.height = 0.07, s.mean_diameter = 0.005, s.spread = spread, s.seed = 7;
    const DiscPacking p = random_packing(s);
    const int n = static_cast<int>(p.x.size());
    ASSERT_GT(n, 200);
    int on_top = 0, on_bottom = 0;
    for (int i = 0; i < n; ++i) {
      // the shrink may only make a disc smaller than drawn
      EXPECT_LE(2 * p.r[i], s.mean_diameter * (1 + spread) * (1 + 1e-12));
      EXPECT_GE(p.x[i] - p.r[i], -1e-12);
      EXPECT_LE(p.x[i] + p.r[i], s.width + 1e-12);
      EXPECT_GE(p.y[i] - p.r[i], -1e-12);
      EXPECT_LE(p.y[i] + p.r[i], s.height + 1e-12);
      on_bottom += p.y[i] == p.r[i];
      on_top += std::abs(p.y[i] + p.r[i] - s.height) < 1e-12 * s.height;
      for (int j = i + 1; j < n; ++j)
        ASSERT_GE(std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]), (p.r[i] + p.r[j]) * (1 - 1e-12)) << i << " " << j;
    }
    // the platens meet a flat face: most of the width is carried by discs on it
    EXPECT_GT(on_top, 0.5 * s.width / s.mean_diameter) << spread;
    EXPECT_GT(on_bottom, 0.5 * s.width / s.mean_diameter) << spread;
    EXPECT_NEAR(p.fraction, s.fraction, 0.02) << spread;  // the wall layers and the final shrink lose a little
    std::printf("  spread %.1f: %d discs, fraction %.4f (target %.2f), %d sweeps, residual overlap %.1e d, %d on top\n",
                spread, n, p.fraction, s.fraction, p.sweeps, p.residual_overlap, on_top);
  }
}

// Every touching pair (gap under 1e-3 of the pair's diameter) is an edge of the regular triangulation, so a beam;
// no two beams cross; interior coordination near 6.
TEST(Packing, TriangulationBondsEveryTouchingPairAndIsPlanar) {
  const Model m = build_specimen(random_case(14, 0.4, 3));
  std::set<std::pair<int, int>> beams;
  for (int b = 0; b < m.nb(); ++b) beams.emplace(m.b_i[b], m.b_j[b]);
  int touching = 0;
  for (int i = 0; i < m.np(); ++i)
    for (int j = i + 1; j < m.np(); ++j)
      if (std::hypot(m.p_x0[j] - m.p_x0[i], m.p_y0[j] - m.p_y0[i]) < (m.p_radius[i] + m.p_radius[j]) * (1 + 1e-3)) {
        ++touching;
        EXPECT_TRUE(beams.count({i, j})) << i << " " << j;
      }
  EXPECT_GT(touching, m.np() / 2);
  auto cross = [&](int a, int b) {
    const int i = m.b_i[a], j = m.b_j[a], k = m.b_i[b], l = m.b_j[b];
    if (i == k || i == l || j == k || j == l) return false;
    auto o = [&](int p, int q, int r) {
      return (m.p_x0[q] - m.p_x0[p]) * (m.p_y0[r] - m.p_y0[p]) - (m.p_y0[q] - m.p_y0[p]) * (m.p_x0[r] - m.p_x0[p]);
    };
    return o(i, j, k) * o(i, j, l) < 0 && o(k, l, i) * o(k, l, j) < 0;
  };
  for (int a = 0; a < m.nb(); ++a)
    for (int b = a + 1; b < m.nb(); ++b) ASSERT_FALSE(cross(a, b)) << a << " " << b;
  double enclosed_beams = 0;
  int enclosed = 0;
  for (int p = 0; p < m.np(); ++p)
    if (m.enclosing_beams(p) != INT32_MAX) enclosed_beams += m.enclosing_beams(p), ++enclosed;
  EXPECT_GT(enclosed, m.np() / 2);
  EXPECT_NEAR(enclosed_beams / enclosed, 6.0, 0.5);  // Euler: a triangulation's interior vertex has 6 on average
}

TEST(Packing, SameSeedSameLatticeAnotherSeedDiffers) {
  const Model a = build_specimen(random_case(10, 0.3, 5)), b = build_specimen(random_case(10, 0.3, 5));
  const Model c = build_specimen(random_case(10, 0.3, 6));
  EXPECT_EQ(a.p_x0, b.p_x0);
  EXPECT_EQ(a.p_radius, b.p_radius);
  EXPECT_EQ(a.b_i, b.b_i);
  EXPECT_EQ(a.b_j, b.b_j);
  EXPECT_EQ(a.b_strength_factor, b.b_strength_factor);
  EXPECT_NE(a.p_x0, c.p_x0);
}

// Young's modulus between frictionless platens (the static solver), bottom face held in y, top
// face moved down: [E, nu].
std::pair<double, double> moduli(const Model& m) {
  StaticProblem p = empty_problem(m);
  const double H = m.top - m.bottom, delta = 1e-5 * H, d = m.diameter();
  double y_top = 0, y_bottom = 0;
  int n_top = 0, n_bottom = 0;
  for (int q = 0; q < m.np(); ++q) {
    if (std::abs(m.p_y0[q] - m.p_radius[q] - m.bottom) < 1e-9 * H) {
      p.prescribed[3 * q + 1] = 0;
      if (n_bottom == 0) p.prescribed[3 * q] = 0;
      y_bottom += m.p_y0[q], ++n_bottom;
    }
    if (std::abs(m.p_y0[q] + m.p_radius[q] - m.top) < 1e-9 * H) p.prescribed[3 * q + 1] = -delta, y_top += m.p_y0[q], ++n_top;
  }
  const StaticSolution s = solve_static(m, p);
  EXPECT_TRUE(s.ok);
  double F = 0, left = 0, right = 0;
  int nl = 0, nr = 0;
  for (int q = 0; q < m.np(); ++q) {
    if (p.prescribed[3 * q + 1] < 0) F -= s.reaction[3 * q + 1];
    if (m.p_x0[q] - m.p_radius[q] - m.left < 0.5 * d) left += s.u[3 * q], ++nl;
    if (m.right - m.p_x0[q] - m.p_radius[q] < 0.5 * d) right += s.u[3 * q], ++nr;
  }
  const double ey = -delta / (y_top / n_top - y_bottom / n_bottom);  // centre to centre, as the beams span
  const double ex = (right / nr - left / nl) / (m.right - m.left - d);
  return {F / ((m.right - m.left) * m.thickness) / -ey, -ex / ey};
}

// The regular lattice's closed form (tests/static_solver_test.cpp) is E = (sum_b l_b^2 / A)
// kn (kn + kt) / ((3 kn + kt) d) with sum l^2 / A = 2 sqrt(3) for the hexagonal lattice. Summed
// over an irregular lattice's own beams (each its own kn, kt) it is the affine (Voigt) estimate,
// an upper bound: its nodes relax off the affine field. Tolerance: the mean over 4 seeds within
// 15 % below it at 48 across (measured 12 %: the non-affine relaxation of a triangulated
// network; 21 % at 8 across, 14 % at 16), the error shrinking with size as the softer surface
// layer weighs less; against the hexagonal lattice's own 22.4 GPa it is 18 % softer (12 % fewer
// particles per area, 0.80 against 0.907): within 20 %; nu within 6 % of the closed form's.
TEST(Packing, ModulusApproachesTheClosedFormWithSize) {
  Material mat;
  Model one = test::chain(2, 0.005, 0, mat);
  const double kn1 = one.beam_alpha(0), kt1 = 12 * one.beam_s(0) / ((1 + one.beam_beta(0)) * 0.005 * 0.005);
  const double E_hex = 2 * std::sqrt(3.0) * kn1 * (kn1 + kt1) / ((3 * kn1 + kt1) * one.thickness);
  const double nu = (kn1 - kt1) / (3 * kn1 + kt1);
  std::vector<double> errors;
  for (int across : {8, 16, 48}) {
    double sum_E = 0, sum_nu = 0, sum_affine = 0;
    const int seeds = 4;
    for (int seed = 1; seed <= seeds; ++seed) {
      const Model m = build_specimen(random_case(across, 0.2, seed));
      auto [e, n] = moduli(m);
      double affine = 0;
      for (int b = 0; b < m.nb(); ++b) {
        const double l = m.beam_length(b), kn = m.beam_alpha(b), kt = 12 * m.beam_s(b) / ((1 + m.beam_beta(b)) * l * l);
        affine += l * l * kn * (kn + kt) / (3 * kn + kt);
      }
      // over the area the beams span: centre to centre of the outermost discs
      affine /= (m.right - m.left - m.diameter()) * (m.top - m.bottom - m.diameter()) * m.thickness;
      EXPECT_LT(e, affine) << across << " " << seed;
      sum_E += e, sum_nu += n, sum_affine += affine;
    }
    const double E = sum_E / seeds, affine = sum_affine / seeds;
    const double err = (affine - E) / affine, err_hex = std::abs(E - E_hex) / E_hex;
    const double enu = std::abs(sum_nu / seeds - nu) / nu;
    std::printf("  %2d across: E = %.3f GPa; affine closed form %.3f (error %.1f%%), hexagonal %.3f (%.1f%%); "
                "nu = %.4f (%.4f, error %.1f%%)\n", across, E / 1e9, affine / 1e9, 100 * err, E_hex / 1e9,
                100 * err_hex, sum_nu / seeds, nu, 100 * enu);
    errors.push_back(err);
    if (across == 48) {
      EXPECT_LT(err, 0.15);
      EXPECT_LT(err_hex, 0.20);
      EXPECT_LT(enu, 0.06);
    }
  }
  EXPECT_LT(errors[1], errors[0]);
  EXPECT_LT(errors[2], errors[1]);
}

// The bound is at most the exact limit of the intact lattice (dense eigen-solve of M^-1/2 K
// M^-1/2) whatever the size spread, and not loose by more than the Gershgorin factor.
TEST(Packing, CriticalStepBoundIsSafe) {
  for (double spread : {0.0, 0.3, 0.6}) {
    const CaseSpec c = random_case(7, spread, 2);
    const Model m = build_specimen(c);
    const Eigen::MatrixXd K(assemble_stiffness(m));
    Eigen::VectorXd w(K.rows());
    for (int d = 0; d < K.rows(); ++d) w[d] = 1.0 / std::sqrt(d % 3 == 2 ? m.p_inertia[d / 3] : m.p_mass[d / 3]);
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(w.asDiagonal() * K * w.asDiagonal(), Eigen::EigenvaluesOnly);
    const double exact = 2.0 / std::sqrt(es.eigenvalues().maxCoeff());
    const StabilityEstimate e = estimate_critical_step(m, contact_setup(c).particle);
    std::printf("  spread %.1f: %d particles, beams bound %.4g s, exact %.4g s (ratio %.3f), with contacts %.4g s\n", spread,
                m.np(), e.dt_beams, exact, e.dt_beams / exact, e.dt_crit);
    EXPECT_LE(e.dt_beams, exact);
    EXPECT_LE(e.dt_crit, e.dt_beams);
    EXPECT_GT(e.dt_beams, 0.5 * exact);
  }
}

// Undamped, from a random kick, at 0.95 of the reported limit: bounded (the contacts' share of
// the bound holds too once beams break: failure is on and the specimen is crushed).
TEST(Packing, RunsAtTheReportedLimitStayBounded) {
  CaseSpec c = random_case(8, 0.4, 4);
  const Model m = build_specimen(c);
  c.solver.dt = 0.95 * estimate_critical_step(m, contact_setup(c).particle).dt_crit;
  c.solver.damping_kind = DampingKind::none;
  c.loading.velocity = 0;
  SimulationOptions o;
  o.platens = false;
  Simulation sim(m, c, o);
  for (int p = 0; p < m.np(); ++p) sim.state().vx[p] = (p % 7 - 3) * 1e-3;
  const double e0 = sim.state().kinetic_energy(m);
  double worst = 0;
  for (int k = 0; k < 4000; ++k) {
    sim.step();
    worst = std::max(worst, sim.state().kinetic_energy(m) / e0);
  }
  EXPECT_LT(worst, 2.0);  // energy is conserved to the scheme's error, never grows
}

// From the command line: a polydisperse cube runs past its peak, breaks beams, records its
// lattice, and gives the same bytes twice.
TEST(Packing, RandomSpecimenRunsPastItsPeakReproducibly) {
  test::TempDir tmp("random_cli");
  const std::string cube = std::string(BP2D_SOURCE_DIR) + "/cases/cube.json";
  for (const char* out : {"a", "b"}) {
    const auto r = test::cli({cube, "--out", tmp.str(out), "--quiet", "--set", "specimen.packing=random", "--set",
                              "specimen.diameter_spread=0.3", "--set", "solver.dt=5e-7", "--set", "output.frames=0",
                              "--set", "loading.max_displacement=6e-4"});
    ASSERT_EQ(r.code, 0) << r.err;
  }
  for (const char* f : {"curve.csv", "cracks.csv", "model.bin"})
    EXPECT_EQ(test::read_file(tmp.str("a/") + f), test::read_file(tmp.str("b/") + f)) << f;
  const auto s = nlohmann::json::parse(test::read_file(tmp.str("a/summary.json")));
  EXPECT_EQ(s["lattice"]["packing"], "random");
  EXPECT_GT(s["broken_beams"].get<int>(), 20);
  EXPECT_GT(s["lattice"]["diameter_max"].get<double>(), 1.2 * s["lattice"]["diameter_min"].get<double>());
  // past the peak: the load at the end is well below the peak
  std::istringstream curve(test::read_file(tmp.str("a/curve.csv")));
  std::string line, last;
  while (std::getline(curve, line)) last = line;
  double cols[5] = {};
  std::istringstream row(last);
  for (double& v : cols) {
    std::getline(row, line, ',');
    v = std::stod(line);
  }
  EXPECT_LT(cols[4], 0.8 * s["peak_stress_Pa"].get<double>()) << last;
}

TEST(Packing, BadKeysAreRefusedNamingTheKey) {
  const std::string cube = std::string(BP2D_SOURCE_DIR) + "/cases/cube.json";
  test::TempDir tmp("random_bad");
  for (auto [set, key] : {std::pair{"specimen.diameter_spread=0.2", "specimen.diameter_spread"},
                          std::pair{"specimen.packing=hexagonal_close", "specimen.packing"}}) {
    const auto r = test::cli({cube, "--out", tmp.str("x"), "--quiet", "--set", set});
    EXPECT_EQ(r.code, 2) << set;
    EXPECT_NE(r.err.find(key), std::string::npos) << r.err;
  }
  const auto r = test::cli({cube, "--out", tmp.str("x"), "--quiet", "--set", "specimen.packing=random", "--set",
                            "specimen.packing_fraction=0.95"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("specimen.packing_fraction"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bp2d
