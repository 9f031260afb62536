// SPDX-License-Identifier: MIT
// Tests for engine/step/stability.cpp: the critical-step estimate is safe and tight against the true
// highest frequency of the lattice, runs below the true limit stay bounded, above it they blow up,
// and a case over the estimate is refused.
#include "engine/step/stability.h"

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>
#include <nlohmann/json.hpp>

#include "engine/step/beams.h"
#include "engine/core/rng.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "engine/run/static_solver.h"
#include "engine/step/health.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/test_dir.h"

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

// A confined specimen whose beams can break is held to the all-contacts bound too: crushed and
// held together by the side walls, the packing keeps every contact, and its dashpots go
// unstable near that bound (cases/biaxial.json, bound 0.939 us, measured on the paper's material
// and on the laboratory one: 6 of 6 seeds stable at 0.95 x it, 1 of 6-7 unstable at 0.99-1.0 x,
// 5 of 6 at 1.05 x resp. 1.1 x). Unconfined, or with failure off, it is not.
TEST(Stability, ConfinedSpecimensAreHeldToTheAllContactsBound) {
  CaseSpec c = test::spec_from(R"({"loading": {"lateral_restraint": true}})");
  const Model m = build_specimen(c);
  const StabilityEstimate e = estimate_critical_step(m, contact_setup(c).particle);
  ASSERT_LT(e.dt_contacts, e.dt_crit);
  EXPECT_DOUBLE_EQ(enforced_step_limit(e, true).dt, e.dt_contacts);
  EXPECT_DOUBLE_EQ(enforced_step_limit(e, false).dt, e.dt_crit);
  c.solver.dt = 0.5 * (e.dt_contacts + e.dt_crit);  // under the lattice's limit, over the bound
  try {
    Simulation sim(m, c);
    FAIL() << "a confined step over the all-contacts bound was accepted";
  } catch (const CaseError& err) {
    EXPECT_NE(std::string(err.what()).find("solver.dt"), std::string::npos) << err.what();
    EXPECT_NE(std::string(err.what()).find("granular"), std::string::npos) << err.what();
  }
  c.failure.enabled = false;  // nothing can break: the lattice's limit
  EXPECT_NO_THROW(Simulation(m, c));
  c.failure.enabled = true;
  c.loading.lateral_restraint = false;
  EXPECT_NO_THROW(Simulation(m, c));
}

