// SPDX-License-Identifier: MIT
// Tests for engine/contact_b2.cpp (issue 8) and the missed-contact verdict of engine/health.cpp:
// Box2D works in the specimen's frame, so the world origin changes no byte of the curve; the
// audit, a search in double that does not use Box2D, stops a run whose pair finder misses a
// contact, and changes no number of a run whose pair finder does not.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/health.h"
#include "engine/simulation.h"
#include "engine/specimen.h"
#include "tests/fixture.h"
#include "tools/cli.h"

namespace bp2d {
namespace {

const std::string kCube = std::string(BP2D_SOURCE_DIR) + "/cases/cube.json";
const std::string kPrismVoids = std::string(BP2D_SOURCE_DIR) + "/cases/prism_voids.json";

int run_cli(std::vector<std::string> args) {
  args.insert(args.begin(), "bp2d");
  std::vector<const char*> argv;
  for (auto& a : args) argv.push_back(a.c_str());
  return cli_main(static_cast<int>(argv.size()), argv.data());
}

std::string status_of(const std::string& dir) {
  return nlohmann::json::parse(test::read_file(dir + "/summary.json"))["status"];
}

// Main at 1e3 m lost the platen contact at 0.8 mm, at 1e4 m never found it ("completed" at zero
// load), at 3e4 m and beyond blew up. Now the curve is the same bytes wherever the specimen is.
TEST(ContactFrame, TheOriginChangesNoByteOfTheCurve) {
  test::TempDir tmp("frame");
  // 0.3 mm: past the peak (0.148 mm), 305 of the cube's 401 beams broken by then
  auto run = [&](const std::string& name, const char* key, const char* origin) {
    const std::string dir = tmp.str(name);
    std::vector<std::string> args = {kCube, "--out", dir, "--quiet", "--set", "loading.max_displacement=3e-4",
                                     "--set", "output.frames=0", "--set", "output.snapshots=0"};
    if (key) args.insert(args.end(), {"--set", std::string(key) + "=" + origin});
    EXPECT_EQ(run_cli(args), 0) << name;
    EXPECT_EQ(status_of(dir), "completed") << name;
    return test::read_file(dir + "/curve.csv");
  };
  const std::string at0 = run("o0", nullptr, nullptr);
  EXPECT_GT(std::count(at0.begin(), at0.end(), '\n'), 500);
  const struct { const char* name; const char* key; const char* origin; } far[] = {
      {"x1e3", "specimen.origin_x", "1e3"}, {"y1e4", "specimen.origin_y", "1e4"},
      {"x1e6", "specimen.origin_x", "1e6"}, {"y1e6", "specimen.origin_y", "1e6"}};
  for (const auto& f : far) EXPECT_EQ(run(f.name, f.key, f.origin), at0) << f.name;
}

struct Outcome {
  std::string why;          // check_health's verdict, empty if healthy throughout
  int64_t steps = 0;
  double max_load = 0;      // [N]
  std::vector<double> loads;
  int broken = 0;
};

// The loading loop of engine/run.cpp without the outputs: steps until the health check objects
// or `max_steps`.
Outcome run_sim(const std::string& file, int max_steps, SimulationOptions o,
                const std::vector<std::string>& sets = {}) {
  nlohmann::json j = read_json_file(file);
  for (const auto& s : sets) apply_override(j, s);
  const CaseSpec c = parse_case(j);
  Simulation sim(build_specimen(c), c, o);
  State& s = sim.state();
  const HealthLimits limits = health_limits(sim.model(), c.loading.velocity);
  Outcome r;
  double work = 0;
  while (s.step < max_steps && s.platen_displacement < c.loading.max_displacement) {
    sim.step();
    work += s.load * s.platen_velocity * sim.dt();
    r.loads.push_back(s.load);
    r.max_load = std::max(r.max_load, s.load);
    r.why = check_health(sim.model(), s, sim.contact_stats(), limits, work);
    if (!r.why.empty()) break;
  }
  r.steps = s.step;
  r.broken = s.broken_beams;
  return r;
}

void expect_missed_contact(const Outcome& r, const std::string& pair) {
  EXPECT_EQ(r.why.rfind("failed: " + pair, 0), 0u) << r.why;
  EXPECT_NE(r.why.find("but Box2D reported no such contact"), std::string::npos) << r.why;
  EXPECT_NE(r.why.find("a bp2d bug"), std::string::npos) << r.why;
  EXPECT_NE(r.why.find("at step " + std::to_string(r.steps)), std::string::npos) << r.why;
}

// A pair finder that loses every platen contact: caught within the steps the platen needs to push
// a particle past the audit's tolerance (1e-3 of a radius at 0.05 um per step: 50 steps).
TEST(ContactFrame, AuditCatchesAMissedPlatenContact) {
  SimulationOptions o;
  o.test_drop_pairs = 1;
  const Outcome r = run_sim(kCube, 2000, o);
  expect_missed_contact(r, "particle ");
  EXPECT_NE(r.why.find("platen"), std::string::npos) << r.why;
  EXPECT_LT(r.steps, 100);
  std::printf("  %s\n", r.why.c_str());
}

// One that loses every particle-particle contact: caught by the periodic pair audit once freed
// particles touch.
TEST(ContactFrame, AuditCatchesAMissedParticleContact) {
  SimulationOptions o;
  o.test_drop_pairs = 2;
  const Outcome r = run_sim(kCube, 24000, o);
  expect_missed_contact(r, "particles ");
  EXPECT_GT(r.broken, 0);
  std::printf("  %s\n", r.why.c_str());
}

// Box2D's frame shifted 1e4 m, as main's world coordinates were: float32 there resolves a
// millimetre, a fifth of a particle. Without the audit the health check sees nothing wrong while
// the platen never touches (main's "completed" at zero load); with it the run stops at once.
TEST(ContactFrame, AuditCatchesBox2DFarFromItsOrigin) {
  SimulationOptions blind;
  blind.test_b2_shift_y = 1e4;
  blind.audit_every = 0;
  const Outcome silent = run_sim(kCube, 2000, blind);
  EXPECT_EQ(silent.why, "");
  EXPECT_EQ(silent.max_load, 0.0);  // 2000 steps, 0.1 mm of platen travel, and no load
  SimulationOptions audited = blind;
  audited.audit_every = SimulationOptions{}.audit_every;
  const Outcome caught = run_sim(kCube, 2000, audited);
  expect_missed_contact(caught, "particle ");
  EXPECT_LT(caught.steps, 100);
  std::printf("  %s\n", caught.why.c_str());
}

// The audit only reads: with it and without it the same loads to the last bit, through the peak
// and breakage, with the side walls of prism_restrained too.
TEST(ContactFrame, AuditChangesNoNumber) {
  for (const char* name : {"cube", "prism_restrained"}) {
    const std::string file = std::string(BP2D_SOURCE_DIR) + "/cases/" + name + ".json";
    SimulationOptions off;
    off.audit_every = 0;
    const Outcome a = run_sim(file, 6000, SimulationOptions{});
    const Outcome b = run_sim(file, 6000, off);
    EXPECT_EQ(a.why, "") << name;
    EXPECT_EQ(a.loads, b.loads) << name;
    EXPECT_GT(a.broken, 10) << name;
  }
}

// The shipped cube and prism_voids, whole, with the audit on: completed.
TEST(ContactFrame, ShippedCasesCompleteWithTheAudit) {
  test::TempDir tmp("shipped");
  for (const std::string& c : {kCube, kPrismVoids}) {
    const std::string dir = tmp.str(c == kCube ? "cube" : "prism_voids");
    ASSERT_EQ(run_cli({c, "--out", dir, "--quiet", "--set", "output.frames=0"}), 0) << c;
    EXPECT_EQ(status_of(dir), "completed") << c;
  }
}

}  // namespace
}  // namespace bp2d
