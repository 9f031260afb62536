// SPDX-License-Identifier: MIT
// Tests for engine/stability.cpp: the critical-step estimate is safe and tight against the true
// highest frequency of the lattice, runs below the true limit stay bounded, above it they blow up,
// and a case over the estimate is refused.
#include "engine/stability.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "engine/beams.h"
#include "engine/rng.h"
#include "engine/simulation.h"
#include "engine/specimen.h"
#include "engine/static_solver.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

CaseSpec small_block() {
  CaseSpec c;
  c.specimen.width = c.specimen.height = 0.03;
  c.failure.enabled = false;
  c.solver.damping_kind = DampingKind::none;
  c.loading.velocity = 0;
  return c;
}

// 2 / sqrt(largest eigenvalue of M^-1/2 K M^-1/2), dense
double true_critical_step(const Model& m) {
  const Eigen::MatrixXd K(assemble_stiffness(m));
  Eigen::VectorXd w(K.rows());
  for (int d = 0; d < K.rows(); ++d) w[d] = 1.0 / std::sqrt(d % 3 == 2 ? m.p_inertia[d / 3] : m.p_mass[d / 3]);
  const Eigen::MatrixXd A = w.asDiagonal() * K * w.asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(A, Eigen::EigenvaluesOnly);
  return 2.0 / std::sqrt(es.eigenvalues().maxCoeff());
}

TEST(Stability, EstimateIsSafeAndTight) {
  const CaseSpec c = small_block();
  const Model m = build_specimen(c);
  const StabilityEstimate e = estimate_critical_step(m, contact_setup(c).particle);
  const double exact = true_critical_step(m);
  std::printf("  beams: estimate %.4g s, exact %.4g s (ratio %.3f); contacts %.4g s; Table 1 dt = 1 us is %.2f of it\n",
              e.dt_beams, exact, e.dt_beams / exact, e.dt_contacts, 1e-6 / e.dt_crit);
  EXPECT_LE(e.dt_beams, exact);
  EXPECT_GT(e.dt_beams, 0.6 * exact);
  EXPECT_LT(1e-6, e.dt_crit);  // the paper's step is stable for Table 1
}

// Max kinetic energy over an undamped run from a small random kick, relative to the kick's.
double energy_growth(double dt_over_exact) {
  CaseSpec c = small_block();
  const Model m = build_specimen(c);
  c.solver.dt = dt_over_exact * true_critical_step(m);
  SimulationOptions o;
  o.platens = false;
  o.force_dt = true;
  Simulation sim(m, c, o);
  Rng rng(11);
  for (int p = 0; p < m.np(); ++p) sim.state().vx[p] = rng.uniform(-1e-3, 1e-3);
  const double e0 = sim.state().kinetic_energy(m);
  double worst = 0;
  for (int k = 0; k < 3000 && worst < 1e6; ++k) {
    sim.step();
    worst = std::max(worst, sim.state().kinetic_energy(m) / e0);
  }
  return worst;
}

TEST(Stability, BoundedBelowTheLimitBlowsUpAbove) {
  const double below = energy_growth(0.95), above = energy_growth(1.05);
  std::printf("  kinetic energy growth: %.3g at 0.95 x exact limit, %.3g at 1.05 x\n", below, above);
  EXPECT_LT(below, 10.0);
  EXPECT_GT(above, 1e3);
}

TEST(Stability, StepOverTheLimitIsRefused) {
  CaseSpec c = small_block();
  const Model m = build_specimen(c);
  const double crit = estimate_critical_step(m, contact_setup(c).particle).dt_crit;
  c.solver.dt = 1.01 * crit;
  try {
    Simulation sim(m, c);
    FAIL() << "a step over the limit was accepted";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("solver.dt"), std::string::npos) << e.what();
  }
  c.solver.dt = 0.99 * crit;
  EXPECT_NO_THROW(Simulation(m, c));
  c.solver.dt = 0;  // default: the stated fraction of the limit
  Simulation sim(m, c);
  EXPECT_DOUBLE_EQ(sim.dt(), c.solver.dt_fraction * crit);
}

}  // namespace
}  // namespace bp2d
