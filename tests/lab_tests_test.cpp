// SPDX-License-Identifier: MIT
// Tests for engine/setup/lab_tests.cpp and engine/step/loading.cpp: each laboratory test's boundary
// conditions against a closed form in its elastic range (direct tension: the lattice's modulus;
// Brazilian: the disc's centre stress 2P/(pi D t)), a cyclic history returning to its targets,
// and the case keys' refusals.
#include "engine/setup/lab_tests.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/step/beams.h"
#include "engine/step/loading.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

// Loaded at a crawl (ramped), then held until the lattice stops moving: the static answer.
void load_and_settle(Simulation& sim, double displacement) {
  while (sim.state().platen_displacement < displacement) sim.step();
  sim.hold_platen();
  for (int k = 0; k < 200000; ++k) {
    sim.step();
    if (k % 1000 == 999 && sim.state().kinetic_energy(sim.model()) < 1e-12 * std::abs(sim.state().load) * displacement) break;
  }
}

CaseSpec elastic(TestType test, double width, double height) {
  CaseSpec c;
  c.loading.test = test;
  c.specimen.width = width;
  c.specimen.height = height;
  c.failure.enabled = false;
  c.loading.velocity = 0.01;
  c.loading.ramp_time = 1e-3;
  c.solver.dt = 1e-6;
  return c;
}

// Glued end rows pulled apart: load over the section against strain over the glued rows' centre
// distance is the hexagonal lattice's modulus E = 2 sqrt3 kn (kn + kt) / ((3 kn + kt) d).
// Tolerance 5 %: the free side columns carry less (the static solver's homogenisation test
// finds the lattice 3.2 % softer at 32 particles across), the glued rows' held Poisson
// contraction a little more.
TEST(LabTests, DirectTensionModulusIsTheLatticeClosedForm) {
  const CaseSpec c = elastic(TestType::tension, 0.16, 0.16);
  Simulation sim(build_specimen(c), c);
  const Model& m = sim.model();
  ASSERT_FALSE(m.grip_top.empty());
  EXPECT_EQ(m.grip_bottom.size(), 32u);  // both end rows, whole (the top one shifted, a disc short)
  EXPECT_EQ(m.grip_top.size(), 31u);
  load_and_settle(sim, 2e-5);
  const State& s = sim.state();
  const double d = s.platen_displacement;
  const double kn = m.beam_alpha(0), kt = 12 * m.beam_s(0) / ((1 + m.beam_beta(0)) * m.beam_length(0) * m.beam_length(0));
  const double E = 2 * std::sqrt(3.0) * kn * (kn + kt) / ((3 * kn + kt) * m.thickness);
  const double measured = s.load / (m.nominal_width * m.thickness) / (d / m.nominal_height);
  std::printf("  tension: E = %.3f GPa, closed form %.3f GPa (%+.2f %%); grips %.1f N and %.1f N\n", measured / 1e9,
              E / 1e9, 100 * (measured / E - 1), s.load, s.load_bottom);
  EXPECT_NEAR(measured / E, 1.0, 0.05);
  EXPECT_NEAR(s.load_bottom / s.load, 1.0, 1e-3);  // at rest the two grips carry the same
  // the top row moved with its grip, the bottom row stayed
  for (int p : m.grip_top) EXPECT_EQ(s.uy[p], d);
  for (int p : m.grip_bottom) EXPECT_EQ(s.uy[p], 0.0);
}

