// SPDX-License-Identifier: MIT
// Tests for what a run, a resume and the image stage write and refuse (engine/run/run.cpp,
// engine/run/run_folder.cpp, engine/io/outputs.cpp, engine/run/checkpoint.cpp, engine/io/manifest.cpp): a
// resume never writes through a link planted in the folder and refuses an output changed since
// its checkpoint; a run is `completed` only once its images exist, and a kill or a signal while
// they are drawn leaves a run that --resume finishes; --overwrite removes only what the journal
// names.
#include <signal.h>
#include <sys/mount.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <fcntl.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <functional>
#include <map>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/run_outputs.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;

// 6,000 steps with breaks, five snapshots and ParaView files: a whole run in a fraction of a second
const char* kRun = R"({"name": "safe", "specimen": {"width": 0.03, "height": 0.03},
                       "loading": {"max_displacement": 3e-4}, "solver": {"dt": 1e-6},
                       "output": {"snapshots": 5, "vtk": true}})";

struct Exe {
  int code;
  std::string err;
};

// the executable in a child; killed (and reported as 128 + SIGKILL) if it runs past `timeout_s`
Exe exe(const std::vector<std::string>& args, double timeout_s = 120, long fsize_limit = 0) {
  const std::string err_path = fs::temp_directory_path() / ("run_safety_err_" + std::to_string(getpid()));
  const pid_t pid = test::spawn_bp2d(args, err_path, fsize_limit);
  int status = 0;
  const auto t0 = std::chrono::steady_clock::now();
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > timeout_s) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  Exe r{WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status), test::read_file(err_path)};
  fs::remove(err_path);
  return r;
}

nlohmann::json summary_of(const std::string& dir) { return nlohmann::json::parse(test::read_file(dir + "/summary.json")); }

class RunSafety : public testing::Test {
 protected:
  test::TempDir tmp{"run_safety"};
  std::string path(const std::string& name) const { return tmp.str(name); }
  void SetUp() override { test::write_file(path("c.json"), kRun); }
  Exe run(const std::string& name, std::vector<std::string> extra = {}) {
    std::vector<std::string> args{path("c.json"), "--out", path(name), "--quiet"};
    args.insert(args.end(), extra.begin(), extra.end());
    return exe(args);
  }
  Exe resume(const std::string& name, double timeout_s = 120) { return exe({"--resume", path(name), "--quiet"}, timeout_s); }
  // a run stopped by SIGTERM at step 3000, with its checkpoint
  void stopped(const std::string& name) {
    ASSERT_EQ(run(name, {"--test-signal", std::to_string(SIGTERM) + "@3000"}).code, 3);
    ASSERT_TRUE(fs::exists(path(name + "/checkpoint.0.bin")));
  }
};

TEST_F(RunSafety, ResumeRefusesEveryLinkPlantedInTheFolderAndWritesNothingThroughIt) {
  const std::string user = path("user.txt"), user_dir = path("user_dir");
  const std::string user_text(44000, 'u');
  fs::create_directories(user_dir);
  struct Plant {
    std::string entry;
    std::function<void(const std::string& at)> plant;
  };
  const std::vector<Plant> plants = {
      {"energy.csv", [&](const std::string& at) { fs::remove(at), fs::create_symlink(user, at); }},
      {"curve.csv", [&](const std::string& at) { fs::remove(at), fs::create_hard_link(user, at); }},
      {"snapshots", [&](const std::string& at) {
         fs::copy(at, user_dir, fs::copy_options::overwrite_existing);
         fs::remove_all(at), fs::create_directory_symlink(user_dir, at);
       }},
      {"summary.json.tmp", [&](const std::string& at) { fs::create_symlink(user, at); }},
      {"vtk/states.pvd", [&](const std::string& at) { fs::remove(at), fs::create_symlink(user, at); }},
      {"checkpoint.0.bin", [&](const std::string& at) {
         fs::remove(at);
         ASSERT_EQ(mkfifo(at.c_str(), 0644), 0);
       }},
  };
  for (const Plant& p : plants) {
    test::write_file(user, user_text);
    const std::string name = "r_" + std::to_string(&p - plants.data());
    stopped(name);
    p.plant(path(name + "/" + p.entry));
    auto listing = [&] {
      std::map<std::string, uintmax_t> l;
      for (const auto& e : fs::directory_iterator(user_dir)) l[e.path().filename()] = fs::file_size(e.path());
      return l;
    };
    const auto user_dir_before = listing();
    const Exe r = resume(name, 30);
    EXPECT_EQ(r.code, 2) << p.entry << ": " << r.err;
    EXPECT_NE(r.err.find(p.entry), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(test::read_file(user), user_text) << p.entry << ": the user's file was written through the link";
    EXPECT_EQ(listing(), user_dir_before) << p.entry;
  }
}

TEST_F(RunSafety, ResumeRefusesOutputsChangedSinceItsCheckpointAndWritesAMissingModelAgain) {
  ASSERT_EQ(run("plain").code, 0);
  // one flipped byte early in curve.csv
  stopped("flip");
  {
    std::string c = test::read_file(path("flip/curve.csv"));
    c[200] = c[200] == '1' ? '2' : '1';
    test::write_file(path("flip/curve.csv"), c);
    const Exe r = resume("flip");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("curve.csv"), std::string::npos) << r.err;
  }
  // a snapshot deleted or changed
  stopped("snap");
  {
    const std::string s = path("snap/snapshots/snap_0000.bin"), bytes = test::read_file(s);
    fs::remove(s);
    Exe r = resume("snap");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("snap_0000.bin"), std::string::npos) << r.err;
    std::string changed = bytes;
    changed[40] ^= 1;
    test::write_file(s, changed);
    r = resume("snap");
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("snap_0000.bin"), std::string::npos) << r.err;
    test::write_file(s, bytes);  // put back, the resume goes on
    r = resume("snap");
    EXPECT_EQ(r.code, 0) << r.err;
    test::expect_same_files(path("plain"), path("snap"), "snap");
  }
  // model.bin is made from the model: deleted, it is written again, the same
  stopped("model");
  fs::remove(path("model/model.bin"));
  const Exe r = resume("model");
  EXPECT_EQ(r.code, 0) << r.err;
  test::expect_same_files(path("plain"), path("model"), "model");
}

