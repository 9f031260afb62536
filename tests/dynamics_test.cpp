// SPDX-License-Identifier: MIT
// Tests for engine/step/simulation.cpp and engine/step/integrator.cpp: the damped dynamic solver reaches
// the static answer, energy is kept without damping, the platen reaction balances the beams,
// and a specimen far from the origin behaves exactly as one at the origin (to the last bit).
#include "engine/step/simulation.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>

#include "engine/step/beam_kernel.h"
#include "engine/step/beams.h"
#include "engine/core/float_mode.h"
#include "engine/step/integrator.h"
#include "engine/core/lanes.h"
#include "engine/core/rng.h"
#include "engine/setup/specimen.h"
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
// and would go subnormal (about a hundred times slower each, engine/core/float_mode.h). The engine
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

// Every force, velocity and displacement array of a equal to b's.
void expect_same_motion(const State& a, const State& b, const std::string& what) {
  EXPECT_EQ(a.fx, b.fx) << what;
  EXPECT_EQ(a.fy, b.fy) << what;
  EXPECT_EQ(a.tau, b.tau) << what;
  EXPECT_EQ(a.vx, b.vx) << what;
  EXPECT_EQ(a.vy, b.vy) << what;
  EXPECT_EQ(a.omega, b.omega) << what;
  EXPECT_EQ(a.ux, b.ux) << what;
  EXPECT_EQ(a.uy, b.uy) << what;
  EXPECT_EQ(a.theta, b.theta) << what;
}

// The integration stage runs particles side by side in vector lanes (engine/step/integrator.cpp):
// every state array and the damping work must be the bits of the one-particle update, for each
// damping kind, with fixed degrees of freedom of every combination, over a range that starts
// and ends off the lanes' runs of 64.
TEST(Dynamics, IntegrationInLanesIsTheOneParticleUpdateBitForBit) {
  CaseSpec spec;
  const Model base = build_specimen(spec);
  Model m = base;
  State s0;
  s0.reset(m);
  Rng rng(99);
  auto uniform = [&rng] { return rng.uniform(-1.0, 1.0); };
  for (int p = 0; p < m.np(); ++p) {
    m.p_fixed[p] = static_cast<uint8_t>(p % 11 < 8 ? p % 11 : 0);  // all 8 masks, and free
    s0.fx[p] = 100 * uniform(), s0.fy[p] = 100 * uniform(), s0.tau[p] = 0.01 * uniform();
    s0.vx[p] = 0.01 * uniform(), s0.vy[p] = 0.01 * uniform(), s0.omega[p] = uniform();
    s0.ux[p] = 1e-5 * uniform(), s0.uy[p] = 1e-5 * uniform(), s0.theta[p] = 1e-3 * uniform();
    if (p % 13 == 0) s0.fx[p] = 0, s0.vx[p] = 0;  // sign(0) and |0|
  }
  const double dt = 1e-6, h = 0.5 * dt;
  const int first = 5, last = m.np() - 7;
  for (DampingKind kind : {DampingKind::local, DampingKind::viscous, DampingKind::none}) {
    const double damping = kind == DampingKind::viscous ? 50.0 : 0.7;
    State lanes = s0;
    const double work = damp_and_integrate(m, lanes, kind, damping, dt, first, last);
    // the reference: one particle at a time, as the stage was written before its lanes
    State s = s0;
    auto sign = [](double v) -> double { return (v > 0) - (v < 0); };
    double d = 0;
    for (int p = first; p < last; ++p) {
      const double fx = s.fx[p], fy = s.fy[p], tau = s.tau[p];
      double dfx = fx, dfy = fy, dtau = tau;
      if (kind == DampingKind::local) {
        const double im = 1.0 / m.p_mass[p], ii = 1.0 / m.p_inertia[p];
        dfx -= damping * std::abs(fx) * sign(s.vx[p] + h * fx * im);
        dfy -= damping * std::abs(fy) * sign(s.vy[p] + h * fy * im);
        dtau -= damping * std::abs(tau) * sign(s.omega[p] + h * tau * ii);
      } else if (kind == DampingKind::viscous) {
        dfx -= damping * m.p_mass[p] * s.vx[p];
        dfy -= damping * m.p_mass[p] * s.vy[p];
        dtau -= damping * m.p_inertia[p] * s.omega[p];
      }
      s.fx[p] = dfx, s.fy[p] = dfy, s.tau[p] = dtau;
      const uint8_t fixed = m.p_fixed[p];
      if (!(fixed & kFixX)) s.vx[p] += dt * dfx / m.p_mass[p];
      if (!(fixed & kFixY)) s.vy[p] += dt * dfy / m.p_mass[p];
      if (!(fixed & kFixTheta)) s.omega[p] += dt * dtau / m.p_inertia[p];
      s.ux[p] += dt * s.vx[p];
      s.uy[p] += dt * s.vy[p];
      s.theta[p] += dt * s.omega[p];
      const double im = h / m.p_mass[p], ii = h / m.p_inertia[p];
      if (!(fixed & kFixX)) d -= (dfx - fx) * (s.vx[p] - im * dfx);
      if (!(fixed & kFixY)) d -= (dfy - fy) * (s.vy[p] - im * dfy);
      if (!(fixed & kFixTheta)) d -= (dtau - tau) * (s.omega[p] - ii * dtau);
    }
    const char* what = kind == DampingKind::local ? "local" : kind == DampingKind::viscous ? "viscous" : "none";
    expect_same_motion(lanes, s, what);
    EXPECT_EQ(std::bit_cast<uint64_t>(work), std::bit_cast<uint64_t>(d)) << what;
    if (kind != DampingKind::none) {
      EXPECT_NE(work, 0.0) << what;
    }
  }
}

// The vector-lane loops are built for AVX2 and for the baseline (engine/core/lanes.h); a machine
// without AVX2 runs the baseline. Both must give the same bits: the cube (one material,
// scattered strengths) and the meso concrete (three materials) stepped past their first breaks
// with each, every state array and break equal.
TEST(Dynamics, BaselineLanesGiveTheAvx2Bits) {
  for (const char* name : {"cube", "concrete_meso"}) {
    nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + name + ".json");
    j["loading"]["velocity"] = 0.5;  // to the first breaks in a few thousand steps
    const CaseSpec spec = parse_case(j);
    auto run = [&](bool baseline) {
      force_baseline_lanes(baseline);
      Simulation sim(build_specimen(spec), spec);
      for (int k = 0; k < 4000; ++k) sim.step();
      force_baseline_lanes(false);
      return sim.state();
    };
    const State avx2 = run(false), baseline = run(true);
    EXPECT_GT(avx2.broken_beams, 0) << name;
    EXPECT_EQ(baseline.broken_beams, avx2.broken_beams) << name;
    EXPECT_EQ(baseline.beam_status, avx2.beam_status) << name;
    expect_same_motion(baseline, avx2, name);
    EXPECT_EQ(baseline.load, avx2.load) << name;
  }
}

}  // namespace
}  // namespace bp2d
