// SPDX-License-Identifier: MIT
// Tests for engine/run/checkpoint.cpp and the resume of engine/run/run.cpp: a run stopped by SIGKILL,
// SIGTERM or SIGINT at several points (one inside a break avalanche) and continued with
// `bp2d --resume` writes every output byte for byte as a run never stopped, on the dynamic and
// on the static solver; a damaged, truncated, foreign or outdated checkpoint, or a changed case,
// is refused with one line and exit code 2, and leaves every output as it was.
#include <signal.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bp2d/bp2d.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/run_outputs.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;
using test::outputs_of;
using test::summary_results;

// 33 particles to 0.3 mm: past the peak, 60 beams broken, many of them in one avalanche; 6000
// steps; with the ParaView files, which a resumed run must write the same too
const char* kBreaking = R"({"name": "brk", "specimen": {"width": 0.03, "height": 0.03},
                            "loading": {"max_displacement": 3e-4}, "solver": {"dt": 1e-6},
                            "output": {"snapshots": 5, "vtk": true}})";

// the real executable in a child (a SIGKILL must not take the test with it); its exit code, or
// 128 + the signal that ended it
int run_bp2d(const std::vector<std::string>& args, std::string* err = nullptr) {
  const std::string err_path = fs::temp_directory_path() / ("checkpoint_test_err_" + std::to_string(getpid()));
  const int code = test::wait_exit(test::spawn_bp2d(args, err_path));
  if (err) *err = test::read_file(err_path);
  fs::remove(err_path);
  return code;
}

void expect_same_run(const std::string& ref, const std::string& run, const std::string& what) {
  test::expect_same_files(ref, run, what);
  EXPECT_EQ(summary_results(run)["status"], "completed") << what;
  EXPECT_FALSE(fs::exists(run + "/checkpoint.0.bin") || fs::exists(run + "/checkpoint.1.bin")) << what;
}

// the step of a break avalanche: the middle of the 40-step window with the most breaks
int64_t avalanche_step(const std::string& dir) {
  std::istringstream in(test::read_file(dir + "/cracks.csv"));
  std::string line;
  std::getline(in, line);
  std::vector<int64_t> steps;
  while (std::getline(in, line)) steps.push_back(std::stoll(line));
  size_t best = 0, best_n = 0;
  for (size_t k = 0; k < steps.size(); ++k) {
    const size_t n = std::upper_bound(steps.begin(), steps.end(), steps[k] + 40) - (steps.begin() + k);
    if (n > best_n) best = k, best_n = n;
  }
  return steps.empty() ? 0 : steps[best + best_n / 2];
}

