// SPDX-License-Identifier: MIT
// Tests for solver.threads (engine/step/beams.cpp, engine/step/contact_b2.cpp, engine/step/simulation.cpp): two
// threads give the bytes one thread gives — the state to the bit at every step, and
// every output file of a run (curve.csv, cracks.csv, energy.csv, events.csv, model.bin, the
// snapshots, summary.json's results) — past the peak of a cube, on a random-packing meso cube, a
// biaxial and a tension test, and across a checkpoint written on one count and resumed on
// another; a bad thread count is refused with one line and exit code 2.
#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/step/integrator.h"
#include "engine/run/run.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "engine/core/thread_team.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/run_outputs.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}
bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Simulations of one case on 1 and 2 threads stepped side by side: every state array, the
// breaks, the loads and the contact stage's stats equal to the bit after every step.
// threaded_min_pairs and _bodies 0: the contact stage runs threaded from its first pair.
void expect_lockstep(const CaseSpec& base, bool all_prebroken, int steps, int* breaks_seen, int* most_contacts) {
  std::vector<std::unique_ptr<Simulation>> sims;
  for (int threads : {1, 2}) {
    CaseSpec c = base;
    c.solver.threads = threads;
    Model m = build_specimen(c);
    if (all_prebroken)
      for (Prebroken& b : m.b_prebroken) b = Prebroken::bond;
    SimulationOptions o;
    o.threaded_min_pairs = 0;
    o.threaded_min_bodies = 0;  // and its list is built on both
    o.particle_block = 8;  // small specimens split their contact and integration stages too
    sims.push_back(std::make_unique<Simulation>(std::move(m), c, o));
  }
  *breaks_seen = 0;
  *most_contacts = 0;
  for (int k = 0; k < steps; ++k) {
    for (auto& sim : sims) sim->step();
    const State& a = sims[0]->state();
    *breaks_seen += static_cast<int>(sims[0]->breaks().size());
    *most_contacts = std::max(*most_contacts, sims[0]->contact_stats().active_contacts);
    for (size_t t = 1; t < sims.size(); ++t) {
      const State& b = sims[t]->state();
      const std::string at = "step " + std::to_string(k);
      ASSERT_TRUE(same_bits(a.ux, b.ux) && same_bits(a.uy, b.uy) && same_bits(a.theta, b.theta)) << at;
      ASSERT_TRUE(same_bits(a.vx, b.vx) && same_bits(a.vy, b.vy) && same_bits(a.omega, b.omega)) << at;
      ASSERT_TRUE(same_bits(a.fx, b.fx) && same_bits(a.fy, b.fy) && same_bits(a.tau, b.tau)) << at;
      ASSERT_TRUE(a.beam_status == b.beam_status && a.beam_break_step == b.beam_break_step) << at;
      ASSERT_TRUE(same_bits(a.load, b.load) && same_bits(a.load_bottom, b.load_bottom)) << at;
      ASSERT_TRUE(same_bits(a.side_load[0], b.side_load[0]) && same_bits(a.side_load[1], b.side_load[1])) << at;
      const auto &ba = sims[0]->breaks(), &bb = sims[t]->breaks();
      ASSERT_EQ(ba.size(), bb.size()) << at;
      for (size_t e = 0; e < ba.size(); ++e) ASSERT_TRUE(ba[e].beam == bb[e].beam && same_bits(ba[e].sigma, bb[e].sigma)) << at;
      const ContactStats &ca = sims[0]->contact_stats(), &cb = sims[t]->contact_stats();
      ASSERT_EQ(ca.active_contacts, cb.active_contacts) << at;
      ASSERT_EQ(ca.candidate_pairs, cb.candidate_pairs) << at;
      ASSERT_TRUE(same_bits(ca.max_overlap, cb.max_overlap) && ca.max_overlap_a == cb.max_overlap_a &&
                  ca.max_overlap_b == cb.max_overlap_b) << at;
      ASSERT_TRUE(same_bits(ca.elastic_energy, cb.elastic_energy) && same_bits(ca.friction_dissipated, cb.friction_dissipated) &&
                  same_bits(ca.dashpot_dissipated, cb.dashpot_dissipated) && same_bits(ca.onset_energy, cb.onset_energy))
          << at;
      const EnergyRow ea = sims[0]->energy(), eb = sims[t]->energy();
      ASSERT_TRUE(same_bits(ea.damping, eb.damping) && same_bits(ea.work, eb.work) && same_bits(ea.released, eb.released)) << at;
    }
  }
}