// The disc between flat platens: along its loaded diameter sigma_xx = 2P/(pi D t), tension
// (Hertz's point loads; the disc's poles are one particle each). Measured from the beams that
// cross the vertical diameter over its central half: per row pitch p one horizontal and one
// inclined beam cross, so sigma_xx t p is the mean force of the one plus the other's. The
// lattice converges on it as the disc grows (+10.7 % at 21 particles across, +5.2 % at 41: the
// poles are single discs, not lines, and the stress is uniform along the diameter only in the
// continuum): the error must fall, and be within 7 % at 41.
double brazilian_centre_error(double side) {
  const CaseSpec c = elastic(TestType::brazilian, side, side);
  Simulation sim(build_specimen(c), c);
  const Model& m = sim.model();
  const Disc disc = brazilian_disc(c);
  for (int p = 0; p < m.np(); ++p)
    EXPECT_LE(std::hypot(m.p_x0[p] - disc.cx, m.p_y0[p] - disc.cy) + m.p_radius[p], 0.5 * disc.diameter * (1 + 1e-9));
  const double d = 2e-5;
  load_and_settle(sim, d);
  const State& s = sim.state();
  // the cut a quarter diameter off the centre, so that no particle centre lies on it
  const double cut = disc.cx + 0.25 * c.specimen.particle_diameter;
  const double pitch = 0.5 * std::sqrt(3.0) * c.specimen.particle_diameter;
  double level = 0, inclined = 0;
  int n_level = 0, n_inclined = 0;
  for (int b = 0; b < m.nb(); ++b) {
    const int i = m.b_i[b], j = m.b_j[b];
    const double xi = m.p_x0[i], xj = m.p_x0[j], ym = 0.5 * (m.p_y0[i] + m.p_y0[j]);
    if ((xi - cut) * (xj - cut) >= 0 || std::abs(ym - disc.cy) > 0.25 * disc.diameter) continue;
    const BeamForces f = beam_forces(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j]);
    const double pull = xi < xj ? f.fx : -f.fx;  // on the left end: tension positive
    if (std::abs(m.beam_dy0(b)) < 1e-9) level += pull, ++n_level;
    else inclined += pull, ++n_inclined;
  }
  EXPECT_GT(n_level, 5);
  EXPECT_GT(n_inclined, 5);
  const double sigma = (level / std::max(1, n_level) + inclined / std::max(1, n_inclined)) / (pitch * m.thickness);
  const double closed = 2 * s.load / (std::numbers::pi * disc.diameter * m.thickness);
  std::printf("  brazilian, D = %.1f mm: centre sigma_xx = %.4f MPa, 2P/(pi D t) = %.4f MPa (%+.2f %%) at P = %.1f N\n",
              disc.diameter * 1e3, sigma / 1e6, closed / 1e6, 100 * (sigma / closed - 1), s.load);
  // the curve's stress is the splitting stress
  EXPECT_NEAR(s.load / (m.nominal_width * m.thickness), closed, 1e-9 * closed);
  return sigma / closed - 1;
}

// A random packing's end rows, glued to the grips: every disc whose edge lies on the specimen's
// end, whatever its size (by the centre, the rows held only the smallest few: 2 of the 13 discs on
// the edge, and the meso tension test broke at its grips at 1.5 MPa), and together they span the
// width.
TEST(LabTests, TensionGripsHoldEveryDiscOnARandomPackingsEnds) {
  const CaseSpec c = test::spec_from(R"({"specimen": {"packing": "random", "diameter_spread": 0.3},
                                         "loading": {"test": "tension"}})");
  const Model m = build_specimen(c);
  auto check_end = [&](const std::vector<int32_t>& grip, bool bottom) {
    std::vector<char> glued(m.np(), 0);
    for (int p : grip) glued[p] = 1;
    int on_edge = 0;
    double covered = 0;
    for (int p = 0; p < m.np(); ++p) {
      const double gap = bottom ? m.p_y0[p] - m.p_radius[p] - m.bottom : m.top - (m.p_y0[p] + m.p_radius[p]);
      if (gap > 1e-9 * m.nominal_width) continue;
      ++on_edge;
      EXPECT_TRUE(glued[p]) << (bottom ? "bottom" : "top") << " disc " << p << " touches the end but is not glued";
    }
    for (int p : grip) covered += 2 * m.p_radius[p];
    EXPECT_GE(on_edge, 8);
    EXPECT_GT(covered, 0.8 * (m.right - m.left)) << (bottom ? "bottom" : "top");
  };
  check_end(m.grip_bottom, true);
  check_end(m.grip_top, false);
}

TEST(LabTests, BrazilianDiscCentreStressIsTwoPOverPiDt) {
  const double small = brazilian_centre_error(0.1), large = brazilian_centre_error(0.2);
  EXPECT_LT(std::abs(large), std::abs(small));
  EXPECT_LT(std::abs(large), 0.07);
}

