// SPDX-License-Identifier: MIT
// Tests for tools/elastic_reference.cpp: its static answer is an equilibrium of bp2d's own force
// pass (beams and platen contacts, engine/step/contact.cpp), the tangential platen springs couple x
// and theta with bp2d's signs, and the damped dynamic run held at the platen displacement settles
// on it.
#define BP2D_ELASTIC_REFERENCE_NO_MAIN
#include "tools/elastic_reference.cpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "engine/step/simulation.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

CaseSpec small_cube(double platen_friction) {
  CaseSpec c;
  c.specimen.width = c.specimen.height = 0.03;
  c.failure.enabled = false;
  c.loading.platen_friction = platen_friction;
  c.solver.dt = 1e-6;
  c.solver.damping_kind = DampingKind::none;
  return c;
}

// One force pass of bp2d at the static answer, from rest: returns the force per DOF (3 np).
std::vector<double> bp2d_forces(const CaseSpec& c, const Model& m, const elastic::Result& r, double delta, double& load) {
  Simulation sim(m, c);
  sim.hold_platen();
  State& s = sim.state();
  for (int p = 0; p < m.np(); ++p) {
    s.ux[p] = r.u[3 * p];
    s.uy[p] = r.u[3 * p + 1];
    s.theta[p] = r.u[3 * p + 2];
  }
  s.platen_displacement = delta;
  sim.step();
  load = s.load;
  std::vector<double> f(3 * m.np());
  for (int p = 0; p < m.np(); ++p) f[3 * p] = s.fx[p], f[3 * p + 1] = s.fy[p], f[3 * p + 2] = s.tau[p] / m.p_radius[p];
  return f;
}

// Frictionless platens: the static answer leaves no force on any particle in bp2d's force pass
// (1e-6 of a top particle's share of the load; the displacement is small enough that the
// co-rotational beams are linear to that level), and the reactions agree.
TEST(ElasticReference, FrictionlessAnswerIsAnEquilibriumOfBp2dsForces) {
  const CaseSpec c = small_cube(0.0);
  const Model m = build_specimen(c);
  const double delta = 1e-9;
  const elastic::Result r = elastic::solve(m, c, delta);
  ASSERT_TRUE(r.ok);
  EXPECT_GE(r.pinned, 0);
  EXPECT_EQ(r.tension, 0);
  double load = 0;
  const std::vector<double> f = bp2d_forces(c, m, r, delta, load);
  const double share = r.load_top / r.top;
  double worst = 0;
  for (double x : f) worst = std::max(worst, std::abs(x));
  std::printf("  reaction %.6e N (bp2d %.6e N), worst residual %.2e of a top particle's share\n", r.load_top, load,
              worst / share);
  EXPECT_LT(worst, 1e-6 * share);
  EXPECT_NEAR(load, r.load_top, 1e-6 * r.load_top);
  EXPECT_NEAR(r.load_bottom, r.load_top, 1e-9 * r.load_top);
}

// Frictional platens: bp2d's first force pass has no tangential spring yet (it starts unstretched
// at the touch), so the residual is exactly the static tangential spring force with its sign
// reversed: kt s along the platen and -r kt s in torque (s = u.t - r theta), zero elsewhere.
TEST(ElasticReference, TangentialPlatenSpringsCoupleXAndThetaAsBp2dDoes) {
  const CaseSpec c = small_cube(1.0);
  const Model m = build_specimen(c);
  const double delta = 1e-9;
  const elastic::Result r = elastic::solve(m, c, delta);
  ASSERT_TRUE(r.ok);
  EXPECT_EQ(r.pinned, -1);
  EXPECT_LT(r.max_ft_over_mu_fn, 1.0);
  double load = 0;
  std::vector<double> f = bp2d_forces(c, m, r, delta, load);
  double scale = 0;
  for (const elastic::WallSpring& w : r.springs) {
    const double rad = m.p_radius[w.p];
    const double ft = elastic::tangential_force(w, r.u, rad);  // on the particle, along t
    scale = std::max(scale, std::abs(ft));
    // remove what the static tangential spring would have added: -(ft t) and -(-r ft)
    f[3 * w.p] += ft * -w.ny;
    f[3 * w.p + 1] += ft * w.nx;
    f[3 * w.p + 2] += -rad * ft / rad;
  }
  ASSERT_GT(scale, 0);
  double worst = 0;
  for (double x : f) worst = std::max(worst, std::abs(x));
  std::printf("  largest tangential platen force %.3e N; residual after adding them %.2e of it\n", scale, worst / scale);
  EXPECT_LT(worst, 1e-5 * scale);
}

