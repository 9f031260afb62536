// SPDX-License-Identifier: MIT
// Tests for engine/step/contact_pair.h: Eq. 8-9 on one pair. The normal and tangential springs
// as the derivatives of the stored energy, Coulomb's cap and the energy it dissipates, a dashpot
// that never pulls, the disc pair's antisymmetry to the bit, a wall's frame invariance.
#include "engine/step/contact_pair.h"

#include <gtest/gtest.h>

#include <cmath>

namespace bp2d {
namespace {

// Table 1: kn = kt = 260 kN/mm, 45 degrees
const ContactLaw kLaw{2.6e8, 2.6e8, 1.0, 0.3};
constexpr double kDt = 1e-7;

TEST(ContactPair, DiscOverlapIsTheGapBetweenTheCircles) {
  const DiscOverlap apart = disc_overlap(0.0101, 0, 0.005, 0.005);
  EXPECT_FALSE(apart.touches);
  const DiscOverlap on = disc_overlap(0.006, 0.008, 0.006, 0.005);  // |d| = 0.01
  ASSERT_TRUE(on.touches);
  EXPECT_NEAR(on.delta, 0.001, 1e-15);
  EXPECT_NEAR(on.nx, 0.6, 1e-15);
  EXPECT_NEAR(on.ny, 0.8, 1e-15);
  EXPECT_FALSE(disc_overlap(0, 0, 0.005, 0.005).touches);  // coincident centres: no normal
}

// Without the dashpot the forces are the energy's derivatives: fn = dE/d(delta), and while the
// tangential spring sticks, ft = -dE/d(xi).
TEST(ContactPair, ForcesAreTheStoredEnergysDerivatives) {
  ContactLaw law = kLaw;
  law.zeta = 0;
  const double delta = 2e-6, xi = 1e-7, h = 1e-11;
  auto energy = [&](double d, double x) { return contact_force(law, 0.0, d, 0, 0, kDt, x).energy.elastic; };
  const ContactForce f = contact_force(law, 0.0, delta, 0, 0, kDt, xi);
  EXPECT_NEAR(f.fn, (energy(delta + h, xi) - energy(delta - h, xi)) / (2 * h), 1e-6 * f.fn);
  EXPECT_NEAR(-f.ft, (energy(delta, xi + h) - energy(delta, xi - h)) / (2 * h), 1e-6 * std::abs(f.ft));
  EXPECT_LT(std::abs(f.ft), law.mu * f.fn);  // it sticks
  EXPECT_EQ(f.energy.friction, 0.0);
  EXPECT_EQ(f.energy.dashpot, 0.0);
}

// Past mu fn the spring keeps only what friction allows, and the slip dissipates mu fn times the
// stretch it lost.
TEST(ContactPair, CoulombCapsTheTangentialSpring) {
  const double delta = 1e-6, c = contact_damping(kLaw, 1e-3);
  const double stick_vt = 1e-3, slide_vt = 100.0;
  const ContactForce stick = contact_force(kLaw, c, delta, 0, stick_vt, kDt, 0);
  EXPECT_DOUBLE_EQ(stick.ft, -kLaw.kt * stick_vt * kDt);
  EXPECT_DOUBLE_EQ(stick.xi, stick_vt * kDt);
  const ContactForce slide = contact_force(kLaw, c, delta, 0, slide_vt, kDt, 0);
  EXPECT_DOUBLE_EQ(slide.fn, kLaw.kn * delta);
  EXPECT_DOUBLE_EQ(slide.ft, -kLaw.mu * slide.fn);
  EXPECT_DOUBLE_EQ(slide.xi, kLaw.mu * slide.fn / kLaw.kt);
  EXPECT_NEAR(slide.energy.friction, kLaw.mu * slide.fn * (slide_vt * kDt - slide.xi), 1e-12 * slide.energy.friction);
  EXPECT_GT(slide.energy.friction, 0.0);
  // from the other side, the other sign
  const ContactForce back = contact_force(kLaw, c, delta, 0, -slide_vt, kDt, 0);
  EXPECT_EQ(back.ft, -slide.ft);
  EXPECT_EQ(back.energy.friction, slide.energy.friction);
}

// The dashpot resists both ways but never pulls: a pair separating faster than its spring
// pushes has fn = 0; what the dashpot takes is never negative.
TEST(ContactPair, TheDashpotNeverPulls) {
  const double delta = 1e-6, c = contact_damping(kLaw, 1e-3);
  for (double vn : {-10.0, -0.1, 0.0, 0.1, 10.0, 1e4}) {
    const ContactForce f = contact_force(kLaw, c, delta, vn, 0, kDt, 0);
    EXPECT_GE(f.fn, 0.0) << vn;
    EXPECT_GE(f.energy.dashpot, 0.0) << vn;
    if (kLaw.kn * delta - c * vn < 0) EXPECT_EQ(f.fn, 0.0) << vn;
    else EXPECT_EQ(f.fn, kLaw.kn * delta - c * vn) << vn;
  }
}

// Pair (a, b) and pair (b, a): the opposite force, the same tangential part and energy, to the bit.
TEST(ContactPair, ADiscPairIsAntisymmetric) {
  const double ra = 0.005, rb = 0.004, dx = 0.0071, dy = -0.0042, c = contact_damping(kLaw, 2e-3);
  const DiscMotion a{0.3, -0.2, 40.0}, b{-0.1, 0.5, -25.0};
  const DiscOverlap ab = disc_overlap(dx, dy, ra, rb), ba = disc_overlap(-dx, -dy, rb, ra);
  ASSERT_TRUE(ab.touches);
  const PairForce f = disc_pair_force(kLaw, c, kDt, ab, ra, rb, a, b, 3e-8);
  const PairForce g = disc_pair_force(kLaw, c, kDt, ba, rb, ra, b, a, 3e-8);
  EXPECT_EQ(g.fx, -f.fx);
  EXPECT_EQ(g.fy, -f.fy);
  EXPECT_EQ(g.ft, f.ft);
  EXPECT_EQ(g.xi, f.xi);
  EXPECT_EQ(g.energy.elastic, f.energy.elastic);
  EXPECT_EQ(g.energy.dashpot, f.energy.dashpot);
}

// A moving wall and a disc moving with it along its normal: the force of a wall and a disc at
// rest (only the relative velocity counts).
TEST(ContactPair, AWallCountsOnlyTheRelativeVelocity) {
  const double r = 0.005, delta = 2e-6, c = contact_damping(kLaw, 1e-3), v = 0.05;
  const double nx = 0, ny = -1;  // the top platen's normal, towards the particles
  const PairForce rest = wall_pair_force(kLaw, c, kDt, delta, nx, ny, 0.0, r, {0.01, 0.0, 1.0}, 0);
  const PairForce moving = wall_pair_force(kLaw, c, kDt, delta, nx, ny, v, r, {0.01, ny * v, 1.0}, 0);
  EXPECT_NEAR(moving.fx, rest.fx, 1e-12 * std::abs(rest.fy));
  EXPECT_NEAR(moving.fy, rest.fy, 1e-12 * std::abs(rest.fy));
  EXPECT_LT(rest.fy, 0.0);  // pushes the particle down, away from the top platen
  EXPECT_NE(rest.ft, 0.0);  // and the spinning disc's rim slides along it
}

}  // namespace
}  // namespace bp2d