// Three-point bending of an unnotched beam (300 x 60 mm, 290 mm span): the mid-span deflection
// at the neutral axis (the loading point's local indentation left out) against Timoshenko's
// P L^3 / (48 E I) + P L / (4 kappa G A), with the lattice's E and nu (G = E / (2 (1 + nu)),
// kappa = 5/6) and the depth of 13 rows of pitch sqrt3/2 d (measured +3.6 %). Tolerance 10 %: point supports and
// load on single particles, and a beam only 4.8 depths long.
// The mid-span deflection at the neutral axis over Timoshenko's at the beam's load and span.
double deflection_over_timoshenko(const Simulation& sim, const CaseSpec& c) {
  const Model& m = sim.model();
  const State& s = sim.state();
  // the particle nearest the centre of the beam
  const double cx = 0.5 * (m.left + m.right), cy = 0.5 * (m.bottom + m.top);
  int centre = 0;
  for (int p = 0; p < m.np(); ++p)
    if (std::hypot(m.p_x0[p] - cx, m.p_y0[p] - cy) < std::hypot(m.p_x0[centre] - cx, m.p_y0[centre] - cy)) centre = p;
  const double w = -s.uy[centre];
  const double kn = m.beam_alpha(0), kt = 12 * m.beam_s(0) / ((1 + m.beam_beta(0)) * m.beam_length(0) * m.beam_length(0));
  const double E = 2 * std::sqrt(3.0) * kn * (kn + kt) / ((3 * kn + kt) * m.thickness), nu = (kn - kt) / (3 * kn + kt);
  const double L = m.span_used;
  const double rows = std::round((m.top - m.bottom - c.specimen.particle_diameter) / (0.5 * std::sqrt(3.0) * c.specimen.particle_diameter)) + 1;
  const double h = rows * 0.5 * std::sqrt(3.0) * c.specimen.particle_diameter;
  const double I = m.thickness * h * h * h / 12, A = m.thickness * h, G = E / (2 * (1 + nu));
  const double closed = s.load * L * L * L / (48 * E * I) + s.load * L / (4 * (5.0 / 6.0) * G * A);
  std::printf("  bending: mid-span deflection %.4g m, Timoshenko %.4g m (%+.2f %%) at P = %.1f N, L = %.3f m, h = %.4f m\n",
              w, closed, 100 * (w / closed - 1), s.load, L, h);
  return w / closed;
}

TEST(LabTests, ThreePointBendingStiffnessIsTimoshenkos) {
  CaseSpec c = elastic(TestType::bending, 0.3, 0.06);
  c.loading.span = 0.29;
  Simulation sim(build_specimen(c), c);
  const Model& m = sim.model();
  ASSERT_EQ(m.grip_bottom.size(), 2u);
  ASSERT_EQ(m.grip_top.size(), 1u);
  EXPECT_NEAR(m.span_used, m.p_x0[m.grip_bottom[1]] - m.p_x0[m.grip_bottom[0]], 1e-15);
  load_and_settle(sim, 2e-5);
  EXPECT_NEAR(deflection_over_timoshenko(sim, c), 1.0, 0.10);
  const State& s = sim.state();
  EXPECT_NEAR(s.load_bottom / s.load, 1.0, 1e-3);  // the supports carry the load
  EXPECT_GT(cmod(m, s), 0);  // the bottom fibre stretches: the mouth opens
}

// Bearing plates (loading.bearing_strip_width): the loading point the top row's particles within
// half the width of the mid-span, held in y and pushed down together; each support the bottom
// row's within half the width of its place, held in y as a plate that turns (the pin's particles
// held in x too); the span between the plates' centres. The beam's deflection stays
// Timoshenko's within the point-loaded test's 10 % (plates held flat: 14 % under it), the
// supports carry the load, and the plates tilt with the beam's ends (down toward the mid-span).
TEST(LabTests, BendingOnBearingPlatesSpreadsTheLoadAndTheSupportsTurn) {
  CaseSpec c = elastic(TestType::bending, 0.3, 0.06);
  c.loading.span = 0.29;
  c.loading.bearing_strip_width = 0.015;
  Simulation sim(build_specimen(c), c);
  const Model& m = sim.model();
  const double mid = 0.5 * c.specimen.width;
  ASSERT_EQ(m.support_plates.size(), 2u);
  EXPECT_EQ(m.support_plates[0].size(), 3u);
  EXPECT_EQ(m.support_plates[1].size(), 3u);
  EXPECT_EQ(m.grip_bottom.size(), 6u);
  int pinned_x = 0;
  for (int p : m.grip_bottom) {
    EXPECT_TRUE(m.p_fixed[p] & kFixY);
    pinned_x += (m.p_fixed[p] & kFixX) != 0;
  }
  EXPECT_EQ(pinned_x, 3);  // the pin's particles hold the beam in x, the roller's do not: no arch
  EXPECT_GE(m.grip_top.size(), 3u);
  for (int p : m.grip_top) {
    EXPECT_LE(std::abs(m.p_x0[p] - mid), 0.0075 + 1e-12);
    EXPECT_TRUE(m.p_fixed[p] & kFixY);
    EXPECT_FALSE(m.p_fixed[p] & kFixX);
  }
  double x[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    for (int p : m.support_plates[k]) x[k] += m.p_x0[p];
    x[k] /= double(m.support_plates[k].size());
  }
  EXPECT_NEAR(m.span_used, x[1] - x[0], 1e-12);
  load_and_settle(sim, 2e-5);
  const State& s = sim.state();
  EXPECT_NEAR(deflection_over_timoshenko(sim, c), 1.0, 0.10);
  EXPECT_NEAR(s.load_bottom / s.load, 1.0, 1e-3);
  for (int p : m.grip_top) EXPECT_NEAR(s.uy[p], s.uy[m.grip_top[0]], 1e-15);  // the loading plate moves as one
  for (int k = 0; k < 2; ++k) {
    // each plate's particles on a line through its centre, falling toward the mid-span
    const auto& plate = m.support_plates[k];
    double sum = 0, inner = 0;
    for (int p : plate) sum += s.uy[p], inner += (m.p_x0[p] - x[k]) * s.uy[p];
    EXPECT_NEAR(sum, 0.0, 1e-12 * std::abs(s.uy[m.grip_top[0]]) + 1e-18);
    EXPECT_LT(k == 0 ? inner : -inner, 0.0) << "plate " << k;
  }
}

