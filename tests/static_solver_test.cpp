// SPDX-License-Identifier: MIT
// Tests for engine/static_solver.cpp: the Timoshenko cantilever and the lattice moduli, both
// against closed forms.
#include "engine/static_solver.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/specimen.h"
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

}  // namespace
}  // namespace bp2d
