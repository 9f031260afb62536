// SPDX-License-Identifier: MIT
// Tests for engine/simulation.cpp and engine/integrator.cpp: the damped dynamic solver reaches
// the static answer, energy is kept without damping, the platen reaction balances the beams,
// and a specimen far from the origin behaves exactly as one at the origin (to the last bit).
#include "engine/simulation.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/beam_kernel.h"
#include "engine/beams.h"
#include "engine/float_mode.h"
#include "engine/rng.h"
#include "engine/specimen.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

SimulationOptions free_specimen() {
  SimulationOptions o;
  o.platens = false;
  return o;
}

TEST(Dynamics, DampedCantileverSettlesOnTimoshenko) {
  Material mat;
  const int n = 6;
  const double l = 0.005, P = 50.0;
  Model m = test::chain(n, l, 0.0, mat);
  m.p_fixed[0] = kFixX | kFixY | kFixTheta;
  CaseSpec spec;
  spec.failure.enabled = false;
  spec.loading.velocity = 0;
  Simulation sim(m, spec, free_specimen());
  sim.state().ext_fy[n - 1] = P;
  double prev = 0;
  int steps = 0;
  for (; steps < 400000; ++steps) {
    sim.step();
    if (steps % 1000 == 999) {
      const double w = sim.state().uy[n - 1];
      if (std::abs(w - prev) < 1e-9 * std::abs(w) && sim.state().kinetic_energy(sim.model()) < 1e-18) break;
      prev = w;
    }
  }
  const double L = (n - 1) * l, h = 0.618 * l, A = m.thickness * h, I = m.thickness * h * h * h / 12;
  const double expected = P * L * L * L / (3 * mat.E * I) + 1.2 * P * L / (mat.G * A);
  std::printf("  settled after %d steps: tip %.6e m, Timoshenko %.6e m\n", steps, sim.state().uy[n - 1], expected);
  EXPECT_NEAR(sim.state().uy[n - 1], expected, 1e-3 * expected);
}

// Undamped, a free lattice set vibrating in its low modes (as loading does) keeps kinetic +
// elastic energy; a small random part excites every mode.
TEST(Dynamics, EnergyKeptWithoutDampingAtTheDefaultStep) {
  CaseSpec spec;
  spec.specimen.width = spec.specimen.height = 0.04;
  spec.solver.damping_kind = DampingKind::none;
  spec.failure.enabled = false;
  spec.loading.velocity = 0;
  Simulation sim(build_specimen(spec), spec, free_specimen());
  State& s = sim.state();
  Rng rng(3);
  const double W = spec.specimen.width, H = spec.specimen.height, pi = 3.14159265358979;
  for (int p = 0; p < sim.model().np(); ++p) {
    const double x = sim.model().p_x0[p] / W, y = sim.model().p_y0[p] / H;
    s.vx[p] = 0.01 * std::sin(pi * y) + rng.uniform(-1e-4, 1e-4);
    s.vy[p] = 0.01 * std::sin(2 * pi * x) * std::cos(pi * y) + rng.uniform(-1e-4, 1e-4);
    s.omega[p] = rng.uniform(-0.01, 0.01);
  }
  // energy at whole steps: elastic now, kinetic from the mean of the two half-step velocities
  auto energy = [&](const State& before) {
    double ke = 0;
    for (int p = 0; p < sim.model().np(); ++p) {
      const double vx = 0.5 * (before.vx[p] + s.vx[p]), vy = 0.5 * (before.vy[p] + s.vy[p]);
      const double w = 0.5 * (before.omega[p] + s.omega[p]);
      ke += 0.5 * (sim.model().p_mass[p] * (vx * vx + vy * vy) + sim.model().p_inertia[p] * w * w);
    }
    return ke + beam_energy_total(sim.model(), before);
  };
  State before = s;
  sim.step();
  const double e0 = energy(before);
  double worst = 0;
  for (int k = 0; k < 10000; ++k) {
    before = s;
    sim.step();
    worst = std::max(worst, std::abs(energy(before) - e0) / e0);
  }
  std::printf("  dt = %.3g s (%.2f x critical): worst relative energy change over 1e4 steps %.2e\n", sim.dt(),
              sim.dt() / sim.stability().dt_crit, worst);
  EXPECT_LT(worst, 0.01);
}

