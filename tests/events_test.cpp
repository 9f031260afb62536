// SPDX-License-Identifier: MIT
// Tests for engine/io/events.cpp: breaks clustered into acoustic-emission events in space and time
// on a constructed break sequence, the energy magnitude, the moment tensor and moment magnitude of
// breaks with known forces, the force at break recovered after a Simulation step, Aki's b-value
// on a synthetic Gutenberg-Richter catalogue, the clusterer's checkpoint, and the command line's
// events.csv.
#include "engine/io/events.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/step/beams.h"
#include "engine/core/rng.h"
#include "engine/step/simulation.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

constexpr double d = 0.005;  // particle diameter [m]: joins within 3 d = 15 mm

TEST(Events, BreaksClusterInSpaceAndTime) {
  EventClusterer c(d);
  // a crack front: four breaks a diameter apart over 4 steps; far away (20 d) in the same steps
  // a lone one; then, 12 steps after the front's last break, one more on the front's spot
  c.add({{100, 0.000, 0, 1e-3, true}, {100, 0.005, 0, 2e-3, true}}, 1e-4);
  c.add({{102, 0.010, 0, 3e-3, false}, {102, 0.100, 0, 5e-3, false}}, 1.02e-4);
  c.add({{104, 0.012, 0.004, 4e-3, true}}, 1.04e-4);
  EXPECT_TRUE(c.close_before(112).empty());  // the lone break is 10 steps old: still open
  const std::vector<AeEvent> lone = c.close_before(113);
  ASSERT_EQ(lone.size(), 1u);
  EXPECT_EQ(lone[0].id, 1);
  EXPECT_EQ(lone[0].breaks, 1);
  EXPECT_STREQ(lone[0].mode(), "compression");
  EXPECT_TRUE(c.close_before(114).empty());  // the front's last break is 10 steps old
  const std::vector<AeEvent> closed = c.close_before(115);
  ASSERT_EQ(closed.size(), 1u);
  const AeEvent& front = closed[0];
  EXPECT_EQ(front.id, 0);
  EXPECT_EQ(front.breaks, 4);
  EXPECT_EQ(front.first_step, 100);
  EXPECT_EQ(front.last_step, 104);
  EXPECT_DOUBLE_EQ(front.energy, 1e-3 + 2e-3 + 3e-3 + 4e-3);
  EXPECT_NEAR(front.x(), (0.0 + 0.005 + 0.010 + 0.012) / 4, 1e-15);
  EXPECT_STREQ(front.mode(), "tension");  // 3 of 4
  c.add({{116, 0.005, 0, 1e-3, true}}, 1.16e-4);  // the same spot, later: a new event
  const std::vector<AeEvent> last = c.close_all();
  ASSERT_EQ(last.size(), 1u);
  EXPECT_EQ(last[0].id, 2);
  ASSERT_EQ(c.magnitudes().size(), 3u);
  EXPECT_DOUBLE_EQ(c.magnitudes()[1], energy_magnitude(1e-2));  // in closing order: lone, front, last
}

TEST(Events, EnergyMagnitudeIsGutenbergRichters) {
  EXPECT_NEAR(energy_magnitude(std::pow(10.0, 4.8)), 0.0, 1e-12);     // log E = 1.5 M + 4.8
  EXPECT_NEAR(energy_magnitude(std::pow(10.0, 6.3)), 1.0, 1e-12);
  EXPECT_NEAR(energy_magnitude(1e-3) - energy_magnitude(1e-6), 2.0, 1e-12);  // 1000 x: 2 units
}

TEST(Events, MomentMagnitudeIsHanksKanamoris) {
  EXPECT_NEAR(moment_magnitude(std::pow(10.0, 9.1)), 0.0, 1e-12);  // IASPEI: Mw = (2/3)(log10 M0 - 9.1)
  EXPECT_NEAR(moment_magnitude(1.0), -6.0 - 0.2 / 3, 1e-12);
  EXPECT_NEAR(moment_magnitude(1e3) - moment_magnitude(1.0), 2.0, 1e-12);  // 1000 x: 2 units
}