// A history of targets is visited in turn: the platen lands on each exactly, turns, and the run
// ends on the last.
TEST(LabTests, CyclicHistoryReturnsToItsTargets) {
  CaseSpec c = test::spec_from(test::kSmall);
  c.loading.max_displacement = 6e-5;
  c.loading.history = {3e-5, 1e-5, 5e-5, 0.0, 6e-5};
  EXPECT_NEAR(loading_travel(c.loading), 3e-5 + 2e-5 + 4e-5 + 5e-5 + 6e-5, 1e-18);
  Simulation sim(build_specimen(c), c);
  State& s = sim.state();
  std::vector<double> turns;
  int leg = 0;
  double lowest_after_first = INFINITY;
  while (!history_done(c.loading, s) && s.step < 100000) {
    sim.step();
    if (leg == 1) lowest_after_first = std::min(lowest_after_first, s.platen_displacement);
    if (s.history_leg != leg) turns.push_back(s.platen_displacement), leg = s.history_leg;
  }
  ASSERT_EQ(turns.size(), c.loading.history.size());
  for (size_t k = 0; k < turns.size(); ++k) EXPECT_EQ(turns[k], c.loading.history[k]) << k;
  EXPECT_EQ(lowest_after_first, 1e-5);  // unloaded to the target, not past it
  EXPECT_NEAR(s.platen_travel, loading_travel(c.loading), 1e-12);
  const double at_end = s.platen_displacement;
  sim.step();
  EXPECT_EQ(s.platen_displacement, at_end);  // done: the platen stays
}

// The hexagonal lattice's closed forms: kn, kt of its beams (as in the tension test above), its
// modulus and Poisson's ratio nu = (kn - kt) / (3 kn + kt).
struct LatticeElastic {
  double E, nu;
};
LatticeElastic lattice_elastic(const Model& m) {
  const double kn = m.beam_alpha(0), kt = 12 * m.beam_s(0) / ((1 + m.beam_beta(0)) * m.beam_length(0) * m.beam_length(0));
  return {2 * std::sqrt(3.0) * kn * (kn + kt) / ((3 * kn + kt) * m.thickness), (kn - kt) / (3 * kn + kt)};
}

// the mean displacement of the particles whose rest centre is within a quarter radius of the
// extreme one in x (axis 0) or y (axis 1), lowest (side -1) or highest (side +1)
double edge_displacement(const Model& m, const State& s, int axis, int side, double* at) {
  const std::vector<double>& q = axis == 0 ? m.p_x0 : m.p_y0;
  const std::vector<double>& u = axis == 0 ? s.ux : s.uy;
  double extreme = side < 0 ? INFINITY : -INFINITY;
  for (double v : q) extreme = side < 0 ? std::min(extreme, v) : std::max(extreme, v);
  double sum = 0;
  int n = 0;
  for (int p = 0; p < m.np(); ++p)
    if (std::abs(q[p] - extreme) < 0.25 * m.p_radius[p]) sum += u[p], ++n;
  *at = extreme;
  return sum / n;
}

