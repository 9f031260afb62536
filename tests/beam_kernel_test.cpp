// SPDX-License-Identifier: MIT
// Tests for engine/step/beam_kernel.h: Eq. 3-6 against the formulas, any orientation, rigid motions,
// symmetry of the stiffness, forces as the derivative of the energy.
#include "engine/step/beam_kernel.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <set>

#include "engine/run/static_solver.h"
#include "engine/core/rng.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

// Table 1 beam between 5 mm discs in a 50 mm thick plane
Model one_beam(double angle) {
  Material mat;
  return test::chain(2, 0.005, angle, mat);
}

BeamConstants constants(const Model& m) {
  return {m.beam_alpha(0), m.beam_s(0), m.beam_beta(0), m.beam_length(0), m.beam_dx0(0), m.beam_dy0(0)};
}

TEST(BeamKernel, SectionAndConstantsFollowEq2) {
  const Model m = one_beam(0);
  const double l = 0.005, d = 0.05, h = 0.618 * l, A = d * h, I = d * h * h * h / 12;
  EXPECT_NEAR(m.beam_area(0), A, 1e-18);
  EXPECT_NEAR(m.beam_modulus(0), d * h * h / 6, 1e-20);
  EXPECT_NEAR(m.beam_alpha(0), 28e9 * A / l, 1e-3);
  EXPECT_NEAR(m.beam_s(0), 28e9 * I / l, 1e-9);
  EXPECT_NEAR(m.beam_beta(0), 14.4 * 28e9 * I / (13e9 * A * l * l), 1e-12);
  // the figure: EA/l ~ 865 kN/mm
  EXPECT_NEAR(m.beam_alpha(0) / 1e6, 865.2, 0.1);
}

// Beams share a Section while they have the same bits, one index each; past kMaxSharedSections
// distinct ones the model keeps one per beam. Either way a beam's section is add_beam's values.
TEST(BeamKernel, BeamsShareSectionsByTheirBitsUntilTooManyDiffer) {
  Material mat;
  auto expect_add_beams_values = [&](const Model& m) {
    for (int b = 0; b < m.nb(); ++b) {
      const double l = std::hypot(m.beam_dx0(b), m.beam_dy0(b)), h = 0.618 * l, A = m.thickness * h;
      const double I = m.thickness * h * h * h / 12.0;
      ASSERT_EQ(std::bit_cast<uint64_t>(m.beam_length(b)), std::bit_cast<uint64_t>(l)) << b;
      ASSERT_EQ(std::bit_cast<uint64_t>(m.beam_alpha(b)), std::bit_cast<uint64_t>(mat.E * A / l)) << b;
      ASSERT_EQ(std::bit_cast<uint64_t>(m.beam_s(b)), std::bit_cast<uint64_t>(mat.E * I / l)) << b;
      ASSERT_EQ(std::bit_cast<uint64_t>(m.beam_beta(b)), std::bit_cast<uint64_t>(14.4 * mat.E * I / (mat.G * A * l * l))) << b;
    }
  };
  // a chain of equal beams: as many sections as their lengths (rounded from the positions) have bits
  const Model even = test::chain(50, 0.005, 0.3, mat);
  std::set<uint64_t> lengths;
  for (int b = 0; b < even.nb(); ++b) lengths.insert(std::bit_cast<uint64_t>(std::hypot(even.beam_dx0(b), even.beam_dy0(b))));
  EXPECT_EQ(even.sections.size(), lengths.size());
  EXPECT_LT(even.sections.size(), static_cast<size_t>(even.nb()));
  EXPECT_EQ(even.b_section.size(), static_cast<size_t>(even.nb()));
  expect_add_beams_values(even);
  // beams of 2000 lengths, each used 3 times: shared
  Model few;
  for (int p = 0; p < 2 * 6000; ++p) few.add_particle(p % 2 ? 0.004 + 1e-7 * (p / 2 % 2000) : 0.0, 0.01 * (p / 2), 0.002, 7845, ParticleType::matrix);
  for (int b = 0; b < 6000; ++b) few.add_beam(2 * b, 2 * b + 1, BeamType::matrix, mat);
  few.finish();
  EXPECT_EQ(few.sections.size(), 2000u);
  EXPECT_EQ(few.b_section.size(), 6000u);
  expect_add_beams_values(few);
  // every beam its own length, more than an index holds: one section per beam
  Model many;
  const int n = static_cast<int>(Model::kMaxSharedSections) + 100;
  for (int p = 0; p < 2 * n; ++p) many.add_particle(p % 2 ? 0.004 + 1e-9 * (p / 2) : 0.0, 0.01 * (p / 2), 0.002, 7845, ParticleType::matrix);
  for (int b = 0; b < n; ++b) many.add_beam(2 * b, 2 * b + 1, BeamType::matrix, mat);
  many.finish();
  EXPECT_TRUE(many.b_section.empty());
  EXPECT_EQ(many.sections.size(), static_cast<size_t>(n));
  expect_add_beams_values(many);
  // unsharing keeps every beam's values
  Model unshared = few;
  unshared.unshare_sections();
  EXPECT_TRUE(unshared.b_section.empty());
  EXPECT_EQ(unshared.sections.size(), 6000u);
  expect_add_beams_values(unshared);
}