TEST_F(RunSafety, ASparseOrForeignCheckpointIsRefusedBeforeItIsRead) {
  stopped("sparse");
  fs::remove(path("sparse/checkpoint.1.bin"));
  // 2 GiB of nothing under the checkpoint's name
  ASSERT_EQ(truncate(path("sparse/checkpoint.0.bin").c_str(), 2LL << 30), 0);
  // read whole, it would not fit in the 1 GiB the child may map
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer reserves more address space than the limit this test sets";
#else
  const pid_t pid = fork();
  if (pid == 0) {
    rlimit as{1LL << 30, 1LL << 30};
    setrlimit(RLIMIT_AS, &as);
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO), dup2(devnull, STDERR_FILENO);
    execl(BP2D_EXE, BP2D_EXE, "--resume", path("sparse").c_str(), "--quiet", static_cast<char*>(nullptr));
    _exit(127);
  }
  EXPECT_EQ(test::wait_exit(pid), 2);
  const Exe r = resume("sparse");
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("checkpoint.0.bin"), std::string::npos) << r.err;
#endif
}

TEST_F(RunSafety, ASignalWhileTheCaseIsReadOrTheSpecimenBuiltIsACleanStopThatWritesNothing) {
  for (const char* when : {"start", "build"})
    for (int sig : {SIGINT, SIGTERM}) {
      const Exe r = run("build", {"--test-signal", std::to_string(sig) + "@" + when});
      EXPECT_EQ(r.code, 3) << when << ": " << r.err;
      EXPECT_FALSE(fs::exists(path("build"))) << "a run stopped before its outputs made its folder";
    }
}

TEST_F(RunSafety, AFifoOrADeviceAsTheCaseFileIsRefusedWithoutWaiting) {
  ASSERT_EQ(mkfifo(path("fifo.json").c_str(), 0644), 0);
  for (const std::string& f : {path("fifo.json"), std::string("/dev/zero")}) {
    const Exe r = exe({f, "--out", path("fifo"), "--quiet"}, 20);
    EXPECT_EQ(r.code, 2) << f << ": " << r.err;
    EXPECT_NE(r.err.find("not a regular file"), std::string::npos) << r.err;
  }
}

TEST_F(RunSafety, TextAfterANulByteInACaseFileIsRefused) {
  const std::string text = std::string(kRun) + std::string(1, '\0') + R"({"name": 5})";
  test::write_file(path("nul.json"), text);
  const Exe r = exe({path("nul.json"), "--out", path("nul"), "--quiet"});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("NUL"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(path("nul")));
}

TEST_F(RunSafety, MoreThreadsThanCoresRunOnTheCoresAndAnEmptyOutIsRefused) {
  const unsigned cores = std::thread::hardware_concurrency();
  const Exe r = run("threads", {"--threads", std::to_string(cores + 1)});
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("cores"), std::string::npos) << r.err;
  const Exe e = exe({path("c.json"), "--out", "", "--quiet"});
  EXPECT_EQ(e.code, 2);
  EXPECT_NE(e.err.find("--out"), std::string::npos) << e.err;
}