CaseSpec elastic_biaxial(double side) {
  CaseSpec c = elastic(TestType::biaxial, side, side);
  c.loading.lateral_restraint = true;  // what the case reader sets for the test
  c.loading.platen_friction = 0;       // free lateral expansion at the platens: the closed form's
  return c;
}

// Side walls servo-held at a constant pressure, the platen loaded and held, the lattice settled
// (failure off): the walls' stress is the target to 0.5 %, and the lattice's strains, from its
// edge rows' and columns' displacements, are the closed form's eps1 = (s1 - nu s2) / E and
// eps2 = (s2 - nu s1) / E to 5 % at 32 particles across (measured +3.1 % and +4.6 %: the
// tension test's allowance for the free edges; at 12 across both are 9-11 % off); the Poisson
// ratio solved from the two, 0.2395 against 0.2531, to 0.02.
TEST(LabTests, BiaxialServoHoldsTheLateralPressureAndTheLatticeAnswersWithItsPoissonRatio) {
  CaseSpec c = elastic_biaxial(0.16);
  c.loading.lateral_pressure = 2e6;
  Simulation sim(build_specimen(c), c);
  const Model& m = sim.model();
  ASSERT_TRUE(m.lateral_columns);
  load_and_settle(sim, 2e-5);
  const State& s = sim.state();
  const double sigma1 = s.load / (m.nominal_width * m.thickness), sigma2 = lateral_stress(m, s);
  double x_left, x_right, y_bottom, y_top;
  const double u_left = edge_displacement(m, s, 0, -1, &x_left), u_right = edge_displacement(m, s, 0, 1, &x_right);
  const double u_bottom = edge_displacement(m, s, 1, -1, &y_bottom), u_top = edge_displacement(m, s, 1, 1, &y_top);
  const double eps1 = -(u_top - u_bottom) / (y_top - y_bottom), eps2 = -(u_right - u_left) / (x_right - x_left);
  const LatticeElastic L = lattice_elastic(m);
  const double eps1_closed = (sigma1 - L.nu * sigma2) / L.E, eps2_closed = (sigma2 - L.nu * sigma1) / L.E;
  // the lattice's own Poisson ratio and modulus from the two strains under the two stresses
  const double nu = (eps1 * sigma2 - eps2 * sigma1) / (eps1 * sigma1 - eps2 * sigma2), E = (sigma1 - nu * sigma2) / eps1;
  std::printf("  measured nu = %.4f (closed %.4f), E = %.3f GPa (closed %.3f)\n", nu, L.nu, E / 1e9, L.E / 1e9);
  std::printf("  biaxial, p = %.2f MPa: sigma2 = %.4f MPa, sigma1 = %.3f MPa; E = %.2f GPa, nu = %.3f; eps1 %.4g "
              "(closed %.4g, %+.2f %%), eps2 %.4g (closed %.4g, %+.2f %%); walls' strain %.4g, %d + %d contacts\n",
              c.loading.lateral_pressure / 1e6, sigma2 / 1e6, sigma1 / 1e6, L.E / 1e9, L.nu, eps1, eps1_closed,
              100 * (eps1 / eps1_closed - 1), eps2, eps2_closed, 100 * (eps2 / eps2_closed - 1), lateral_strain(m, s),
              s.side_contacts[0], s.side_contacts[1]);
  EXPECT_NEAR(sigma2 / c.loading.lateral_pressure, 1.0, 5e-3);
  EXPECT_NEAR(s.side_load[0] / s.side_load[1], 1.0, 5e-3);  // both walls hold it
  EXPECT_NEAR(eps1 / eps1_closed, 1.0, 0.05);
  EXPECT_NEAR(eps2 / eps2_closed, 1.0, 0.05);
  EXPECT_NEAR(nu, L.nu, 0.02);
  EXPECT_GT(lateral_strain(m, s), eps2);  // the walls' travel also holds their contacts' overlap
}