// a 30 x 30 mm block of 5 mm rods (36 particles), loaded to 0.3 mm: past its peak in 6000 steps
const char* kBlock = R"({"name": "blk", "specimen": {"width": 0.03, "height": 0.03},
                         "loading": {"max_displacement": 3e-4}, "solver": {"dt": 1e-6}})";

TEST(Threads, BlockPastItsPeakInLockstepEqualToTheBit) {
  int breaks = 0, contacts = 0;
  expect_lockstep(test::spec_from(kBlock), false, 6000, &breaks, &contacts);
  EXPECT_GT(breaks, 20);    // past the peak: beams broke, contacts live
  EXPECT_GT(contacts, 10);
}

// every beam broken before the run: the dense packing under the platens, contacts everywhere
TEST(Threads, BrokenPackingInLockstepEqualToTheBit) {
  CaseSpec c = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/cube.json"));
  int breaks = 0, contacts = 0;
  expect_lockstep(c, true, 1500, &breaks, &contacts);
  EXPECT_GT(contacts, 200);
}

// the biaxial test's servo-held side walls, and the tension test's glued rows, each run past its
// first breaks (biaxial's first at step 2868) with contacts live, so that the threaded failure and
// contact stages are compared at work, not idle
TEST(Threads, BiaxialAndTensionInLockstepEqualToTheBit) {
  struct Run { const char* name; int steps, min_breaks, min_contacts; };
  for (const Run& run : {Run{"biaxial", 3500, 10, 30}, Run{"tension", 2500, 25, 5}}) {
    SCOPED_TRACE(run.name);
    CaseSpec c = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + run.name + ".json"));
    int breaks = 0, contacts = 0;
    expect_lockstep(c, false, run.steps, &breaks, &contacts);
    std::printf("  %s: %d beams broken, at most %d contacts in %d steps\n", run.name, breaks, contacts, run.steps);
    EXPECT_GE(breaks, run.min_breaks);
    EXPECT_GE(contacts, run.min_contacts);
  }
}

// The blocks of particles of the integration stage's damping sum (engine/step/integrator.h) and the
// contact stage's energy sums (ContactSetup::tally_block) change no state, only the grouping of
// those sums: against one block (the order of the stages before blocks), every state array is
// equal to the bit and the energies within 1e-13 of themselves (a sum of n terms regrouped:
// relative error bound about n eps = 2.4e-12 at 3600 particles; the measured difference is far
// under it). A loaded block, and the same with every beam broken (contacts everywhere).
TEST(Threads, ParticleBlocksRegroupOnlyTheEnergySums) {
  CaseSpec c = test::spec_from(R"({"name": "wide", "specimen": {"width": 0.3, "height": 0.3},
                                   "loading": {"velocity": 0.5}, "solver": {"dt": 1e-6}})");
  for (bool broken : {false, true}) {
    SCOPED_TRACE(broken ? "every beam broken" : "intact");
    std::vector<std::unique_ptr<Simulation>> sims;
    for (int block : {kIntegrationBlock, 1 << 30}) {
      SimulationOptions o;
      o.particle_block = block;
      Model m = build_specimen(c);
      if (broken)
        for (Prebroken& b : m.b_prebroken) b = Prebroken::bond;
      sims.push_back(std::make_unique<Simulation>(std::move(m), c, o));
    }
    ASSERT_GT(sims[0]->model().np(), 2 * kIntegrationBlock);
    for (int k = 0; k < 400; ++k)
      for (auto& sim : sims) sim->step();
    const State &a = sims[0]->state(), &b = sims[1]->state();
    EXPECT_TRUE(same_bits(a.ux, b.ux) && same_bits(a.uy, b.uy) && same_bits(a.theta, b.theta));
    EXPECT_TRUE(same_bits(a.vx, b.vx) && same_bits(a.vy, b.vy) && same_bits(a.omega, b.omega));
    EXPECT_TRUE(same_bits(a.load, b.load) && same_bits(a.load_bottom, b.load_bottom));
    const EnergyRow ea = sims[0]->energy(), eb = sims[1]->energy();
    const ContactStats &ca = sims[0]->contact_stats(), &cb = sims[1]->contact_stats();
    EXPECT_EQ(ca.active_contacts, cb.active_contacts);
    EXPECT_TRUE(same_bits(ca.max_overlap, cb.max_overlap));
    std::printf("  damping %.17g J in blocks, %.17g J in one sum; contacts %d, their energy %.17g against %.17g J\n",
                ea.damping, eb.damping, ca.active_contacts, ca.elastic_energy, cb.elastic_energy);
    EXPECT_GT(eb.damping, 0);
    EXPECT_LE(std::abs(ea.damping - eb.damping), 1e-13 * eb.damping);
    for (auto [x, y] : {std::pair{ca.elastic_energy, cb.elastic_energy}, {ca.friction_dissipated, cb.friction_dissipated},
                        {ca.dashpot_dissipated, cb.dashpot_dissipated}, {ca.onset_energy, cb.onset_energy}})
      EXPECT_LE(std::abs(x - y), 1e-13 * std::abs(y));
    if (broken) {
      EXPECT_GT(ca.active_contacts, 2000);
    }
  }
}