TEST_F(RunSafety, OverwriteRemovesOnlyTheFilesTheJournalNames) {
  ASSERT_EQ(run("o").code, 0);
  // a user's file named like bp2d's, where bp2d writes
  test::write_file(path("o/snapshots/snap_0099.bin"), "mine");
  Exe r = run("o", {"--overwrite"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("snap_0099.bin"), std::string::npos) << r.err;
  EXPECT_EQ(test::read_file(path("o/snapshots/snap_0099.bin")), "mine");
  fs::remove(path("o/snapshots/snap_0099.bin"));
  r = run("o", {"--overwrite"});
  EXPECT_EQ(r.code, 0) << r.err;
  // the journal names every file the run wrote
  const std::string journal = test::read_file(path("o/.bp2d-run"));
  for (const auto& e : fs::recursive_directory_iterator(path("o"))) {
    const std::string rel = fs::relative(e.path(), path("o")).string();
    if (rel == ".bp2d-run") continue;
    EXPECT_NE(journal.find("+ " + rel + (e.is_directory() ? "/" : "") + "\n"), std::string::npos) << rel;
  }
}

#ifdef BP2D_HAVE_RENDER
TEST_F(RunSafety, ARunIsCompletedOnlyOnceItsImagesExistAndAResumeDrawsThemAfterAKillOrASignal) {
  const std::vector<std::string> images = {"--set", "output.frames=2"};
  ASSERT_EQ(run("plain", images).code, 0);
  ASSERT_EQ(summary_of(path("plain"))["status"], "completed");
  ASSERT_TRUE(fs::exists(path("plain/frames")));
  for (int sig : {SIGKILL, SIGTERM, SIGINT}) {
    const std::string name = "sig" + std::to_string(sig);
    std::vector<std::string> args = images;
    args.insert(args.end(), {"--test-signal", std::to_string(sig) + "@images"});
    const Exe r = run(name, args);
    EXPECT_EQ(r.code, sig == SIGKILL ? 128 + SIGKILL : 3) << r.err;
    const nlohmann::json s = summary_of(path(name));
    EXPECT_EQ(s["status"], sig == SIGKILL ? "rendering" : "interrupted") << name;
    EXPECT_EQ(s["stage"], "images") << name;
    const Exe again = resume(name);
    EXPECT_EQ(again.code, 0) << name << ": " << again.err;
    EXPECT_EQ(summary_of(path(name))["status"], "completed") << name;
    EXPECT_FALSE(fs::exists(path(name + "/checkpoint.0.bin"))) << name;
    test::expect_same_files(path("plain"), path(name), name);
    EXPECT_EQ(resume(name).code, 2) << "a completed run has nothing to resume";
  }
}

// the images count in the free-space check made before the run: a disk the simulation's outputs
// fit on but its images do not refuses the case, naming the image keys, and writes nothing
TEST_F(RunSafety, TheFreeSpaceCheckCountsTheImages) {
  if (geteuid() != 0) GTEST_SKIP() << "mounting a tmpfs needs root";
  const std::string mnt = path("mnt");
  fs::create_directories(mnt);
  if (mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=3m") != 0) GTEST_SKIP() << "cannot mount a tmpfs here";
  struct Unmount {
    std::string p;
    ~Unmount() { umount(p.c_str()); }
  } unmount{mnt};
  ASSERT_EQ(exe({path("c.json"), "--out", mnt + "/sim", "--quiet"}).code, 0);  // the simulation fits
  fs::remove_all(mnt + "/sim");
  const Exe r = exe({path("c.json"), "--out", mnt + "/img", "--quiet", "--set", "output.frames=4", "--set",
                     "output.image_width=3000"});
  EXPECT_EQ(r.code, 2) << r.err;
  EXPECT_NE(r.err.find("output.frames"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(mnt + "/img"));
}

TEST_F(RunSafety, AFailedWriteWhileTheImagesAreDrawnIsAFailedRunNotACompletedOne) {
  // every simulation output fits in 180 KB; a 3000 px plot does not
  const Exe r = exe({path("c.json"), "--out", path("full"), "--quiet", "--set", "output.frames=2", "--set",
                     "output.image_width=3000"},
                    120, 180000);
  EXPECT_EQ(r.code, 1) << r.err;
  const nlohmann::json s = summary_of(path("full"));
  const std::string status = s["status"];
  EXPECT_EQ(status.rfind("failed: ", 0), 0u) << status;
  EXPECT_NE(status.find(".png"), std::string::npos) << status;
  EXPECT_NE(status.find("File too large"), std::string::npos) << status;
  EXPECT_FALSE(fs::exists(path("full/summary.json.tmp")));
  // no image under its final name is cut: each ends in its IEND chunk
  for (const auto& e : fs::recursive_directory_iterator(path("full"))) {
    if (e.path().extension() != ".png") continue;
    const std::string png = test::read_file(e.path().string());
    ASSERT_GE(png.size(), 12u) << e.path();
    EXPECT_EQ(png.substr(png.size() - 8, 4), "IEND") << e.path() << " is cut";
  }
}
#endif

}  // namespace
}  // namespace bp2d