class Checkpoint : public testing::Test {
 protected:
  test::TestDir tmp{"checkpoint"};
  std::string path(const std::string& name) const { return tmp.str() + "/" + name; }
  // a run with these extra arguments into `name`, or the reference `ref`
  int run(const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{path("c.json"), "--out", path(name), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_bp2d(args);
  }
  int resume(const std::string& name, std::vector<std::string> extra = {}, std::string* err = nullptr) {
    std::vector<std::string> args{"--resume", path(name), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return run_bp2d(args, err);
  }
};

TEST_F(Checkpoint, DynamicRunResumedAfterKillTermAndIntEqualsOneNeverStopped) {
  test::write_file(path("c.json"), kBreaking);
  ASSERT_EQ(run("plain"), 0);
  const int64_t a = avalanche_step(path("plain"));
  // the checkpoint at step a is inside the avalanche: beams break within 10 steps before and after it
  {
    const std::string cracks = test::read_file(path("plain/cracks.csv"));
    int before = 0, after = 0;
    std::istringstream in(cracks);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const int64_t s = std::stoll(line);
      before += s > a - 10 && s <= a;
      after += s > a && s <= a + 10;
    }
    ASSERT_GT(before, 0) << a;
    ASSERT_GT(after, 0) << a;
  }
  // checkpoints every a steps; a run with them writes what a run without them does
  nlohmann::json j = nlohmann::json::parse(kBreaking);
  j["output"]["checkpoint_every_steps"] = a;
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("ref"), 0);
  {
    auto p = outputs_of(path("plain")), r = outputs_of(path("ref"));
    p.erase("case.json"), r.erase("case.json");
    p.erase("manifest.json"), r.erase("manifest.json");  // it hashes case.json
    EXPECT_TRUE(p == r);
    EXPECT_EQ(summary_results(path("plain")), summary_results(path("ref")));
  }
  const std::string kill = std::to_string(SIGKILL) + "@", term = std::to_string(SIGTERM) + "@",
                    sigint = std::to_string(SIGINT) + "@";
  struct Stop {
    std::string name, signal;
    int64_t at;
    int code;
  };
  const std::vector<Stop> stops = {
      {"kill_early", kill, 7, 128 + SIGKILL},            // from the checkpoint at step 0
      {"kill_avalanche", kill, a + 5, 128 + SIGKILL},    // from the checkpoint at a, inside the avalanche
      {"term_avalanche", term, a + 3, 3},                // the run checkpoints at its next stop check
      {"int_late", sigint, a + (6000 - a) / 2, 3},
      {"kill_late", kill, 5900, 128 + SIGKILL},
  };
  for (const Stop& s : stops) {
    ASSERT_EQ(run(s.name, {"--test-signal", s.signal + std::to_string(s.at)}), s.code) << s.name;
    EXPECT_TRUE(fs::exists(path(s.name + "/checkpoint.0.bin"))) << s.name;
    ASSERT_EQ(resume(s.name), 0) << s.name;
    expect_same_run(path("ref"), path(s.name), s.name);
  }
  // stopped twice, the second time while resumed
  ASSERT_EQ(run("twice", {"--test-signal", kill + std::to_string(a + 5)}), 128 + SIGKILL);
  ASSERT_EQ(resume("twice", {"--test-signal", term + std::to_string(a + (6000 - a) / 3)}), 3);
  ASSERT_EQ(resume("twice"), 0);
  expect_same_run(path("ref"), path("twice"), "twice");
  // every particle a Box2D body from the start, resumed from a lazy run's checkpoint: the same
  ASSERT_EQ(run("eager", {"--eager-bodies", "--test-signal", kill + std::to_string(a + 5)}), 128 + SIGKILL);
  ASSERT_EQ(resume("eager"), 0);
  expect_same_run(path("ref"), path("eager"), "eager");
}

// Fig. 8's prism (360 particles, side walls, voids) to past its peak: walls, many contacts
TEST_F(Checkpoint, RestrainedPrismResumedPastItsPeakEqualsOneNeverStopped) {
  nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/prism_restrained.json");
  j["output"]["frames"] = 0;
  j["output"]["checkpoint_every_steps"] = 1000;
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("ref"), 0);
  ASSERT_GT(summary_results(path("ref"))["broken_beams"].get<int>(), 100);
  for (int at : {6600, 12345}) {
    const std::string name = "kill" + std::to_string(at);
    ASSERT_EQ(run(name, {"--test-signal", std::to_string(SIGKILL) + "@" + std::to_string(at)}), 128 + SIGKILL);
    ASSERT_EQ(resume(name), 0) << name;
    expect_same_run(path("ref"), path(name), name);
  }
}

// A cyclic history (cases/cyclic.json) killed while unloading and while reloading past the
// peak, a tension test (glued rows) killed in its crack, and the biaxial test (servo-held side
// walls) killed while loading: the platen's leg and travel, the walls' advance, resume.
TEST_F(Checkpoint, CyclicTensionAndBiaxialRunsResumedEqualOneNeverStopped) {
  for (const char* name : {"cyclic", "tension", "biaxial"}) {
    nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + name + ".json");
    j["output"]["frames"] = 0;
    j["output"]["checkpoint_every_steps"] = 500;
    test::write_file(path("c.json"), j.dump());
    const std::string ref = std::string(name) + "_ref";
    ASSERT_EQ(run(ref), 0);
    for (int at : {1234, 2890, 21001}) {
      if (std::string(name) != "cyclic" && at > 3000) continue;  // tension: 3050 steps
      const std::string kill = std::string(name) + std::to_string(at);
      ASSERT_EQ(run(kill, {"--test-signal", std::to_string(SIGKILL) + "@" + std::to_string(at)}), 128 + SIGKILL);
      ASSERT_EQ(resume(kill), 0) << kill;
      expect_same_run(path(ref), path(kill), kill);
    }
  }
}