TEST(BeamKernel, HorizontalBeamMatchesEq3To6) {
  const Model m = one_beam(0);
  const BeamConstants b = constants(m);
  const double l = b.l, s = b.s, beta = b.beta;
  // small deformations: the co-rotational kernel equals the linear Eq. 3-6 to O(strain)
  const double dx = 2e-9, dy = -3e-9, ti = 4e-7, tj = -1e-7;
  const BeamForces f = beam_forces(b, dx, dy, ti, tj);
  const double N = b.alpha * dx;                                                          // Eq. 3
  const double Q = 6 * s / ((1 + beta) * l) * (ti + tj) - 12 * s / ((1 + beta) * l * l) * dy;  // Eq. 4
  const double Mi = (4 + beta) * s / (1 + beta) * ti + (2 - beta) * s / (1 + beta) * tj -
                    6 * s / ((1 + beta) * l) * dy;                                          // Eq. 5
  const double Mj = (2 - beta) * s / (1 + beta) * ti + (4 + beta) * s / (1 + beta) * tj -
                    6 * s / ((1 + beta) * l) * dy;                                          // Eq. 6
  EXPECT_NEAR(f.N, N, 1e-6 * std::abs(N));
  EXPECT_NEAR(f.Q, Q, 1e-6 * std::abs(Q));
  EXPECT_NEAR(f.M_i, Mi, 1e-6 * std::abs(Mi));
  EXPECT_NEAR(f.M_j, Mj, 1e-6 * std::abs(Mj));
  // forces on the particles: i pulled by N, pushed by -Q; moments resist
  EXPECT_NEAR(f.fx, N, 1e-6 * std::abs(N) + 1e-9 * std::abs(Q));
  EXPECT_NEAR(f.fy, -Q, 1e-6 * std::abs(Q) + 1e-9 * std::abs(N));
  EXPECT_DOUBLE_EQ(f.tau_i, -f.M_i);
  EXPECT_DOUBLE_EQ(f.tau_j, -f.M_j);
  // moment balance about i: tau_i + tau_j + (x_j - x_i) x F_j = 0
  const double Fjx = -f.fx, Fjy = -f.fy;
  EXPECT_NEAR(f.tau_i + f.tau_j + ((l + dx) * Fjy - dy * Fjx), 0.0, 1e-12 * std::abs(f.M_i));
}