// A beam pulled straight along its axis by s: the force on i is N = alpha s towards j, the
// chord l + s, so M = diag(N (l + s), 0) and M0 = N (l + s) / sqrt 2. Rotated by any angle the
// tensor rotates and M0 stays. Sheared instead (end rotations only, no stretch): f on i is
// Q (ey, -ex) with Q = (M_i + M_j) / L, M = (L Q / 2)(e n + n e), M0 = L |Q| / 2.
TEST(Events, BreakMomentOfAKnownForce) {
  const double l = 0.005, stretch = 2e-6;
  for (double angle : {0.0, 0.6, 2.0}) {
    const Model m = test::chain(2, l, angle, Material{});
    const double ex = std::cos(angle), ey = std::sin(angle);
    const MomentTensor t = beam_break_moment(m, 0, stretch * ex, stretch * ey, 0, 0);
    const double N = m.beam_alpha(0) * stretch, L = l + stretch;
    EXPECT_NEAR(t.xx, N * L * ex * ex, 1e-9 * N * L);
    EXPECT_NEAR(t.xy, N * L * ex * ey, 1e-9 * N * L);
    EXPECT_NEAR(t.yy, N * L * ey * ey, 1e-9 * N * L);
    EXPECT_NEAR(scalar_moment(t.xx, t.xy, t.yy), N * L / std::sqrt(2.0), 1e-9 * N * L);
    EXPECT_GT(t.xx + t.yy, 0.0);  // an opening crack: an explosive (positive) trace
    // shear: the same rotation at both ends, the chord fixed
    const double theta = 1e-4;
    const BeamForces f = beam_forces(beam_constants(m, 0), 0, 0, theta, theta);
    const MomentTensor q = beam_break_moment(m, 0, 0, 0, theta, theta);
    EXPECT_NEAR(q.xx + q.yy, 0.0, 1e-9 * std::abs(f.Q) * l);  // no volume change
    EXPECT_NEAR(scalar_moment(q.xx, q.xy, q.yy), l * std::abs(f.Q) / 2, 1e-9 * std::abs(f.Q) * l);
  }
}

// An event of two breaks, tension across x (N1 over L1) and across y (N2 over L2): the tensor is
// diag(N1 L1, N2 L2), M0 = sqrt((N1 L1)^2 + (N2 L2)^2) / sqrt 2, and Mw follows.
TEST(Events, EventMomentIsTheSumOfItsBreaks) {
  EventClusterer c(d);
  const double a = 40.0 * 0.005, b = 25.0 * 0.0049;  // N L [N m]
  const MomentTensor ta = break_moment(0.005, 0, 40.0, 0), tb = break_moment(0, 0.0049, 0, 25.0);
  c.add({{5, 0, 0, 1e-6, true, ta.xx, ta.xy, ta.yy}, {5, 0.005, 0, 1e-6, true, tb.xx, tb.xy, tb.yy}}, 5e-6);
  const std::vector<AeEvent> e = c.close_all();
  ASSERT_EQ(e.size(), 1u);
  const double m0 = std::sqrt((a * a + b * b) / 2);
  EXPECT_NEAR(e[0].moment(), m0, 1e-12 * m0);
  EXPECT_NEAR(e[0].moment_mag(), 2.0 / 3.0 * (std::log10(m0) - 9.1), 1e-12);
  ASSERT_EQ(c.moment_magnitudes().size(), 1u);
  EXPECT_DOUBLE_EQ(c.moment_magnitudes()[0], e[0].moment_mag());
  // opposite tensors cancel: a break and its exact reverse make no moment
  EventClusterer z(d);
  z.add({{5, 0, 0, 1e-6, true, ta.xx, ta.xy, ta.yy}, {5, 0, 0, 1e-6, false, -ta.xx, -ta.xy, -ta.yy}}, 5e-6);
  EXPECT_EQ(z.close_all()[0].moment(), 0.0);
}