// Proportional loading sigma2 = k sigma1: settled, the walls hold k times the axial stress, to
// 0.5 %; while loading they follow it (the servo lags the moving platen by little).
TEST(LabTests, BiaxialProportionalLoadingHoldsKTimesTheAxialStress) {
  CaseSpec c = elastic_biaxial(0.06);
  c.loading.lateral_ratio = 0.5;
  Simulation sim(build_specimen(c), c);
  const Model& m = sim.model();
  const State& s = sim.state();
  double worst_while_loading = 0;
  while (s.platen_displacement < 2e-5) {
    sim.step();
    const double sigma1 = s.load / (m.nominal_width * m.thickness);
    if (s.platen_displacement > 1e-5)
      worst_while_loading = std::max(worst_while_loading, std::abs(lateral_stress(m, s) / sigma1 - 0.5));
  }
  load_and_settle(sim, 2e-5);
  const double ratio = lateral_stress(m, s) / (s.load / (m.nominal_width * m.thickness));
  std::printf("  biaxial, k = 0.5: settled sigma2 / sigma1 = %.5f; while loading off by at most %.4f\n", ratio,
              worst_while_loading);
  EXPECT_NEAR(ratio, 0.5, 0.5 * 5e-3);
  EXPECT_LT(worst_while_loading, 0.05);
}

// The shipped case from the command line, to a fifth of its travel: curve.csv has the lateral
// columns, and the walls hold sigma2 = sigma1 (k = 1) on its rows past the start.
TEST(LabTests, BiaxialCaseRunsFromTheCommandLineWithItsLateralColumns) {
  test::TestDir dir("biaxial_cli");
  const test::CliRun r = test::cli({std::string(BP2D_SOURCE_DIR) + "/cases/biaxial.json", "--out", dir.str() + "/out",
                                    "--quiet", "--set", "output.frames=0", "--set", "loading.max_displacement=2.4e-4"});
  ASSERT_EQ(r.code, 0) << r.err;
  std::istringstream curve(test::read_file(dir.str() + "/out/curve.csv"));
  std::string line;
  std::getline(curve, line);
  EXPECT_EQ(line, "step,time_s,displacement_m,load_N,stress_Pa,broken_beams,kinetic_energy_J,lateral_stress_Pa,lateral_strain");
  int rows = 0;
  double last_ratio = 0;
  while (std::getline(curve, line)) {
    std::vector<double> v;
    std::istringstream cells(line);
    for (std::string cell; std::getline(cells, cell, ',');) v.push_back(std::stod(cell));
    ASSERT_EQ(v.size(), 9u) << line;
    if (v[4] > 1e6) last_ratio = v[7] / v[4], ++rows;
  }
  EXPECT_GT(rows, 10);
  EXPECT_NEAR(last_ratio, 1.0, 0.05);
}

// The failure peak stress of a case as the run reports it (the largest load before the first 10 %
// fall with beams broken, dynamic_run.cpp's failure_peak) [Pa], or 0 if the load never falls
// within `travel` [m]. Rows every 10 steps, as curve_every.
double failure_peak_stress(CaseSpec c, double travel) {
  Simulation sim(build_specimen(c), c);
  const Model& m = sim.model();
  const State& s = sim.state();
  double best = 0;
  while (s.platen_displacement < travel) {
    for (int k = 0; k < 10; ++k) sim.step();
    const double stress = s.load / (m.nominal_width * m.thickness);
    best = std::max(best, stress);
    if (s.broken_beams > 0 && stress < 0.9 * best) return best;
  }
  return 0;
}

// Biaxial with sigma2 = 0 x sigma1 is the uniaxial test: its side walls hold nothing. Before
// issue 27 their servo retreated at most at the platen's speed and lagged a dilating broken
// specimen, confining it: no failure peak, 90 (84-103) MPa at 1.2 mm. Over seeds 1-3 on the
// laboratory material (cases/biaxial.json): every run has a failure peak and their median lies
// within the uniaxial cube's range over the same seeds (measured 29.0, 32.3, 28.8 MPa against
// 29.3, 32.5, 29.0 MPa). The pressure 0 is the same walls.
TEST(LabTests, BiaxialAtLateralRatioZeroIsTheUniaxialCube) {
  const nlohmann::json base = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/biaxial.json");
  std::vector<double> biaxial, cube;
  for (int seed = 1; seed <= 3; ++seed) {
    nlohmann::json j = base;
    j["seed"] = seed;
    j["loading"]["lateral_ratio"] = 0;
    biaxial.push_back(failure_peak_stress(parse_case(j), 6e-4));
    j["loading"].erase("lateral_ratio");
    j["loading"]["test"] = "compression";
    cube.push_back(failure_peak_stress(parse_case(j), 6e-4));
    std::printf("  seed %d: biaxial k = 0 failure peak %.2f MPa, uniaxial %.2f MPa\n", seed, biaxial.back() / 1e6,
                cube.back() / 1e6);
  }
  for (double b : biaxial) EXPECT_GT(b, 0) << "a biaxial run at k = 0 has no failure peak";
  std::vector<double> sorted = biaxial;
  std::sort(sorted.begin(), sorted.end());
  const auto [lo, hi] = std::minmax_element(cube.begin(), cube.end());
  EXPECT_GE(sorted[1], *lo);
  EXPECT_LE(sorted[1], *hi);
  // a constant pressure of 0 is accepted and holds nothing either
  nlohmann::json j = base;
  j["loading"].erase("lateral_ratio");
  j["loading"]["lateral_pressure"] = 0;
  j["loading"]["max_displacement"] = 1e-4;
  CaseSpec c = parse_case(j);
  Simulation sim(build_specimen(c), c);
  double most = 0;
  while (sim.state().platen_displacement < 1e-4) sim.step(), most = std::max(most, std::abs(lateral_stress(sim.model(), sim.state())));
  EXPECT_LT(most, 1e3);  // [Pa]
}