TEST(BeamKernel, AnyOrientationByRotatingThePair) {
  const Model h = one_beam(0);
  const double dx = 3e-7, dy = 2e-7, ti = 1e-4, tj = -2e-4;
  const BeamForces ref = beam_forces(constants(h), dx, dy, ti, tj);
  for (double phi : {0.3, 1.0471975511965976, 2.0, -2.5, 3.1}) {
    const Model r = one_beam(phi);
    const double c = std::cos(phi), s = std::sin(phi);
    const BeamForces f = beam_forces(constants(r), c * dx - s * dy, s * dx + c * dy, ti + 0.0, tj);
    EXPECT_NEAR(f.N, ref.N, 1e-9 * std::abs(ref.N)) << phi;
    EXPECT_NEAR(f.Q, ref.Q, 1e-9 * std::abs(ref.Q)) << phi;
    EXPECT_NEAR(f.M_i, ref.M_i, 1e-9 * std::abs(ref.M_i)) << phi;
    EXPECT_NEAR(f.M_j, ref.M_j, 1e-9 * std::abs(ref.M_j)) << phi;
    EXPECT_NEAR(f.fx, c * ref.fx - s * ref.fy, 1e-9 * std::hypot(ref.fx, ref.fy)) << phi;
    EXPECT_NEAR(f.fy, s * ref.fx + c * ref.fy, 1e-9 * std::hypot(ref.fx, ref.fy)) << phi;
  }
}

TEST(BeamKernel, RigidMotionGivesNoForce) {
  const Model m = one_beam(0.7);
  const BeamConstants b = constants(m);
  const double scale = b.alpha * b.l;  // force of a 100% strain
  // translation: any u_i = u_j gives du = 0
  const BeamForces t = beam_forces(b, 0, 0, 0, 0);
  EXPECT_EQ(t.N, 0);
  EXPECT_EQ(t.Q, 0);
  // rotation of the pair by a about particle i, however large, with both discs turning by a
  for (double a : {1e-6, 0.3, 2.0, -3.0, 7.0, 100.0}) {
    const double c = std::cos(a), s = std::sin(a);
    const double dux = (c - 1) * b.dx0 - s * b.dy0, duy = s * b.dx0 + (c - 1) * b.dy0;
    const BeamForces f = beam_forces(b, dux, duy, a, a);
    EXPECT_LT(std::abs(f.fx) + std::abs(f.fy), 1e-9 * scale) << a;
    EXPECT_LT(std::abs(f.tau_i) + std::abs(f.tau_j), 1e-9 * scale * b.l) << a;
  }
}

TEST(BeamKernel, StiffnessIsSymmetricAndMatchesTheKernel) {
  const Model m = one_beam(0.4);
  const BeamConstants b = constants(m);
  const auto K = beam_element_stiffness(m, 0);
  EXPECT_LT((K - K.transpose()).norm(), 1e-12 * K.norm());
  // -dF/du by central differences of the kernel equals K
  auto forces = [&](const double u[6]) {
    const BeamForces f = beam_forces(b, u[3] - u[0], u[4] - u[1], u[2], u[5]);
    return std::array<double, 6>{f.fx, f.fy, f.tau_i, -f.fx, -f.fy, f.tau_j};
  };
  Eigen::Matrix<double, 6, 6> J;
  for (int c = 0; c < 6; ++c) {
    const double h = c % 3 == 2 ? 1e-7 : 1e-7 * b.l;
    double up[6] = {0}, um[6] = {0};
    up[c] = h, um[c] = -h;
    const auto fp = forces(up), fm = forces(um);
    for (int r = 0; r < 6; ++r) J(r, c) = -(fp[r] - fm[r]) / (2 * h);
  }
  EXPECT_LT((J - K).norm(), 1e-6 * K.norm());
}

