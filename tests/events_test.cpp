// SPDX-License-Identifier: MIT
// Tests for engine/events.cpp: breaks clustered into acoustic-emission events in space and time
// on a constructed break sequence, the energy magnitude, Aki's b-value on a synthetic
// Gutenberg-Richter catalogue, the clusterer's checkpoint, and the command line's events.csv.
#include "engine/events.h"

#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/rng.h"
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
  a.add({{20, 0.1, 0.1, 2e-3, false}, {21, 0.101, 0.1, 3e-3, true}}, 2e-5);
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
  EXPECT_EQ(a.magnitudes(), b.magnitudes());
}

// The cube from the command line: events.csv's events hold every break once, and the summary's
// b-value is Aki's over its magnitudes (measured 0.71 over 111 events).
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
  EXPECT_EQ(line, "id,step,last_step,time_s,x_m,y_m,breaks,energy_J,magnitude,mode");
  int events = 0, breaks = 0;
  std::vector<double> magnitudes;
  double energy = 0;
  while (std::getline(csv, line)) {
    std::vector<std::string> f;
    std::stringstream ls(line);
    for (std::string x; std::getline(ls, x, ',');) f.push_back(x);
    ASSERT_EQ(f.size(), 10u) << line;
    ++events;
    breaks += std::stoi(f[6]);
    energy += std::stod(f[7]);
    magnitudes.push_back(std::stod(f[8]));
  }
  EXPECT_EQ(events, s["events"].get<int>());
  EXPECT_EQ(breaks, s["broken_beams"].get<int>());
  EXPECT_NEAR(energy, s["energy_J"]["released"].get<double>(), 1e-9 * energy);
  EXPECT_GT(events, kMinEventsForB);
  EXPECT_LT(events, breaks);  // breaks do cluster
  EXPECT_NEAR(s["b_value"].get<double>(), b_value(magnitudes), 1e-6);
  EXPECT_GT(s["b_value"].get<double>(), 0.3);
  EXPECT_LT(s["b_value"].get<double>(), 3.0);
}

}  // namespace
}  // namespace bp2d