// Cube compressed with failure off and frictionless platens, then held: the top platen's
// reaction equals the vertical beam forces across the mid-height section and the bottom reaction.
TEST(Dynamics, PlatenReactionEqualsSectionForceAtEquilibrium) {
  CaseSpec spec;
  spec.failure.enabled = false;
  spec.loading.platen_friction = 0;
  spec.loading.velocity = 0.05;
  spec.loading.max_displacement = 1e-3;
  const double hold = 2e-5;  // 20 um of platen travel, then hold
  const int load_steps = static_cast<int>(hold / (spec.loading.velocity * 1e-6));
  spec.solver.dt = 1e-6;
  Simulation sim(build_specimen(spec), spec);
  for (int k = 0; k < load_steps; ++k) sim.step();
  sim.hold_platen();
  for (int k = 0; k < 30000; ++k) sim.step();
  const Model& m = sim.model();
  const State& s = sim.state();
  const double ycut = 0.5 * (m.bottom + m.top) + 0.1 * m.p_radius[0];
  double section = 0;
  for (int b = 0; b < m.nb(); ++b) {
    const int i = m.b_i[b], j = m.b_j[b];
    const bool i_above = m.p_y0[i] > ycut, j_above = m.p_y0[j] > ycut;
    if (i_above == j_above) continue;
    const BeamForces f = beam_forces(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j]);
    // force of the part below on the part above, compression makes it positive upward
    section += i_above ? f.fy : -f.fy;
  }
  std::printf("  top %.3f N, bottom %.3f N, section %.3f N\n", s.load, s.load_bottom, section);
  EXPECT_GT(s.load, 1e3);
  EXPECT_NEAR(section, s.load, 1e-3 * s.load);
  EXPECT_NEAR(s.load_bottom, s.load, 1e-3 * s.load);
}

// The same cube 1000 particle diameters (5 m) from the origin: the same beam forces and curve,
// bit for bit (neither the state nor Box2D ever sees the world origin; contact_frame_test goes to
// 1e6 m).
TEST(Dynamics, FarFromTheOriginNothingChanges) {
  auto run = [](double origin) {
    CaseSpec spec;
    spec.specimen.origin_x = spec.specimen.origin_y = origin;
    spec.solver.dt = 1e-6;
    spec.materials.fill([] { Material m; m.eta = 8; return m; }());
    Simulation sim(build_specimen(spec), spec);
    std::vector<double> loads;
    for (int k = 0; k < 6000; ++k) {  // past the peak (0.2 mm at eta = 8)
      sim.step();
      if (k % 100 == 0) loads.push_back(sim.state().load);
    }
    const Model& m = sim.model();
    const State& s = sim.state();
    std::vector<double> forces;
    for (int b = 0; b < m.nb(); ++b) {
      const BeamForces f = beam_forces(beam_constants(m, b), s.ux[m.b_j[b]] - s.ux[m.b_i[b]],
                                       s.uy[m.b_j[b]] - s.uy[m.b_i[b]], s.theta[m.b_i[b]], s.theta[m.b_j[b]]);
      forces.push_back(f.N);
    }
    return std::tuple{loads, forces, s.broken_beams};
  };
  const auto [l0, f0, b0] = run(0.0);
  const auto [l1, f1, b1] = run(5.0);
  EXPECT_EQ(f1, f0);
  EXPECT_EQ(l1, l0);
  EXPECT_EQ(b0, b1);
  EXPECT_GT(b0, 100);  // the comparison went through breakage
  std::printf("  broken beams after 6000 steps: %d at the origin, %d at 5 m\n", b0, b1);
}

// A column of 580 rows loaded from rest: the disturbance spreads a row a step, and shrinks about
// tenfold a row (k dt^2 / m = 0.11), so some 300 rows behind its front the displacements decay past 1e-308
// and would go subnormal (about a hundred times slower each, engine/float_mode.h). The engine
// steps with them flushed to zero, on one thread and on two, and gives the caller back its own
// floating-point mode.
TEST(Dynamics, StepsWithSubnormalsFlushedAndRestoresTheCallersMode) {
  CaseSpec c = test::spec_from(R"({"name": "tall", "specimen": {"width": 0.015, "height": 2.5},
                                   "solver": {"dt": 1e-6}})");
  auto subnormals = [](const State& s) {
    int n = 0;
    for (const std::vector<double>* a : {&s.ux, &s.uy, &s.theta, &s.vx, &s.vy, &s.omega, &s.fx, &s.fy, &s.tau})
      for (double v : *a) n += std::fpclassify(v) == FP_SUBNORMAL;
    return n;
  };
  for (int threads : {1, 2}) {
    SCOPED_TRACE(threads);
    c.solver.threads = threads;
    Simulation sim(build_specimen(c), c);
    int zeros_ahead = 0;
    for (int k = 0; k < 500; ++k) {
      sim.step();
      ASSERT_FALSE(FlushSubnormals::active());  // the caller's mode is back after every step
      ASSERT_EQ(subnormals(sim.state()), 0) << "step " << k;
    }
    for (double u : sim.state().uy) zeros_ahead += u == 0.0;
    // the wave has not crossed the block: the far end is still exactly at rest
    EXPECT_GT(zeros_ahead, 10);
    EXPECT_LT(zeros_ahead, sim.model().np() - 10);
  }
}

}  // namespace
}  // namespace bp2d