// The force at break is the one the beam carried in the force pass that broke it: two discs
// pulled apart; before every step the beam's force from the state as the step starts; after the
// step that breaks it, break_of_step recovers that force's moment tensor from the moved state.
TEST(Events, BreakOfStepRecoversTheBreakingForce) {
  CaseSpec spec;
  spec.loading.velocity = 0;
  spec.solver.damping_kind = DampingKind::none;
  Material mat;
  mat.tensile_strength = 2e6;
  SimulationOptions free;
  free.platens = false;
  Simulation sim(test::chain(2, 0.005, 0.4, mat), spec, free);
  const Model& m = sim.model();
  State& s = sim.state();
  s.vx[1] = 0.3 * std::cos(0.4), s.vy[1] = 0.3 * std::sin(0.4), s.omega[0] = 20;  // apart, and twisting
  MomentTensor before{};
  bool broke = false;
  for (int k = 0; k < 20000 && !broke; ++k) {
    const BeamForces f = beam_forces(beam_constants(m, 0), s.ux[1] - s.ux[0], s.uy[1] - s.uy[0], s.theta[0], s.theta[1]);
    before = break_moment(m.beam_dx0(0) + s.ux[1] - s.ux[0], m.beam_dy0(0) + s.uy[1] - s.uy[0], f.fx, f.fy);
    sim.step();
    broke = !sim.breaks().empty();
  }
  ASSERT_TRUE(broke);
  const Break b = break_of_step(m, s, 0, sim.dt(), sim.break_energies()[0], true);
  const double m0 = scalar_moment(before.xx, before.xy, before.yy);
  EXPECT_GT(m0, 0.0);
  EXPECT_NEAR(b.mxx, before.xx, 1e-9 * m0);
  EXPECT_NEAR(b.mxy, before.xy, 1e-9 * m0);
  EXPECT_NEAR(b.myy, before.yy, 1e-9 * m0);
  EXPECT_NEAR(b.x, 0.5 * (m.p_x0[0] + s.ux[0] + m.p_x0[1] + s.ux[1]), 1e-15);
}

// Magnitudes above M_min exponential with rate b ln 10 are a Gutenberg-Richter catalogue of
// b-value b; Aki's estimate of 4000 of them has a standard error b / sqrt(n) = 1.6 %: 5 % bound.
TEST(Events, AkiBValueOfASyntheticCatalogue) {
  for (double b : {0.7, 1.0, 1.5}) {
    Rng rng(7);
    std::vector<double> m;
    for (int k = 0; k < 4000; ++k) m.push_back(-4.0 - std::log(1.0 - rng.uniform()) / (b * std::log(10.0)));
    const double est = b_value(m);
    std::printf("  b = %.2f: estimated %.3f\n", b, est);
    EXPECT_NEAR(est, b, 0.05 * b);
  }
  EXPECT_EQ(b_value({-4, -3, -2}), 0.0);  // too few events
}

TEST(Events, OpenEventsSurviveACheckpoint) {
  EventClusterer a(d), b(d);
  a.add({{10, 0, 0, 1e-3, true}}, 1e-5);
  a.close_all();
  a.add({{20, 0.1, 0.1, 2e-3, false, 1.5, -0.5, 0.25}, {21, 0.101, 0.1, 3e-3, true, 0.5, 0.25, 2.0}}, 2e-5);
  ByteWriter w;
  a.save(w);
  ByteReader r(w.bytes().data(), w.bytes().size(), "test");
  b.restore(r);
  EXPECT_TRUE(r.done());
  const std::vector<AeEvent> ea = a.close_all(), eb = b.close_all();
  ASSERT_EQ(ea.size(), 1u);
  ASSERT_EQ(eb.size(), 1u);
  EXPECT_EQ(ea[0].id, eb[0].id);
  EXPECT_EQ(ea[0].breaks, eb[0].breaks);
  EXPECT_EQ(ea[0].energy, eb[0].energy);
  EXPECT_EQ(ea[0].moment(), eb[0].moment());
  EXPECT_EQ(a.magnitudes(), b.magnitudes());
  EXPECT_EQ(a.moment_magnitudes(), b.moment_magnitudes());
}