// the thread count: the one summary field that differs
nlohmann::json summary_results(const std::string& dir) { return test::summary_results(dir, {"threads"}); }

void expect_same_outputs(const std::string& ref, const std::string& run, const std::string& what) {
  const auto a = test::outputs_of(ref);
  for (const char* must : {"curve.csv", "cracks.csv", "energy.csv", "events.csv", "model.bin", "case.json"})
    EXPECT_TRUE(a.count(must)) << what << ": no " << must;
  test::expect_same_files(ref, run, what, {"threads"});
}

class ThreadsRun : public testing::Test {
 protected:
  test::TestDir tmp{"threads"};
  std::string path(const std::string& name) const { return tmp.str() + "/" + name; }
  // the case file c.json run into `name` by the executable, in a child (signals end it)
  int run(const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{path("c.json"), "--out", path(name), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::wait_exit(test::spawn_bp2d(args));
  }
  int resume(const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{"--resume", path(name), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return test::wait_exit(test::spawn_bp2d(args));
  }
  void write_case(const std::string& file, double max_displacement = 0) {
    nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + file);
    j["output"]["frames"] = 0;
    if (max_displacement > 0) j["loading"]["max_displacement"] = max_displacement;
    test::write_file(path("c.json"), j.dump());
  }
};

// The shipped cube to its end (past the peak, hundreds of broken beams), on 1 and 2 threads, by
// --threads and by solver.threads: the same files
TEST_F(ThreadsRun, CubePastItsPeakWritesTheSameFiles) {
  write_case("cube.json");
  ASSERT_EQ(run("one"), 0);
  ASSERT_EQ(run("two", {"--threads", "2"}), 0);
  ASSERT_EQ(run("set", {"--set", "solver.threads=2"}), 0);
  EXPECT_GT(summary_results(path("one"))["broken_beams"].get<int>(), 100);
  expect_same_outputs(path("one"), path("two"), "--threads 2");
  expect_same_outputs(path("one"), path("set"), "solver.threads 2");
  // the one field that differs: the count, recorded
  for (const char* dir : {"two", "set"})
    EXPECT_EQ(read_json_file(path(dir) + "/summary.json")["threads"], 2) << dir;
  EXPECT_EQ(read_json_file(path("one") + "/summary.json")["threads"], 1);
}

// the random-packing meso cube (polydisperse discs, aggregates) through its break avalanche
TEST_F(ThreadsRun, RandomPackingMesoCubeWritesTheSameFiles) {
  write_case("cube_meso.json", 2.2e-4);
  ASSERT_EQ(run("one"), 0);
  ASSERT_EQ(run("two", {"--threads", "2"}), 0);
  EXPECT_EQ(summary_results(path("one"))["lattice"]["packing"], "random");
  EXPECT_GT(summary_results(path("one"))["broken_beams"].get<int>(), 50);
  expect_same_outputs(path("one"), path("two"), "meso cube");
}

TEST_F(ThreadsRun, BiaxialAndTensionWriteTheSameFiles) {
  for (const char* name : {"biaxial", "tension"}) {
    write_case(std::string(name) + ".json");
    ASSERT_EQ(run(std::string(name) + "1"), 0) << name;
    ASSERT_EQ(run(std::string(name) + "2", {"--threads", "2"}), 0) << name;
    expect_same_outputs(path(std::string(name) + "1"), path(std::string(name) + "2"), name);
  }
}

// A checkpoint written on 2 threads resumed on 1, and one written on 1 resumed on 2: the files of
// a run never stopped. (The checkpoints themselves hold the stage wall times, as summary.json
// does, so no two runs write them the same bytes; what they restore is the same.)
TEST_F(ThreadsRun, CheckpointResumedOnAnotherThreadCountWritesTheSameFiles) {
  nlohmann::json j = nlohmann::json::parse(kBlock);
  j["output"]["checkpoint_every_steps"] = 500;
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("ref"), 0);
  const std::string kill = std::to_string(SIGKILL) + "@";
  ASSERT_EQ(run("two_then_one", {"--threads", "2", "--test-signal", kill + "3210"}), 128 + SIGKILL);
  ASSERT_TRUE(fs::exists(path("two_then_one/checkpoint.0.bin")) || fs::exists(path("two_then_one/checkpoint.1.bin")));
  ASSERT_EQ(resume("two_then_one"), 0);
  expect_same_outputs(path("ref"), path("two_then_one"), "2 threads, resumed on 1");
  ASSERT_EQ(run("one_then_two", {"--test-signal", kill + "4321"}), 128 + SIGKILL);
  ASSERT_EQ(resume("one_then_two", {"--threads", "2"}), 0);
  expect_same_outputs(path("ref"), path("one_then_two"), "1 thread, resumed on 2");
}

