// SPDX-License-Identifier: MIT
// Tests for engine/run/run_folder.cpp, engine/io/outputs.cpp and engine/run/stop_signals.cpp: bp2d never
// destroys a folder it did not write, never says `completed` over cut files, refuses a second
// run into a folder being written, keeps a killed run's summary current, and tells an
// interrupted run from a completed one by its exit code.
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/run/run_folder.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "app/cli.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;

using test::cli;
using test::CliRun;

using test::kSmall;
// runs for hours unless stopped
const char* kLong = R"({"name": "long", "specimen": {"width": 0.02, "height": 0.02},
                        "loading": {"velocity": 0.0001, "max_displacement": 1e-3}, "solver": {"dt": 1e-6},
                        "output": {"snapshots": 100000}})";

nlohmann::json summary_of(const std::string& dir) { return nlohmann::json::parse(test::read_file(dir + "/summary.json")); }

// a test's tmpfs goes at scope exit, even when an assertion ends the test early
struct Unmount {
  std::string path;
  ~Unmount() { umount(path.c_str()); }
};

// waits until the run in `dir` has written `rows` curve rows
bool wait_rows(const std::string& dir, int rows) {
  for (int k = 0; k < 500; ++k) {
    const std::string c = test::read_file(dir + "/curve.csv");
    if (std::count(c.begin(), c.end(), '\n') > rows) return true;
    usleep(20000);
  }
  return false;
}

TEST(OutputFolder, ANameIsAPlainFileName) {
  test::TempDir tmp("name");
  test::write_file(tmp.str("c.json"), kSmall);
  const fs::path cwd = fs::current_path();
  fs::current_path(tmp.path);
  test::write_file("curve.csv", "mine\n");
  fs::create_directories("snapshots");
  test::write_file("snapshots/keep.bin", "mine");
  for (const char* name : {"..", ".", "a/b", "../x"}) {
    const CliRun r = cli({"c.json", "--quiet", "--set", std::string("name=\"") + name + "\""});
    EXPECT_EQ(r.code, 2) << name << ": " << r.err;
    EXPECT_NE(r.err.find("name"), std::string::npos) << r.err;
  }
  EXPECT_EQ(test::read_file("curve.csv"), "mine\n");
  EXPECT_TRUE(fs::exists("snapshots/keep.bin"));
  // the default folder out/<name>, relative, when neither out/ nor it exists yet
  const CliRun r = cli({"c.json", "--quiet"});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists("out/small/summary.json"));
  EXPECT_EQ(cli({"c.json", "--quiet", "--out", "a/b/c"}).code, 0);
  fs::current_path(cwd);
}