// Bearing strips (ASTM C496, EN 12390-6: D/12 wide): on the 100 mm disc of 5 mm rods the strips
// hold the pole and its two neighbours a row in (centres 2.5 mm off the loaded diameter, within
// the 4.2 mm half-width), top and bottom; none of them lies beneath another; the stress stays
// 2P/(pi D t). Spreading the load, they lift the laboratory material's splitting peak off the
// crushed poles' (seed 1: 2.35 against 1.13 MPa; docs/validation/concrete.md over seeds 1-5):
// here by at least 20 %.
TEST(LabTests, BearingStripsHoldTheParticlesUnderThemAndRaiseTheSplittingPeak) {
  nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/brazilian.json");
  j["loading"]["bearing_strip_width"] = 0.1 / 12;
  const CaseSpec c = parse_case(j);
  const Model m = build_specimen(c);
  const Disc disc = brazilian_disc(c);
  for (int p : m.grip_top) std::printf("  top strip: x %+.4f mm, y %.4f mm\n", (m.p_x0[p] - disc.cx) * 1e3, (m.p_y0[p] - disc.cy) * 1e3);
  for (int p : m.grip_bottom) std::printf("  bottom strip: x %+.4f mm, y %.4f mm\n", (m.p_x0[p] - disc.cx) * 1e3, (m.p_y0[p] - disc.cy) * 1e3);
  ASSERT_EQ(m.grip_top.size(), 3u);
  ASSERT_EQ(m.grip_bottom.size(), 3u);
  for (int p : m.grip_top) {
    EXPECT_LE(std::abs(m.p_x0[p] - disc.cx), 0.5 * c.loading.bearing_strip_width);
    EXPECT_GT(m.p_y0[p], disc.cy);
    EXPECT_EQ(m.p_fixed[p], kFixY);  // free to slide and turn
  }
  for (int p : m.grip_bottom) EXPECT_LT(m.p_y0[p], disc.cy);
  EXPECT_NEAR(m.nominal_width, 0.5 * std::numbers::pi * disc.diameter, 1e-12);
  const double strips = failure_peak_stress(c, 5e-4);
  j["loading"].erase("bearing_strip_width");
  const double flat = failure_peak_stress(parse_case(j), 5e-4);
  std::printf("  brazilian seed 1: failure peak %.3f MPa with strips, %.3f MPa flat\n", strips / 1e6, flat / 1e6);
  EXPECT_GT(flat, 0);
  EXPECT_GT(strips, 1.2 * flat);
}

// The bending supports stand on bottom particles: cases/bending.json asks for 0.29 m, which falls
// between two of them, and gets 0.285 m. summary.json says which (span_used_m) and one warning
// line says so on stderr, with --quiet too; a span that is the particles' own gives no warning.
TEST(LabTests, BendingSpanUsedIsRecordedAndAWarningSaysWhenItDiffers) {
  test::TestDir dir("bending_span");
  const std::string c = std::string(BP2D_SOURCE_DIR) + "/cases/bending.json";
  const std::vector<std::string> quick = {"--quiet", "--set", "output.frames=0", "--set", "output.snapshots=0",
                                          "--set", "loading.max_displacement=1e-6"};
  auto run = [&](const std::string& out, const std::string& span) {
    std::vector<std::string> args = {c, "--out", dir.str() + "/" + out, "--set", "loading.span=" + span};
    args.insert(args.end(), quick.begin(), quick.end());
    return test::cli(args);
  };
  const test::CliRun asked = run("asked", "0.29");
  ASSERT_EQ(asked.code, 0) << asked.err;
  const nlohmann::json s = nlohmann::json::parse(test::read_file(dir.str() + "/asked/summary.json"));
  EXPECT_NEAR(s["span_used_m"].get<double>(), 0.285, 1e-12);
  EXPECT_EQ(asked.err, "bp2d bending: warning: loading.span 0.29 m asked, 0.285 m used: the supports stand on the nearest "
                       "bottom particles (summary.json span_used_m)\n");
  const test::CliRun exact = run("exact", "0.285");
  ASSERT_EQ(exact.code, 0) << exact.err;
  EXPECT_EQ(exact.err, "");
  EXPECT_NEAR(nlohmann::json::parse(test::read_file(dir.str() + "/exact/summary.json"))["span_used_m"].get<double>(), 0.285,
              1e-12);
}