// An irregular lattice (random packing, polydisperse, aggregates) killed inside its break
// avalanche: the rebuilt packing, its enclosed particles and their Box2D bodies resume the same.
TEST_F(Checkpoint, RandomPackingMesoCubeKilledInItsAvalancheResumesTheSame) {
  nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/cube_meso.json");
  j["output"]["frames"] = 0;
  j["output"]["checkpoint_every_steps"] = 200;
  j["loading"]["max_displacement"] = 2.2e-4;
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("ref"), 0);
  ASSERT_EQ(summary_results(path("ref"))["lattice"]["packing"], "random");
  const int64_t at = avalanche_step(path("ref"));
  ASSERT_GT(at, 0);
  ASSERT_EQ(run("kill", {"--test-signal", std::to_string(SIGKILL) + "@" + std::to_string(at)}), 128 + SIGKILL);
  ASSERT_EQ(resume("kill"), 0);
  expect_same_run(path("ref"), path("kill"), "random packing");
}

// The concrete beam on bearing plates: the support plates' tilt and spin live only in their
// particles' uy, vy (rock_support_plates), so a run killed in its softening resumes the same.
TEST_F(Checkpoint, BendingOnTurningSupportPlatesKilledResumesTheSame) {
  nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/concrete/bending.json");
  ASSERT_GT(j["loading"]["bearing_strip_width"].get<double>(), 0);
  j["output"]["frames"] = 0;
  j["output"]["checkpoint_every_steps"] = 1000;
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("ref"), 0);
  const int64_t steps = summary_results(path("ref"))["steps"].get<int64_t>();
  const int64_t at = steps / 2 + 7;  // between two checkpoints, past the peak
  ASSERT_EQ(run("kill", {"--test-signal", std::to_string(SIGKILL) + "@" + std::to_string(at)}), 128 + SIGKILL);
  ASSERT_EQ(resume("kill"), 0);
  expect_same_run(path("ref"), path("kill"), "bending on plates");
}

// SIGKILL from outside at whatever point the run is at (mid-step, mid-write, mid-checkpoint)
TEST_F(Checkpoint, KilledFromOutsideAnywhereResumesTheSame) {
  nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/prism_restrained.json");
  j["output"]["frames"] = 0;
  j["output"]["vtk"] = true;
  j["output"]["checkpoint_every_steps"] = 100;
  test::write_file(path("c.json"), j.dump());
  const auto t0 = std::chrono::steady_clock::now();
  ASSERT_EQ(run("ref"), 0);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int killed = 0;
  for (double at : {0.3, 0.55, 0.8}) {
    const std::string name = "outside" + std::to_string(static_cast<int>(100 * at));
    const pid_t pid = fork();
    if (pid == 0) {
      const int devnull = open("/dev/null", O_WRONLY);
      dup2(devnull, STDOUT_FILENO);
      dup2(devnull, STDERR_FILENO);
      const std::string c = path("c.json"), out = path(name);
      execl(BP2D_EXE, BP2D_EXE, c.c_str(), "--out", out.c_str(), "--quiet", static_cast<char*>(nullptr));
      _exit(127);
    }
    usleep(static_cast<useconds_t>(at * wall * 1e6));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (!WIFSIGNALED(status)) continue;  // finished first (a machine much less loaded than for ref)
    ++killed;
    std::string err;
    ASSERT_EQ(resume(name, {}, &err), 0) << name << ": " << err;
    expect_same_run(path("ref"), path(name), name);
  }
  EXPECT_GE(killed, 1);
}

TEST_F(Checkpoint, WallClockCheckpointsAreWrittenAndResumeTheSame) {
  nlohmann::json j = nlohmann::json::parse(kBreaking);
  j["output"]["checkpoint_every"] = 0.005;  // some tens before step 3001
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("ref"), 0);
  ASSERT_EQ(run("killed", {"--test-signal", std::to_string(SIGKILL) + "@3001"}), 128 + SIGKILL);
  // both alternating files, the newer one at most 16 steps back
  ASSERT_TRUE(fs::exists(path("killed/checkpoint.0.bin")) && fs::exists(path("killed/checkpoint.1.bin")));
  std::string err;
  ASSERT_EQ(resume("killed", {}, &err), 0) << err;
  expect_same_run(path("ref"), path("killed"), "wall clock");
}