TEST(OutputFolder, AFolderThatIsNotARunIsNeverTouched) {
  test::TempDir tmp("foreign");
  test::write_file(tmp.str("c.json"), kSmall);
  fs::create_directories(tmp.str("photos/snapshots"));
  test::write_file(tmp.str("photos/snapshots/photo.jpg"), "jpeg");
  for (bool overwrite : {false, true}) {
    std::vector<std::string> args = {tmp.str("c.json"), "--out", tmp.str("photos"), "--quiet"};
    if (overwrite) args.push_back("--overwrite");
    const CliRun r = cli(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("no bp2d run"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_EQ(test::read_file(tmp.str("photos/snapshots/photo.jpg")), "jpeg");
  EXPECT_EQ(fs::directory_iterator(tmp.str("photos")) == fs::directory_iterator(), false);
  EXPECT_FALSE(fs::exists(tmp.str("photos/.bp2d-run")));
  // an existing file, an empty folder
  test::write_file(tmp.str("file"), "x");
  EXPECT_EQ(cli({tmp.str("c.json"), "--out", tmp.str("file"), "--quiet"}).code, 2);
  EXPECT_EQ(test::read_file(tmp.str("file")), "x");
  fs::create_directories(tmp.str("empty"));
  EXPECT_EQ(cli({tmp.str("c.json"), "--out", tmp.str("empty"), "--quiet"}).code, 0);
}

TEST(OutputFolder, AnUnwritablePathIsRefusedNamingOut) {
  EXPECT_THROW(check_run_folder(std::string("a\0b", 3), false, "--out"), CaseError);
  EXPECT_THROW(check_run_folder("", false, "--out"), CaseError);
  if (geteuid() != 0) GTEST_SKIP() << "mounting a read-only tmpfs needs root";
  test::TempDir tmp("ro");
  test::write_file(tmp.str("c.json"), kSmall);
  const std::string mnt = tmp.str("mnt");
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", MS_RDONLY, "size=64k") != 0) GTEST_SKIP() << "cannot mount a tmpfs here";
  const Unmount unmount{mnt};
  for (const std::string& out : {mnt, mnt + "/new/run"}) {
    const CliRun r = cli({tmp.str("c.json"), "--out", out, "--quiet"});
    EXPECT_EQ(r.code, 2) << out << ": " << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("Read-only file system"), std::string::npos) << r.err;
  }
}

TEST(OutputFolder, AnEarlierRunIsReplacedOnlyWithOverwriteAndWhole) {
  test::TempDir tmp("rerun");
  test::write_file(tmp.str("c.json"), kSmall);
  const std::string out = tmp.str("o");
  ASSERT_EQ(cli({tmp.str("c.json"), "--out", out, "--quiet", "--frames", "2", "--set", "output.snapshots=4"}).code, 0);
#ifdef BP2D_HAVE_RENDER
  ASSERT_TRUE(fs::exists(out + "/crack_history.png"));
#endif
  ASSERT_TRUE(fs::exists(out + "/snapshots/snap_0005.bin"));
  const std::string before = test::read_file(out + "/curve.csv");
  // without --overwrite: refused, nothing touched
  const CliRun r = cli({tmp.str("c.json"), "--out", out, "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("--overwrite"), std::string::npos) << r.err;
  EXPECT_TRUE(fs::exists(out + "/snapshots/snap_0005.bin"));
  // a file the user put there: refused even with --overwrite
  test::write_file(out + "/notes.txt", "mine");
  const CliRun f = cli({tmp.str("c.json"), "--out", out, "--quiet", "--overwrite"});
  EXPECT_EQ(f.code, 2);
  EXPECT_NE(f.err.find("notes.txt"), std::string::npos) << f.err;
  EXPECT_TRUE(fs::exists(out + "/snapshots/snap_0005.bin"));
  fs::remove(out + "/notes.txt");
  // with --overwrite and no images: the old images and the old snapshots go too
  ASSERT_EQ(cli({tmp.str("c.json"), "--out", out, "--quiet", "--overwrite", "--set", "output.snapshots=2"}).code, 0);
  for (const auto& e : fs::recursive_directory_iterator(out)) EXPECT_NE(e.path().extension(), ".png") << e.path();
  // the snapshots are the new run's alone (its evenly spaced ones and those at the load's marks)
  const std::string index = test::read_file(out + "/snapshots/index.csv");
  const long listed = std::count(index.begin(), index.end(), '\n') - 1;
  EXPECT_EQ(std::distance(fs::directory_iterator(out + "/snapshots"), fs::directory_iterator()), listed + 1);
  EXPECT_FALSE(fs::exists(out + "/snapshots/snap_" + std::string(4 - std::to_string(listed).size(), '0') + std::to_string(listed) + ".bin"));
  EXPECT_TRUE(fs::exists(out + "/snapshots/snap_0003.bin"));
  EXPECT_EQ(test::read_file(out + "/curve.csv"), before);  // the same case gives the same bytes
}

// A disk that fills up during the run (a 200 KB tmpfs, filled by another file once the run has
// started): exit 1 and `failed: <file>: No space left on device` wherever it can still be
// written, never `completed`. Outputs that could never fit are refused before the run (exit 2).
TEST(OutputFolder, AFullDiskFailsTheRunAndSaysWhichFile) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  test::TempDir tmp("full");
  const std::string mnt = tmp.str("mnt");
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=200k") != 0) GTEST_SKIP() << "cannot mount a tmpfs here";
  const Unmount unmount{mnt};
  test::write_file(tmp.str("c.json"), kLong);
  const CliRun big = cli({tmp.str("c.json"), "--out", mnt + "/o", "--quiet"});
  EXPECT_EQ(big.code, 2) << big.err;
  EXPECT_NE(big.err.find("output.snapshots"), std::string::npos) << big.err;
  EXPECT_FALSE(fs::exists(mnt + "/o"));
  const pid_t pid = test::spawn_bp2d({tmp.str("c.json"), "--out", mnt + "/o", "--quiet", "--set", "output.snapshots=20", "--set",
                          "output.curve_every=5000"});
  ASSERT_TRUE(wait_rows(mnt + "/o", 2));
  {
    std::ofstream filler(mnt + "/filler", std::ios::binary);
    const std::string block(4096, 'x');
    while (filler.write(block.data(), block.size())) filler.flush();
  }
  const int code = test::wait_exit(pid);
  EXPECT_EQ(code, 1);
  std::string status = "(no summary)";
  try {
    status = summary_of(mnt + "/o")["status"];
  } catch (...) {
  }
  std::printf("  on a 200 KB tmpfs filled during the run: exit %d, status %s\n", code, status.c_str());
  EXPECT_NE(status.find("failed: "), std::string::npos) << status;
  EXPECT_NE(status.find("No space left on device"), std::string::npos) << status;
}

// A file size limit (portable, no root): the first write past it fails the run, which says so.
TEST(OutputFolder, AFailedWriteFailsTheRunAndSaysWhichFile) {
  test::TempDir tmp("fsize");
  test::write_file(tmp.str("c.json"), R"({"name": "big", "specimen": {"width": 0.02, "height": 0.02},
      "loading": {"max_displacement": 4e-4}, "solver": {"dt": 1e-6}, "output": {"curve_every": 1}})");
  const pid_t pid = test::spawn_bp2d({tmp.str("c.json"), "--out", tmp.str("o"), "--quiet"}, "", 100 * 1024);
  EXPECT_EQ(test::wait_exit(pid), 1);
  const auto s = summary_of(tmp.str("o"));
  const std::string status = s["status"];
  EXPECT_EQ(status.rfind("failed: ", 0), 0u) << status;
  // energy.csv, with every curve row and longer rows, is the file that reaches the limit first
  EXPECT_NE(status.find("energy.csv"), std::string::npos) << status;
  EXPECT_NE(status.find("File too large"), std::string::npos) << status;
}

TEST(OutputFolder, ASecondRunIntoTheSameFolderIsRefusedWhileTheFirstWrites) {
  test::TempDir tmp("lock");
  test::write_file(tmp.str("long.json"), kLong);
  test::write_file(tmp.str("c.json"), kSmall);
  const std::string out = tmp.str("o");
  const pid_t first = test::spawn_bp2d({tmp.str("long.json"), "--out", out, "--quiet"});
  ASSERT_TRUE(wait_rows(out, 5));
  const CliRun second = cli({tmp.str("c.json"), "--out", out, "--quiet", "--overwrite"});
  EXPECT_EQ(second.code, 2);
  EXPECT_NE(second.err.find("another bp2d run"), std::string::npos) << second.err;
  // killed, the first run's lock goes with it; its summary says how far it got
  ASSERT_TRUE(wait_rows(out, 60));
  kill(first, SIGKILL);
  EXPECT_EQ(test::wait_exit(first), 128 + SIGKILL);
  const auto s = summary_of(out);
  EXPECT_EQ(s["status"], "running");
  EXPECT_GT(s["steps"].get<int64_t>(), 0);
  for (const char* k : {"bp2d_version", "git_hash", "command_line", "host", "started_utc"})
    EXPECT_TRUE(s["provenance"].contains(k)) << k;
  EXPECT_NE(s["provenance"]["command_line"].get<std::string>().find("long.json"), std::string::npos);
  EXPECT_EQ(cli({tmp.str("c.json"), "--out", out, "--quiet", "--overwrite"}).code, 0);
  EXPECT_EQ(summary_of(out)["status"], "completed");
}

TEST(OutputFolder, InterruptedHasItsOwnExitCodeOnBothSolvers) {
  test::TempDir tmp("sigs");
  test::write_file(tmp.str("long.json"), kLong);
  for (const char* solver : {"dynamic", "static"}) {
    const std::string out = tmp.str(std::string("o_") + solver);
    std::vector<std::string> args = {tmp.str("long.json"), "--out", out, "--quiet", "--set",
                                     std::string("solver.type=") + solver};
    if (std::string(solver) == "static")  // a big lattice, so the removals take a while
      args.insert(args.end(), {"--set", "specimen.width=0.2", "--set", "specimen.height=0.2", "--set", "output.snapshots=4"});
    const pid_t pid = test::spawn_bp2d(args);
    ASSERT_TRUE(wait_rows(out, std::string(solver) == "static" ? 3 : 5)) << solver;
    kill(pid, std::string(solver) == "static" ? SIGINT : SIGTERM);  // Ctrl-C on the static solver too
    EXPECT_EQ(test::wait_exit(pid), 3) << solver;
    const auto s = summary_of(out);
    EXPECT_EQ(s["status"], "interrupted") << solver;
    EXPECT_EQ(s["stop_reason"], "interrupted by a signal") << solver;
  }
}

TEST(OutputFolder, AWallClockLimitStopsTheRunCleanly) {
  test::TempDir tmp("wall");
  test::write_file(tmp.str("long.json"), kLong);
  const CliRun r = cli({tmp.str("long.json"), "--out", tmp.str("o"), "--set", "solver.max_wall_s=0.5", "--set",
                        "loading.velocity=1e-7", "--set", "solver.max_steps=100000000000", "--set",
                        "output.curve_every=1000000000"});
  EXPECT_EQ(r.code, 3) << r.err;
  const auto s = summary_of(tmp.str("o"));
  EXPECT_EQ(s["status"], "interrupted");
  EXPECT_EQ(s["stop_reason"], "solver.max_wall_s reached");
  EXPECT_LT(s["wall_s"].get<double>(), 30.0);  // stopped near the limit, not run on (a hang guard)
  // the estimate, before the run has got far: ten billion steps, hours
  EXPECT_NE(r.err.find("about 10000000000 steps"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("solver.max_wall_s or Ctrl-C"), std::string::npos) << r.err;
  EXPECT_EQ(s["estimated_steps"], 10000000000);
  EXPECT_GT(s["estimated_wall_s"].get<double>(), 3600);
}

TEST(OutputFolder, APlatenThatJumpsPastTheStopIsRefused) {
  test::TempDir tmp("fast");
  test::write_file(tmp.str("c.json"), kSmall);
  for (const char* v : {"1e300", "1000", "1"}) {
    const CliRun r = cli({tmp.str("c.json"), "--out", tmp.str("o"), "--set", std::string("loading.velocity=") + v});
    EXPECT_EQ(r.code, 2) << v << ": " << r.err;
    EXPECT_NE(r.err.find("loading.velocity"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(tmp.str("o")));
  }
}

}  // namespace
}  // namespace bp2d