// The cube from the command line: events.csv's events hold every break once, each row's moment
// magnitude is its moment's, and the summary's b-values are Aki's over the moment magnitudes
// (b_value) and the energy magnitudes (b_value_energy).
TEST(Events, CubeRunWritesItsEventsAndBValue) {
  test::TestDir dir("events");
  const std::string out = dir.str() + "/cube";
  const test::CliRun r = test::cli({std::string(BP2D_SOURCE_DIR) + "/cases/cube.json", "--out", out, "--quiet",
                                    "--set", "output.frames=0"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(test::read_file(out + "/summary.json"));
  std::istringstream csv(test::read_file(out + "/events.csv"));
  std::string line;
  std::getline(csv, line);
  EXPECT_EQ(line, "id,step,last_step,time_s,x_m,y_m,breaks,energy_J,magnitude,mode,moment_Nm,moment_magnitude");
  int events = 0, breaks = 0;
  std::vector<double> magnitudes, moment_magnitudes;
  double energy = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 12u) << line;
    ++events;
    breaks += std::stoi(f[6]);
    energy += std::stod(f[7]);
    magnitudes.push_back(std::stod(f[8]));
    const double m0 = std::stod(f[10]);
    EXPECT_GT(m0, 0.0) << line;
    EXPECT_NEAR(std::stod(f[11]), moment_magnitude(m0), 1e-12) << line;
    moment_magnitudes.push_back(std::stod(f[11]));
  }
  EXPECT_EQ(events, s["events"].get<int>());
  EXPECT_EQ(breaks, s["broken_beams"].get<int>());
  EXPECT_NEAR(energy, s["energy_J"]["released"].get<double>(), 1e-9 * energy);
  EXPECT_GT(events, kMinEventsForB);
  EXPECT_LT(events, breaks);  // breaks do cluster
  EXPECT_NEAR(s["b_value"].get<double>(), b_value(moment_magnitudes), 1e-6);
  EXPECT_NEAR(s["b_value_energy"].get<double>(), b_value(magnitudes), 1e-6);
  EXPECT_NEAR(s["largest_magnitude"].get<double>(), *std::max_element(moment_magnitudes.begin(), moment_magnitudes.end()), 1e-12);
  for (const char* k : {"b_value", "b_value_energy"}) {
    EXPECT_GT(s[k].get<double>(), 0.3) << k;
    EXPECT_LT(s[k].get<double>(), 3.0) << k;
  }
}

// The static solver's events: every removal once, the summary's count, and its first break is the
// dynamic run's first (the same beam at its strength: measured M0 3.459 against 3.464 N m)
TEST(Events, StaticSolverWritesTheEventsOfItsRemovals) {
  test::TestDir dir("events");
  auto events_of = [&](const std::string& name, std::vector<std::string> sets) {
    const std::string out = dir.str() + "/" + name;
    std::vector<std::string> args = {std::string(BP2D_SOURCE_DIR) + "/cases/cube.json", "--out", out, "--quiet", "--set",
                                     "output.frames=0"};
    for (const std::string& x : sets) args.push_back("--set"), args.push_back(x);
    const test::CliRun r = test::cli(args);
    EXPECT_EQ(r.code, 0) << r.err;
    std::istringstream csv(test::read_file(out + "/events.csv"));
    std::string line;
    std::getline(csv, line);
    std::vector<std::vector<std::string>> rows;
    while (std::getline(csv, line)) {
      rows.emplace_back();
      std::stringstream ls(line);
      for (std::string x; std::getline(ls, x, ',');) rows.back().push_back(x);
    }
    return std::make_pair(rows, nlohmann::json::parse(test::read_file(out + "/summary.json")));
  };
  const auto [st, ss] = events_of("static", {"solver.type=static"});
  const auto [dy, ds] = events_of("dynamic", {"loading.max_displacement=1.2e-4"});
  ASSERT_FALSE(st.empty());
  ASSERT_FALSE(dy.empty());
  int breaks = 0;
  for (const auto& f : st) {
    ASSERT_EQ(f.size(), 12u);
    breaks += std::stoi(f[6]);
    EXPECT_EQ(f[3], "0");  // no time in a static solve
  }
  EXPECT_EQ(breaks, ss["broken_beams"].get<int>());
  EXPECT_EQ(static_cast<int>(st.size()), ss["events"].get<int>());
  EXPECT_LT(st.size(), static_cast<size_t>(breaks));  // an avalanche's removals cluster
  EXPECT_NEAR(std::stod(st[0][4]), std::stod(dy[0][4]), 1e-4);  // the same place
  EXPECT_NEAR(std::stod(st[0][5]), std::stod(dy[0][5]), 1e-4);
  EXPECT_NEAR(std::stod(st[0][10]), std::stod(dy[0][10]), 0.02 * std::stod(dy[0][10]));
}

}  // namespace
}  // namespace bp2d