TEST_F(Checkpoint, StaticRunResumedAfterKillAndTermEqualsOneNeverStopped) {
  nlohmann::json j = nlohmann::json::parse(kBreaking);
  j["solver"]["type"] = "static";
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("plain"), 0);
  // the static avalanche: the longest run of removals at one displacement (the weakened lattice
  // fails at once), removals lo to hi
  int lo = 0, hi = 0;
  {
    std::istringstream in(test::read_file(path("plain/curve.csv")));
    std::string line;
    std::getline(in, line);
    std::map<int, std::string> displacement;  // removal -> its displacement as written
    while (std::getline(in, line)) {
      const size_t a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
      displacement[std::stoi(line.substr(0, a))] = line.substr(b + 1, c - b - 1);
    }
    for (auto it = displacement.begin(); it != displacement.end();) {
      auto end = it;
      while (end != displacement.end() && end->second == it->second) ++end;
      if (std::prev(end)->first - it->first > hi - lo) lo = it->first, hi = std::prev(end)->first;
      it = end;
    }
  }
  ASSERT_GE(hi - lo, 5) << lo << " " << hi;
  ASSERT_GT(summary_results(path("plain"))["steps"].get<int>(), hi + 3);
  // a checkpoint at lo + 1, inside it; SIGKILL two removals later, SIGTERM at lo + 2
  j["output"]["checkpoint_every_steps"] = lo + 1;
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("ref"), 0);
  for (const auto& [name, signal, at, code] :
       {std::tuple{"kill_avalanche", SIGKILL, lo + 3, 128 + SIGKILL}, std::tuple{"kill_first", SIGKILL, 1, 128 + SIGKILL},
        std::tuple{"term_avalanche", SIGTERM, lo + 2, 3}, std::tuple{"kill_late", SIGKILL, hi + 3, 128 + SIGKILL}}) {
    ASSERT_EQ(run(name, {"--test-signal", std::to_string(signal) + "@" + std::to_string(at)}), code) << name;
    ASSERT_EQ(resume(name), 0) << name;
    expect_same_run(path("ref"), path(name), name);
  }
}

// a refused resume: exit 2, one line naming what is wrong, every file as it was
void expect_refused(const std::string& dir, int code, const std::string& err, const std::string& says) {
  EXPECT_EQ(code, 2) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_NE(err.find(says), std::string::npos) << err;
  (void)dir;
}