// The split between the threads follows their measured rates, and a thread whose run came out
// empty (while the list held only the platens' pairs, say) gets work again: before, its rate was
// 0 and its share stayed 0 for good, one thread doing the whole contact stage.
TEST(Threads, BalancedSharesGiveAnEmptyRunWorkAgain) {
  const std::vector<double> even = balanced_shares({1.0, 1.01}, {500, 500});
  EXPECT_TRUE(even.empty());  // within 2 %: keep the split
  const std::vector<double> slow = balanced_shares({2.0, 1.0}, {500, 500});
  ASSERT_EQ(slow.size(), 2u);
  EXPECT_LT(slow[0], 0.5);  // the slower thread gives up items, half way to equal times
  EXPECT_NEAR(slow[0], 0.5 * (1.0 / 3) + 0.5 * 0.5, 1e-12);
  EXPECT_NEAR(slow[0] + slow[1], 1.0, 1e-12);
  const std::vector<double> empty = balanced_shares({1e-7, 1.0}, {0, 1000});
  ASSERT_EQ(empty.size(), 2u);
  EXPECT_NEAR(empty[0], 0.5, 1e-12);  // the other's rate, the whole way: half
  EXPECT_NEAR(empty[0] + empty[1], 1.0, 1e-12);
}

TEST(ThreadsInput, BadThreadCountExitsTwoNamingTheKey) {
  test::TempDir tmp("threads_input");
  for (const char* bad : {"0", "65", "-1", "1.5", "\"two\"", "true"}) {
    const std::string file = tmp.str(std::string("c") + (bad[0] == '"' ? "s" : bad) + ".json");
    nlohmann::json j = nlohmann::json::parse(test::kSmall);
    j["solver"]["threads"] = nlohmann::json::parse(bad);
    test::write_file(file, j.dump());
    const test::CliRun r = test::cli({file, "--out", tmp.str(std::string("o") + bad), "--quiet"});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("solver.threads"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  test::write_file(tmp.str("ok.json"), test::kSmall);
  for (const char* bad : {"0", "65", "x", "2x"}) {
    const test::CliRun r = test::cli({tmp.str("ok.json"), "--out", tmp.str("flag"), "--quiet", "--threads", bad});
    EXPECT_EQ(r.code, 2) << bad;
    EXPECT_NE(r.err.find("--threads"), std::string::npos) << r.err;
  }
  const test::CliRun missing = test::cli({tmp.str("ok.json"), "--quiet", "--threads"});
  EXPECT_EQ(missing.code, 2);
  EXPECT_NE(missing.err.find("--threads"), std::string::npos) << missing.err;
}

}  // namespace
}  // namespace bp2d