TEST(BeamKernel, ForceIsMinusTheEnergyGradient) {
  const Model m = one_beam(-1.1);
  const BeamConstants b = constants(m);
  const double u0[6] = {1e-5, -2e-5, 0.01, 3e-5, 4e-5, -0.02};  // a finite deformation
  auto energy = [&](const double u[6]) { return beam_energy(b, u[3] - u[0], u[4] - u[1], u[2], u[5]); };
  const BeamForces f = beam_forces(b, u0[3] - u0[0], u0[4] - u0[1], u0[2], u0[5]);
  const double analytic[6] = {f.fx, f.fy, f.tau_i, -f.fx, -f.fy, f.tau_j};
  for (int c = 0; c < 6; ++c) {
    const double h = c % 3 == 2 ? 1e-8 : 1e-8 * b.l;
    double up[6], um[6];
    std::copy(u0, u0 + 6, up);
    std::copy(u0, u0 + 6, um);
    up[c] += h, um[c] -= h;
    const double g = -(energy(up) - energy(um)) / (2 * h);
    EXPECT_NEAR(analytic[c], g, 1e-5 * std::max(std::abs(g), 1e-3 * b.alpha * b.l * 1e-5)) << c;
  }
}

// chord_rotation_series gives libm's atan2 to the bit wherever it says `exact`, and says it for
// nearly every chord of a loaded lattice. Samples: chords of the six lattice directions turned by
// 1e-12 to 1e-2 rad and stretched by up to 1e-3; (y, x) over 200 binades, either sign of x; and the
// edges (zeros, the range's ends, results at powers of two).
TEST(BeamKernel, ChordRotationSeriesIsLibmsAtan2ToTheBit) {
  Rng rng(7);
  auto uniform = [&rng] { return rng.uniform(-1.0, 1.0); };
  long mismatches = 0, declined_small = 0, small = 0, exact_count = 0;
  auto check = [&](double y, double x) {
    bool exact;
    const double r = chord_rotation_series(y, x, exact);
    if (!exact) return;
    ++exact_count;
    if (std::bit_cast<uint64_t>(r) != std::bit_cast<uint64_t>(std::atan2(y, x))) {
      if (++mismatches < 5) ADD_FAILURE() << std::hexfloat << "y " << y << " x " << x << ": " << r << " against " << std::atan2(y, x);
    }
  };
  const double l = 0.005;
  for (int n = 0; n < 1000000; ++n) {
    const double dir = (n % 6) * std::numbers::pi / 3, turn = uniform() * std::pow(10.0, -12 + 10 * (0.5 + 0.5 * uniform()));
    const double dx0 = l * std::cos(dir), dy0 = l * std::sin(dir), L = l * (1 + 1e-3 * uniform());
    const double dx = L * std::cos(dir + turn), dy = L * std::sin(dir + turn);
    const double y = dx0 * dy - dy0 * dx, x = dx0 * dx + dy0 * dy;
    bool exact;
    chord_rotation_series(y, x, exact);
    ++small;
    declined_small += !exact;
    check(y, x);
  }
  for (int n = 0; n < 1000000; ++n) {
    const double x = std::ldexp(1 + uniform(), static_cast<int>(100 * uniform())) * (n % 10 == 0 ? -1 : 1);
    check(x * std::ldexp(1 + uniform(), static_cast<int>(-1 - 40 * (0.5 + 0.5 * uniform()))) * (uniform() > 0 ? 1 : -1), x);
  }
  for (double x : {1.0, 2.5e-5, 0x1p-299, 0x1p299, -1.0})
    for (double t : {0.0, -0.0, 0x1p-8, -0x1p-8, 0x1.fffffffffffffp-9, 0x1p-300, 0x1p-9, 0x1p-20, 0x1.0000000000001p-20, 1e-300})
      check(t * x, x);
  // atan2(+-0, x > 0) is +-0 with its sign
  bool exact;
  EXPECT_TRUE(std::signbit(chord_rotation_series(-0.0, 1.0, exact)));
  EXPECT_TRUE(exact);
  EXPECT_EQ(mismatches, 0);
  EXPECT_GT(exact_count, 1000000);
  // the lattice's chords: declined only where they turned past 2^-8 (about 1/5 of these
  // samples, spread over 10 decades up to 1e-2) or the rounding is too close to call (~0.2 %)
  std::printf("  lattice chords: %.2f %% declined\n", 100.0 * declined_small / small);
  EXPECT_LT(declined_small, small / 4);
}

}  // namespace
}  // namespace bp2d