TEST(LabTests, BadTestKeysAreRefusedNamingTheKey) {
  auto refused = [](const std::string& loading, const std::string& solver = "{}") {
    try {
      test::spec_from(R"({"loading": )" + loading + R"(, "solver": )" + solver + "}");
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(refused(R"({"test": "shear"})").find("loading.test: must be one of"), std::string::npos);
  EXPECT_NE(refused(R"({"history": []})").find("loading.history: must be a nonempty list"), std::string::npos);
  EXPECT_NE(refused(R"({"history": [1e-4, -1e-5]})").find("loading.history[1]: must be between 0"), std::string::npos);
  EXPECT_NE(refused(R"({"max_displacement": 1e-3, "history": [2e-3]})").find("loading.history[0]"), std::string::npos);
  EXPECT_NE(refused(R"({"history": [1e-4, 1e-4]})").find("loading.history[1]: repeats"), std::string::npos);
  EXPECT_NE(refused(R"({"test": "tension"})", R"({"type": "static"})").find("loading.test: the static solver"),
            std::string::npos);
  EXPECT_EQ(refused(R"({"test": "brazilian", "history": [1e-4, 0.5e-4]})"), "accepted");
  // biaxial: one servo target, only for that test, with its side walls
  EXPECT_NE(refused(R"({"lateral_pressure": 1e6})").find("loading.lateral_pressure: applies to loading.test \"biaxial\""),
            std::string::npos);
  EXPECT_NE(refused(R"({"test": "bending", "lateral_ratio": 1})").find("loading.lateral_ratio: applies"), std::string::npos);
  EXPECT_NE(refused(R"({"test": "biaxial"})").find("loading.lateral_pressure: is missing"),
            std::string::npos);
  EXPECT_NE(refused(R"({"test": "biaxial", "lateral_pressure": 1e6, "lateral_ratio": 1})").find("loading.lateral_ratio: is given with loading.lateral_pressure"),
            std::string::npos);
  // 0 is accepted: walls that hold nothing (BiaxialAtLateralRatioZeroIsTheUniaxialCube)
  EXPECT_NE(refused(R"({"test": "biaxial", "lateral_pressure": -1})").find("loading.lateral_pressure: must be >= 0"),
            std::string::npos);
  EXPECT_NE(refused(R"({"bearing_strip_width": 0.008})").find("loading.bearing_strip_width: applies to loading.test \"brazilian\""),
            std::string::npos);
  EXPECT_NE(refused(R"({"test": "brazilian", "bearing_strip_width": 1})").find("loading.bearing_strip_width: is not narrower than the disc"),
            std::string::npos);
  EXPECT_NE(refused(R"({"test": "brazilian", "bearing_strip_width": -1})").find("loading.bearing_strip_width: must be >= 0"),
            std::string::npos);
  EXPECT_NE(refused(R"({"test": "biaxial", "lateral_ratio": -1})").find("loading.lateral_ratio: must be >= 0"),
            std::string::npos);
  EXPECT_NE(refused(R"({"test": "biaxial", "lateral_ratio": 1, "lateral_restraint": false})")
                .find("loading.lateral_restraint: is false"),
            std::string::npos);
  EXPECT_NE(refused(R"({"test": "confined", "lateral_ratio": 1})", R"({"type": "static"})").find("loading.test: the static"),
            std::string::npos);
  EXPECT_EQ(refused(R"({"test": "confined", "lateral_pressure": 1e6})"), "accepted");
  // from the command line: one line, exit code 2
  test::TestDir dir("lab");
  test::write_file(dir.str() + "/c.json", R"({"loading": {"test": "torsion"}})");
  const test::CliRun r = test::cli({dir.str() + "/c.json", "--out", dir.str() + "/out"});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find("loading.test"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace bp2d