// Loaded slowly to 20 um with local damping, then held: the dynamic run settles on the static
// answer (field within 1e-3; the tangential springs start at each particle's first touch, not at
// rest, which the static model cannot know), with sticking platens and with platens so slippery
// that most platen contacts slide.
class HeldDampedRun : public ::testing::TestWithParam<double> {};

TEST_P(HeldDampedRun, SettlesOnTheStaticAnswer) {
  CaseSpec c = small_cube(GetParam());
  c.solver.damping_kind = DampingKind::local;
  c.solver.damping = 0.7;
  c.loading.velocity = 0.01;
  Simulation sim(build_specimen(c), c);
  const double target = 2e-5;
  while (sim.state().platen_displacement < target) sim.step();
  sim.hold_platen();
  for (int k = 0; k < 20000; ++k) sim.step();
  const Model& m = sim.model();
  const State& s = sim.state();
  const elastic::Result r = elastic::solve(m, c, s.platen_displacement);
  ASSERT_TRUE(r.ok);
  double du = 0, uu = 0;
  for (int p = 0; p < m.np(); ++p) {
    du += std::pow(s.ux[p] - r.u[3 * p], 2) + std::pow(s.uy[p] - r.u[3 * p + 1], 2);
    uu += std::pow(r.u[3 * p], 2) + std::pow(r.u[3 * p + 1], 2);
  }
  const double field = std::sqrt(du / uu);
  std::printf("  platen friction %g: %d of %d platen contacts slide; field error %.2e, reaction %.6e N against %.6e N\n",
              GetParam(), r.sliding, r.top + r.bottom, field, s.load, r.load_top);
  EXPECT_LT(field, 1e-3);
  EXPECT_NEAR(s.load, r.load_top, 1e-3 * r.load_top);
}

INSTANTIATE_TEST_SUITE_P(ElasticReference, HeldDampedRun, ::testing::Values(1.0, 0.02));

// Coulomb's cap: a sliding contact carries exactly mu Fn, a sticking one no more, and the modulus
// lies between the frictionless and the sticking platens'.
TEST(ElasticReference, SlidingContactsCarryMuFn) {
  const double delta = 1e-6;
  const CaseSpec c0 = small_cube(0.0), cs = small_cube(0.02), c1 = small_cube(1.0);
  const Model m = build_specimen(c1);
  const elastic::Result r0 = elastic::solve(m, c0, delta), rs = elastic::solve(m, cs, delta),
                        r1 = elastic::solve(m, c1, delta);
  ASSERT_TRUE(r0.ok && rs.ok && r1.ok);
  EXPECT_EQ(r1.sliding, 0);
  EXPECT_GT(rs.sliding, 0);
  EXPECT_LT(rs.sliding, rs.top + rs.bottom);
  for (const elastic::WallSpring& w : rs.springs) {
    const double fn = elastic::normal_force(w, rs.u);
    const double ft = elastic::contact_tangential(w, rs.u, m.p_radius[w.p]);
    if (w.sliding) EXPECT_NEAR(std::abs(ft), w.mu * fn, 1e-12 * fn);
    else EXPECT_LE(std::abs(ft), w.mu * fn * (1 + 1e-9));
  }
  std::printf("  modulus %.6g (mu 0) < %.6g (mu 0.02, %d sliding) < %.6g (mu 1) Pa\n", r0.modulus, rs.modulus,
              rs.sliding, r1.modulus);
  EXPECT_LT(r0.modulus, rs.modulus);
  EXPECT_LT(rs.modulus, r1.modulus);
}

}  // namespace
}  // namespace bp2d