// The confined broken packing at 0.95 x its enforced limit closes its energy budget (3 seeds,
// each crushed to every beam broken); forced to 1.2 x it (unstable for 6 of 6 seeds on the
// case's material, and for 5 of 6 at 1.1 x), the dashpots run away without making
// kinetic energy (no other check sees it) and the energy check stops the run, exit 1, with
// every row up to it kept.
TEST(Stability, ConfinedCrushAtTheLimitIsBalancedAndOverItIsCaught) {
  test::TestDir dir("stability");
  const std::string biaxial = std::string(BP2D_SOURCE_DIR) + "/cases/biaxial.json";
  for (int seed : {1, 2, 3}) {
    const std::string out = dir.str() + "/seed" + std::to_string(seed);
    const test::CliRun r = test::cli({biaxial, "--out", out, "--quiet", "--set", "solver.dt=0", "--set",
                                      "solver.dt_fraction=0.95", "--set", "seed=" + std::to_string(seed), "--set",
                                      "output.frames=0", "--set", "output.snapshots=0"});
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json s = nlohmann::json::parse(std::ifstream(out + "/summary.json"));
    std::printf("  seed %d at 0.95 x the all-contacts bound: %d of %d beams broken, energy residual %.2e\n", seed,
                s["broken_beams"].get<int>(), s["beams"].get<int>(), s["energy_residual"].get<double>());
    EXPECT_GT(s["broken_beams"].get<int>(), 0.9 * s["beams"].get<int>());
    EXPECT_LT(std::abs(s["energy_residual"].get<double>()), 0.01);
  }
  const std::string out = dir.str() + "/forced";
  const test::CliRun r = test::cli({biaxial, "--out", out, "--force", "--set", "solver.dt=0", "--set",
                                    "solver.dt_fraction=1.2", "--set", "output.frames=0", "--set",
                                    "output.snapshots=0"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("energy budget does not close"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("over the stability limit"), std::string::npos) << r.err;
  std::ifstream curve(out + "/curve.csv");
  int rows = 0;
  for (std::string line; std::getline(curve, line);) ++rows;
  EXPECT_GT(rows, 100);  // the rows up to the stop are kept
}

TEST(Stability, EnergyBalanceCheckTolerance) {
  HealthLimits h;
  h.energy_floor = 1e-3;
  EnergyRow e;
  EXPECT_TRUE(check_energy_balance(e, h, 0, 1e-6, 1e-6, 1e-6).empty());  // not booked (static): no check
  e.valid = true;
  e.work = 10;
  e.friction = 10 - 0.09 * (10 + 1e-3);  // residual 9 % of work + floor
  EXPECT_TRUE(check_energy_balance(e, h, 5, 1e-6, 1e-6, 1e-6).empty());
  e.friction = 10 - 0.11 * (10 + 1e-3);
  const std::string why = check_energy_balance(e, h, 5, 1e-6, 1e-6, 9e-7);
  EXPECT_NE(why.find("step 5"), std::string::npos) << why;
  EXPECT_NE(why.find("all-contacts bound 9e-07"), std::string::npos) << why;
  e.friction = 10 + 0.11 * (10 + 1e-3);  // too much booked as dissipated: the same
  EXPECT_FALSE(check_energy_balance(e, h, 5, 2e-6, 1e-6, 9e-7).empty());
  EXPECT_NE(check_energy_balance(e, h, 5, 2e-6, 1e-6, 9e-7).find("over the stability limit"), std::string::npos);
}

// check_health reads the integration stage's scan (a suspect flag per block) instead of a pass
// over every particle. It must name the same particle, with the same words, as that pass: the
// first one, in particle order, that is non-finite or faster than the wave speed. On the cube
// and the tension case (blocks of 16, so many), one or two particles are spoiled, across and
// within blocks, the last block's last particle and a grip among them. Fails if a suspect
// block is skipped, if the blocks are not taken in order, or if a grip is not looked at.
std::string first_unhealthy(const Model& m, const State& s, const HealthLimits& limits) {
  for (int p = 0; p < m.np(); ++p) {
    const double v2 = s.vx[p] * s.vx[p] + s.vy[p] * s.vy[p];
    if (!std::isfinite(s.ux[p] + s.uy[p] + s.theta[p] + v2 + s.omega[p])) return "non-finite " + std::to_string(p);
    if (v2 > limits.max_speed * limits.max_speed) return "fast " + std::to_string(p);
  }
  return {};
}

TEST(Stability, HealthCheckFromTheScanNamesTheFirstBadParticle) {
  for (const char* name : {"cube", "tension"}) {
    const CaseSpec c = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + name + ".json"));
    SimulationOptions o;
    o.particle_block = 16;
    const Model m0 = build_specimen(c);
    const int np = m0.np();
    const int grip = m0.grip_top.empty() ? -1 : m0.grip_top[m0.grip_top.size() / 2];
    auto is_grip = [&](int p) { return std::find(m0.grip_top.begin(), m0.grip_top.end(), p) != m0.grip_top.end(); };
    struct Spoil {
      int p, q;  // particles spoiled: p fast, q non-finite (-1: none)
    };
    std::vector<Spoil> spoils = {{-1, -1}, {5, -1}, {-1, 7}, {40, 3}, {3, 40}, {np - 1, -1}, {17, 18}, {18, 17}};
    if (grip >= 0) spoils.push_back({-1, grip}), spoils.push_back({grip, -1});
    for (const Spoil& sp : spoils) {
      Simulation sim(m0, c, o);
      const HealthLimits limits = health_limits(sim.model(), c.loading.velocity);
      sim.watch_speed(limits.max_speed);
      State& s = sim.state();
      for (int k = 0; k < 50; ++k) sim.step();
      // a grip is spoiled after move_grips has placed it, as a grip gone wrong; the rest before the
      // update, which carries the spoil into the scan
      auto spoil = [&](bool after_motion) {
        auto now = [&](int p) { return p >= 0 && is_grip(p) == after_motion; };
        if (now(sp.p)) s.vx[sp.p] = 3 * limits.max_speed;
        if (now(sp.q)) s.ux[sp.q] = NAN;
      };
      sim.step_forces();
      spoil(false);
      sim.step_motion();
      spoil(true);
      const std::string why = check_health(sim.model(), s, sim.motion_scan(), sim.particle_block(),
                                           sim.contact_stats(), limits, 1.0);
      const std::string want = first_unhealthy(sim.model(), s, limits);
      const std::string label = std::string(name) + " spoiled " + std::to_string(sp.p) + "," + std::to_string(sp.q);
      if (want.empty()) {
        EXPECT_EQ(why, "") << label;
        continue;
      }
      const int p = std::stoi(want.substr(want.find(' ') + 1));
      if (want.rfind("fast", 0) == 0)
        EXPECT_EQ(why.rfind("failed: particle " + std::to_string(p) + " moves at", 0), 0u) << label << ": " << why;
      else
        EXPECT_NE(why.find("non-finite state at step 51 (particle " + std::to_string(p) + ")"), std::string::npos)
            << label << ": " << why;
    }
  }
}

}  // namespace
}  // namespace bp2d
