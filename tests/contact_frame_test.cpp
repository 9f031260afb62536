// SPDX-License-Identifier: MIT
// Tests for engine/step/contact.cpp, its neighbour list and audit (engine/step/neighbour_list.cpp,
// contact_audit.cpp; issue 8) and the missed-contact verdict of engine/step/health.cpp:
// Box2D works in the specimen's frame, so the world origin changes no byte of the curve; the
// audit, a search in double that does not use Box2D, stops a run whose pair finder misses a
// contact, and changes no number of a run whose pair finder does not.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/step/contact.h"
#include "engine/step/health.h"
#include "engine/step/neighbour_list.h"
#include "engine/core/rng.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "tests/fixture.h"
#include "app/cli.h"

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

// The loading loop of engine/run/run.cpp without the outputs: steps until the health check objects
// or `max_steps`.
Outcome run_sim(const std::string& file, int max_steps, SimulationOptions o,
                const std::vector<std::string>& sets = {}) {
  nlohmann::json j = read_json_file(file);
  for (const auto& s : sets) apply_override(j, s);
  const CaseSpec c = parse_case(j);
  Simulation sim(build_specimen(c), c, o);
  State& s = sim.state();
  const HealthLimits limits = health_limits(sim.model(), c.loading.velocity);
  sim.watch_speed(limits.max_speed);
  Outcome r;
  double work = 0;
  while (s.step < max_steps && s.platen_displacement < c.loading.max_displacement) {
    sim.step();
    work += s.load * s.platen_velocity * sim.dt();
    r.loads.push_back(s.load);
    r.max_load = std::max(r.max_load, s.load);
    r.why = check_health(sim.model(), s, sim.motion_scan(), sim.particle_block(), sim.contact_stats(), limits, work);
    if (!r.why.empty()) break;
  }
  r.steps = s.step;
  r.broken = s.broken_beams;
  return r;
}

void expect_missed_contact(const Outcome& r, const std::string& pair) {
  EXPECT_EQ(r.why.rfind("failed: " + pair, 0), 0u) << r.why;
  EXPECT_NE(r.why.find("but the contact list (built from Box2D's tree) held no such contact"), std::string::npos) << r.why;
  EXPECT_NE(r.why.find("a bp2d bug"), std::string::npos) << r.why;
  EXPECT_NE(r.why.find("at step " + std::to_string(r.steps)), std::string::npos) << r.why;
}

// A pair finder that loses every platen contact: caught within the steps the platen needs to push
// a particle past the audit's tolerance (1e-3 of a radius at 0.05 um per step: 50 steps).
TEST(ContactFrame, AuditCatchesAMissedPlatenContact) {
  SimulationOptions o;
  o.contact_faults.drop_pairs = 1;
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
  o.contact_faults.drop_pairs = 2;
  const Outcome r = run_sim(kCube, 24000, o);
  expect_missed_contact(r, "particles ");
  EXPECT_GT(r.broken, 0);
  std::printf("  %s\n", r.why.c_str());
}