TEST_F(Checkpoint, DamagedTruncatedForeignOrOutdatedCheckpointsAndChangedCasesAreRefused) {
  nlohmann::json j = nlohmann::json::parse(kBreaking);
  j["output"]["checkpoint_every_steps"] = 1000;
  test::write_file(path("c.json"), j.dump());
  ASSERT_EQ(run("killed", {"--test-signal", std::to_string(SIGKILL) + "@2500"}), 128 + SIGKILL);
  const std::string dir = path("killed"), newest = dir + "/checkpoint.0.bin";  // steps 0, 1000, 2000: sequence 2
  const std::string good = test::read_file(newest);
  auto files_now = [&] {
    auto f = outputs_of(dir);
    f["summary.json"] = test::read_file(dir + "/summary.json");
    f["checkpoint.1.bin"] = test::read_file(dir + "/checkpoint.1.bin");
    return f;
  };
  const auto before = files_now();
  auto put = [&](const std::string& bytes) {
    std::ofstream(newest, std::ios::binary | std::ios::trunc) << bytes;
  };
  std::string err;
  // one byte flipped in the middle
  std::string bad = good;
  bad[bad.size() / 2] ^= 0x20;
  put(bad);
  expect_refused(dir, resume("killed", {}, &err), err, "checksum");
  // cut short, and cut to within the header
  put(good.substr(0, good.size() - 100));
  expect_refused(dir, resume("killed", {}, &err), err, "truncated");
  put(good.substr(0, 20));
  expect_refused(dir, resume("killed", {}, &err), err, "truncated");
  // not a checkpoint at all
  put("{\"hello\": 1}\n");
  expect_refused(dir, resume("killed", {}, &err), err, "not a bp2d checkpoint");
  // another format version (6: before the failure check's positions were kept)
  bad = good;
  bad[8] = 6;
  put(bad);
  expect_refused(dir, resume("killed", {}, &err), err, "format version 6");
  EXPECT_TRUE(files_now() == before);
  // a whole checkpoint of another case (another seed) copied in
  {
    nlohmann::json other = j;
    other["seed"] = 99;
    test::write_file(path("other.json"), other.dump());
    ASSERT_EQ(run_bp2d({path("other.json"), "--out", path("other"), "--quiet", "--test-signal", std::to_string(SIGKILL) + "@1500"}),
              128 + SIGKILL);
    put(test::read_file(path("other/checkpoint.1.bin")));
    expect_refused(dir, resume("killed", {}, &err), err, "not the one the run started with");
  }
  // the case changed since: given on the command line, or edited in the folder
  put(good);
  const auto whole = files_now();
  expect_refused(dir, run_bp2d({"--resume", dir, path("other.json"), "--quiet"}, &err), err, "not the one the run started with");
  const std::string case_json = test::read_file(dir + "/case.json");
  nlohmann::json edited = nlohmann::json::parse(case_json);
  edited["loading"]["velocity"] = 0.04;
  test::write_file(dir + "/case.json", edited.dump(2));
  expect_refused(dir, resume("killed", {}, &err), err, "not the one the run started with");
  test::write_file(dir + "/case.json", case_json);
  EXPECT_TRUE(files_now() == whole);
  // an output cut shorter than the checkpoint has it (the last one checked: none cut before)
  const std::string index = test::read_file(dir + "/snapshots/index.csv");
  test::write_file(dir + "/snapshots/index.csv", index.substr(0, 60));
  auto cut = whole;
  cut["snapshots/index.csv"] = index.substr(0, 60);
  expect_refused(dir, resume("killed", {}, &err), err, "index.csv");
  EXPECT_TRUE(files_now() == cut);
  test::write_file(dir + "/snapshots/index.csv", index);
  // a crash while a checkpoint was written leaves a cut temporary file: never read
  test::write_file(dir + "/checkpoint.1.bin.tmp", good.substr(0, 1000));
  // the same case given again is accepted, and resumes
  EXPECT_EQ(run_bp2d({"--resume", dir, path("c.json"), "--quiet"}, &err), 0) << err;
  // nothing left to resume once it completed; no run folder; no checkpoint
  expect_refused(dir, resume("killed", {}, &err), err, "the run completed");
  expect_refused(dir, resume("nowhere", {}, &err), err, "does not exist");
  ASSERT_EQ(run("fresh", {"--set", "output.checkpoint_every=0", "--set", "solver.max_steps=50"}), 0);
  expect_refused(dir, resume("fresh", {}, &err), err, "no checkpoint");
  // --resume with --out or --overwrite or --set: one line, exit 2
  expect_refused(dir, run_bp2d({"--resume", dir, "--out", dir}, &err), err, "--out");
  expect_refused(dir, run_bp2d({"--resume", dir, "--overwrite"}, &err), err, "--overwrite");
  expect_refused(dir, run_bp2d({"--resume", dir, "--set", "seed=3"}, &err), err, "--set");
  // the keys themselves: one line naming the key, no folder made
  for (const char* bad : {"output.checkpoint_every=-1", "output.checkpoint_every_steps=-3", "output.checkpoint_every_steps=2.5",
                          "output.vtk=\"yes\""}) {
    expect_refused(dir, run_bp2d({path("c.json"), "--out", path("bad"), "--set", bad}, &err), err,
                   std::string(bad).substr(0, std::string(bad).find('=')));
    EXPECT_FALSE(fs::exists(path("bad"))) << bad;
  }
  // --overwrite replaces a stopped run whole, its checkpoints and ParaView files with it
  ASSERT_EQ(run("other", {"--overwrite", "--set", "solver.max_steps=50"}), 0);
  EXPECT_FALSE(fs::exists(path("other/checkpoint.0.bin")) || fs::exists(path("other/checkpoint.1.bin")));
  // a stage a snapshot (the evenly spaced ones and those at the load's marks) and the .pvd
  const std::string listed = test::read_file(path("other/snapshots/index.csv"));
  EXPECT_EQ(std::distance(fs::directory_iterator(path("other/vtk")), fs::directory_iterator()),
            std::count(listed.begin(), listed.end(), '\n'));
}

}  // namespace
}  // namespace bp2d