// Box2D's frame shifted 1e4 m, as main's world coordinates were: float32 there resolves a
// millimetre, a fifth of a particle. With a skin of 5 % (0.125 mm, the default until the Dec 23
// round) the platen's box and the top row's skin circles round apart: without the audit the
// health check sees nothing wrong while the platen never touches (main's "completed" at zero
// load); with it the run stops at once. (At the default 50 % the millimetre falls within the
// skin and nothing is missed, at 1e4 m and at 1e5 m.)
TEST(ContactFrame, AuditCatchesBox2DFarFromItsOrigin) {
  const std::vector<std::string> thin_skin = {"contact.skin=0.05"};
  SimulationOptions blind;
  blind.contact_faults.b2_shift_y = 1e4;
  blind.audit_every = 0;
  const Outcome silent = run_sim(kCube, 2000, blind, thin_skin);
  EXPECT_EQ(silent.why, "");
  EXPECT_EQ(silent.max_load, 0.0);  // 2000 steps, 0.1 mm of platen travel, and no load
  SimulationOptions audited = blind;
  audited.audit_every = SimulationOptions{}.audit_every;
  const Outcome caught = run_sim(kCube, 2000, audited, thin_skin);
  expect_missed_contact(caught, "particle ");
  EXPECT_LT(caught.steps, 100);
  std::printf("  %s\n", caught.why.c_str());
  SimulationOptions shifted;
  shifted.contact_faults.b2_shift_y = 1e4;
  const Outcome wide = run_sim(kCube, 2000, shifted);
  EXPECT_EQ(wide.why, "");
  EXPECT_EQ(wide.loads, run_sim(kCube, 2000, SimulationOptions{}).loads);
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

// The Verlet list against a brute-force search over every pair, in double, step after step: the
// random packing (per-particle radii) compressed between the platens while particles random-walk
// (many list rebuilds) and beams break in batches (pairs and particles added between rebuilds).
// Every overlapping pair no intact beam links, and every particle pressed into a platen, is a
// contact of the step; the audit (tolerance 0, every step) finds no pair the list lacks; lazy
// proxies give the same forces to the last bit as a proxy for every particle. Then again with
// the biaxial test's side walls moving in (the packing squeezed sideways with them), so that
// their travel too must rebuild the list and the audit follow them.
void brute_force_search(bool side_walls_moving) {
  std::ifstream in(std::string(BP2D_SOURCE_DIR) + "/cases/cube_random.json");
  nlohmann::json j = nlohmann::json::parse(in);
  if (side_walls_moving) j["loading"]["test"] = "biaxial", j["loading"]["lateral_ratio"] = 1;
  const CaseSpec spec = parse_case(j);
  const Model m = build_specimen(spec);
  ContactSetup setup = contact_setup(spec);
  setup.audit_every = 1;
  setup.audit_tolerance = 0;
  ContactSetup eager_setup = setup;
  eager_setup.lazy_bodies = false;
  State s, e;
  s.reset(m);
  e.reset(m);
  ContactWorld lazy(m, s, setup), eager(m, e, eager_setup);
  Rng rng(7);
  const double r_min = *std::min_element(m.p_radius.begin(), m.p_radius.end());
  const double height = m.top - m.bottom, width = m.right - m.left, cx = 0.5 * (m.left + m.right);
  int64_t pairs_seen = 0, walls_seen = 0, side_seen = 0;
  std::vector<double> walk_x(m.np(), 0.0), walk_y(m.np(), 0.0);
  for (int step = 0; step < 400; ++step) {
    if (step % 40 == 20) {  // a tenth of the intact beams break
      std::vector<BreakEvent> events;
      for (int b = 0; b < m.nb(); ++b)
        if (s.beam_status[b] == BeamStatus::intact && rng.uniform() < 0.1) {
          for (State* t : {&s, &e}) {
            t->beam_status[b] = BeamStatus::broken_tension;
            --t->intact_beams[m.b_i[b]];
            --t->intact_beams[m.b_j[b]];
          }
          events.push_back({b, 0.0, {}});
        }
      lazy.on_beams_broken(s, events);
      eager.on_beams_broken(e, events);
    }
    const double strain = 0.02 * step / 400.0;  // the packing closes by half a radius at the top
    const double kick = step % 10 == 0 ? 0.15 : 0.003;  // and random-walks half a radius
    for (int p = 0; p < m.np(); ++p) {
      walk_x[p] += rng.uniform(-kick, kick) * r_min;
      walk_y[p] += rng.uniform(-kick, kick) * r_min;
      s.ux[p] = walk_x[p];
      s.uy[p] = -strain * (m.p_y0[p] - m.bottom) + walk_y[p];
      if (side_walls_moving) s.ux[p] -= strain * (m.p_x0[p] - cx);
    }
    s.platen_displacement = strain * height;
    s.step = step;
    if (side_walls_moving)  // each wall a little past the squeezed packing, at its own pace
      for (int w = 0; w < 2; ++w) s.side_advance[w] = (0.5 + 0.1 * w) * strain * width, s.side_velocity[w] = 0.01 * (w + 1);
    e.ux = s.ux, e.uy = s.uy, e.platen_displacement = s.platen_displacement, e.step = s.step;
    for (int w = 0; w < 2; ++w) e.side_advance[w] = s.side_advance[w], e.side_velocity[w] = s.side_velocity[w];
    for (State* t : {&s, &e}) {
      t->fx.assign(m.np(), 0.0);
      t->fy.assign(m.np(), 0.0);
      t->tau.assign(m.np(), 0.0);
    }
    lazy.accumulate_contact_forces(s, 1e-7);
    eager.accumulate_contact_forces(e, 1e-7);
    // brute force: every pair, every particle against the two platens
    int expected = 0;
    for (int a = 0; a < m.np(); ++a) {
      for (int b = a + 1; b < m.np(); ++b) {
        const double dx = (m.p_x0[b] - m.p_x0[a]) + (s.ux[b] - s.ux[a]);
        const double dy = (m.p_y0[b] - m.p_y0[a]) + (s.uy[b] - s.uy[a]);
        if (m.p_radius[a] + m.p_radius[b] - std::sqrt(dx * dx + dy * dy) <= 0) continue;
        bool bonded = false;
        for (int k = m.adj_start[a]; k < m.adj_start[a + 1]; ++k)
          bonded |= m.other_end(k, a) == b && s.beam_status[m.adj_beam[k]] == BeamStatus::intact;
        if (!bonded) ++expected, ++pairs_seen;
      }
      const double y = m.p_y0[a] + s.uy[a];
      const int platens = (m.p_radius[a] - (m.top - s.platen_displacement - y) > 0) + (m.p_radius[a] - (y - m.bottom) > 0);
      expected += platens;
      walls_seen += platens;
      if (side_walls_moving) {
        const double x = m.p_x0[a] + s.ux[a];
        const int sides = (m.p_radius[a] - (x - (m.left + s.side_advance[0])) > 0) +
                          (m.p_radius[a] - ((m.right - s.side_advance[1]) - x) > 0);
        expected += sides;
        side_seen += sides;
      }
    }
    ASSERT_EQ(eager.stats().active_contacts, expected) << "step " << step;
    ASSERT_EQ(lazy.stats().active_contacts, expected) << "step " << step;
    ASSERT_FALSE(eager.stats().missed) << "step " << step;
    ASSERT_FALSE(lazy.stats().missed) << "step " << step;
    ASSERT_EQ(s.fx, e.fx) << "step " << step;
    ASSERT_EQ(s.fy, e.fy) << "step " << step;
    ASSERT_EQ(s.tau, e.tau) << "step " << step;
  }
  EXPECT_GT(pairs_seen, 100 * m.np());  // the search had contacts to find, walls included
  EXPECT_GT(walls_seen, 400);
  if (side_walls_moving) {
    EXPECT_GT(side_seen, 400);
  }
  // the list was rebuilt as particles moved, and kept between rebuilds
  EXPECT_GT(lazy.stats().list_builds, 20);
  std::printf("  %lld list builds in 400 steps, %lld side wall contacts\n", static_cast<long long>(lazy.stats().list_builds),
              static_cast<long long>(side_seen));
  EXPECT_LT(lazy.stats().list_builds, 200);
}

// Pairs added between builds (engine/step/neighbour_list.cpp, merge_new_pairs: in place, by
// binary search and memmove) give the list a sorted merge of the old list and the new pairs
// would: every key once, in key order; each pair listed before keeps its spring; and
// inserted_before() says, for each new pair in order, the old index it went before. Three rounds
// on the random cube: new bodies beside broken beams, then broken beams only, then a batch whose
// pairs are all listed already (nothing added).
TEST(ContactList, PairsAddedBetweenBuildsAreTheSortedMergeWithTheirSpringsKept) {
  std::ifstream in(std::string(BP2D_SOURCE_DIR) + "/cases/cube_random.json");
  const CaseSpec spec = parse_case(nlohmann::json::parse(in));
  const Model m = build_specimen(spec);
  const ContactSetup setup = contact_setup(spec);
  const Walls walls = make_walls(m, setup);
  NeighbourList list(m, setup, walls, ContactFaults{});
  State s;
  s.reset(m);
  for (int p = 0; p < m.np() / 2; ++p) list.add_body(p, s);  // the lower half contact-capable
  list.place_walls();
  list.build(s, nullptr);
  Rng rng(11);
  for (int round = 0; round < 3; ++round) {
    std::vector<ListedPair> old = list.pairs();
    for (size_t k = 0; k < old.size(); ++k) list.pairs()[k].xi = old[k].xi = 1e-9 * double(k + 1) * (round + 1);
    std::vector<BreakEvent> events;
    for (int b = 0; b < m.nb() && round < 2; ++b) {  // round 1: only between particles with bodies
      const bool bodies = list.has_body(m.b_i[b]) && list.has_body(m.b_j[b]);
      if (s.beam_status[b] != BeamStatus::intact || (round == 1 && !bodies) || rng.uniform() > 0.2) continue;
      s.beam_status[b] = BeamStatus::broken_tension;
      --s.intact_beams[m.b_i[b]];
      --s.intact_beams[m.b_j[b]];
      events.push_back({b, 0.0, {}});
    }
    if (round == 2)  // beams broken before, whose pairs the list holds: nothing to add
      for (const ListedPair& p : old)
        if (p.b < m.np() && events.size() < 20)
          for (int k = m.adj_start[p.a]; k < m.adj_start[p.a + 1]; ++k)
            if (m.other_end(k, p.a) == p.b) events.push_back({m.adj_beam[k], 0.0, {}});
    ASSERT_FALSE(events.empty()) << "round " << round;
    std::vector<int> newcomers;
    if (round == 0)
      for (const BreakEvent& e : events)
        for (int p : {m.b_i[e.beam], m.b_j[e.beam]})
          if (!list.has_body(p)) list.add_body(p, s), newcomers.push_back(p);
    const bool added = list.add(s, newcomers, events);
    const std::vector<ListedPair>& after = list.pairs();
    EXPECT_EQ(added, after.size() > old.size()) << "round " << round;
    if (round == 2) {
      EXPECT_FALSE(added);
    }
    if (round < 2) {
      EXPECT_GT(after.size(), old.size() + events.size() / 2) << "round " << round;
    }
    for (size_t k = 1; k < after.size(); ++k) ASSERT_TRUE(before(after[k - 1], after[k])) << "round " << round << " at " << k;
    // the old pairs, in order, with their springs; the rest are the new ones, fresh
    size_t i = 0;
    std::vector<int> expected_before;
    for (size_t k = 0; k < after.size(); ++k) {
      if (i < old.size() && same(after[k], old[i])) {
        EXPECT_EQ(after[k].xi, old[i].xi);
        EXPECT_EQ(after[k].seen, old[i].seen);
        ++i;
      } else {
        EXPECT_EQ(after[k].xi, 0.0);
        expected_before.push_back(static_cast<int>(i));
      }
    }
    EXPECT_EQ(i, old.size()) << "round " << round << ": an old pair lost";
    if (added) {
      EXPECT_EQ(list.inserted_before(), expected_before) << "round " << round;
    }
  }
}

TEST(ContactList, FindsExactlyTheOverlapsOfABruteForceSearch) { brute_force_search(false); }
TEST(ContactList, FindsExactlyTheOverlapsOfABruteForceSearchWithMovingSideWalls) { brute_force_search(true); }

}  // namespace
}  // namespace bp2d
