// SPDX-License-Identifier: MIT
// Tests for app/cli.cpp and engine/run/run.cpp: every bad input gets one line naming the key and
// exit code 2 with no output folder; a good run writes every output; Ctrl-C keeps them.
#include "app/cli.h"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "tests/cli_runner.h"
#include "tests/fixture.h"
#ifdef BP2D_HAVE_RENDER
#include "render/gl_context.h"
#endif

namespace bp2d {
namespace {

namespace fs = std::filesystem;

using test::cli;
using test::CliRun;

using test::kSmall;

struct BadInput {
  const char* what;
  std::string json;          // case file text
  std::vector<std::string> extra;
  const char* key;           // must appear in the message
};

TEST(Cli, BadInputNamesTheKeyExitsTwoAndWritesNothing) {
  test::TempDir tmp("bad");
  const std::vector<BadInput> cases = {
      {"unknown key", R"({"name": "b", "specimen": {"widht": 0.06}})", {}, "specimen.widht"},
      {"unknown top key", R"({"name": "b", "solverr": {}})", {}, "solverr"},
      {"wrong type", R"({"name": "b", "specimen": {"width": "wide"}})", {}, "specimen.width"},
      {"wrong type bool", R"({"name": "b", "failure": {"enabled": 1}})", {}, "failure.enabled"},
      {"negative size", R"({"name": "b", "specimen": {"height": -0.1}})", {}, "specimen.height"},
      {"smaller than a particle", R"({"name": "b", "specimen": {"width": 0.004}})", {}, "specimen.width"},
      {"voids remove everything",
       R"({"name": "b", "specimen": {"width": 0.0075, "height": 0.0094},
           "defects": {"voids": {"count": 1, "radius": 0.0037}}})", {}, "defects.voids"},
      {"too many voids", R"({"name": "b", "defects": {"voids": {"count": 500, "radius": 0.005}}})", {},
       "defects.voids.count"},
      {"step over the limit", R"({"name": "b", "solver": {"dt": 5e-6}})", {}, "solver.dt"},
      {"bad choice", R"({"name": "b", "solver": {"damping_kind": "heavy"}})", {}, "solver.damping_kind"},
      {"not json", R"({"name": "b", )", {}, "not valid JSON"},
      {"bad override", R"({"name": "b"})", {"--set", "specimen.width=-1"}, "specimen.width"},
      {"override unknown key", R"({"name": "b"})", {"--set", "loading.speed=1"}, "loading.speed"},
      {"unknown option", R"({"name": "b"})", {"--fast"}, "--fast"},
  };
  for (const BadInput& b : cases) {
    const std::string file = tmp.str("case.json"), out = tmp.str("out");
    test::write_file(file, b.json);
    std::vector<std::string> args = {file, "--out", out};
    args.insert(args.end(), b.extra.begin(), b.extra.end());
    const CliRun r = cli(args);
    EXPECT_EQ(r.code, 2) << b.what << ": " << r.err;
    EXPECT_NE(r.err.find(b.key), std::string::npos) << b.what << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << b.what << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << b.what;
  }
  EXPECT_EQ(cli({tmp.str("missing.json")}).code, 2);
  EXPECT_EQ(cli({}).code, 2);
}

TEST(Cli, ForceAcceptsAStepOverTheLimit) {
  test::TempDir tmp("force");
  test::write_file(tmp.str("c.json"), R"({"name": "f", "specimen": {"width": 0.02, "height": 0.02},
      "loading": {"max_displacement": 1e-5}, "solver": {"dt": 2e-6}})");
  EXPECT_EQ(cli({tmp.str("c.json"), "--out", tmp.str("o"), "--quiet"}).code, 2);
  EXPECT_EQ(cli({tmp.str("c.json"), "--out", tmp.str("o"), "--quiet", "--force"}).code, 0);
}

// Forced over the limit, the run is caught at the step it blows up, says why in one line, and
// keeps what it wrote.
TEST(Cli, BlowUpIsCaughtAndOutputsKept) {
  test::TempDir tmp("blow");
  test::write_file(tmp.str("c.json"), R"({"name": "b", "solver": {"dt": 2.6e-6}})");
  const CliRun r = cli({tmp.str("c.json"), "--out", tmp.str("o"), "--force"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("blow-up"), std::string::npos) << r.err;
  const auto s = nlohmann::json::parse(test::read_file(tmp.str("o/summary.json")));
  const std::string status = s["status"];
  EXPECT_EQ(status.rfind("failed: ", 0), 0u) << status;
  EXPECT_LT(s["steps"].get<int>(), 2000);
  const std::string curve = test::read_file(tmp.str("o/curve.csv"));
  EXPECT_GE(std::count(curve.begin(), curve.end(), '\n'), 2);
}

// Under --quiet a failure still says why on stderr, in one line (not only in summary.json).
TEST(Cli, QuietStillSaysWhyTheRunFailed) {
  test::TempDir tmp("quietblow");
  test::write_file(tmp.str("c.json"), R"({"name": "b", "solver": {"dt": 2.6e-6}})");
  const CliRun r = cli({tmp.str("c.json"), "--out", tmp.str("o"), "--force", "--quiet"});
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_NE(r.err.find("bp2d b: failed: "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("blow-up"), std::string::npos) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
}

// A value typed in the wrong unit is refused with one line naming the key and the probable unit
// (before: E = 28 Pa blew up asking for a smaller solver.dt; GPa strengths completed unbroken);
// --force runs it as given.
TEST(Cli, UnitSlipsAreRefusedNamingTheKeyAndTheUnit) {
  test::TempDir tmp("units");
  struct Slip {
    std::string set, key, hint;
  };
  const std::vector<Slip> slips = {
      {"materials.matrix.E=28", "materials.matrix.E: 28 Pa", "did you mean 28 GPa = 28e9?"},
      {"materials.matrix.E=28000", "materials.matrix.E: 28000 Pa", "28000 MPa = 28000e6"},
      {"materials.bond.G=13", "materials.bond.G: 13 Pa", "13 GPa = 13e9"},
      {"materials.matrix.tensile_strength=31e9", "materials.matrix.tensile_strength", "31 MPa = 31e6"},
      {"materials.reinforcing.compressive_strength=250e9", "materials.reinforcing.compressive_strength", "250 MPa"},
      {"specimen.density=0.5", "specimen.density", "500 kg/m^3"},
      {"specimen.density=7845000", "specimen.density", "7845 kg/m^3"},
      {"contact.normal_stiffness=260", "contact.normal_stiffness: 260 N/m", "260 kN/mm = 260e6"},
  };
  test::write_file(tmp.str("c.json"), kSmall);
  for (const Slip& s : slips) {
    const CliRun r = cli({tmp.str("c.json"), "--out", tmp.str("o"), "--quiet", "--set", s.set});
    EXPECT_EQ(r.code, 2) << s.set << ": " << r.err;
    EXPECT_NE(r.err.find(s.key), std::string::npos) << s.set << ": " << r.err;
    EXPECT_NE(r.err.find(s.hint), std::string::npos) << s.set << ": " << r.err;
    EXPECT_NE(r.err.find("--force"), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << s.set << ": " << r.err;
    EXPECT_FALSE(fs::exists(tmp.str("o"))) << s.set;
  }
  // --force: the case runs as given (the strength above E: no beam breaks)
  const CliRun f = cli({tmp.str("c.json"), "--out", tmp.str("f"), "--quiet", "--force", "--set",
                        "materials.matrix.tensile_strength=31e9"});
  EXPECT_EQ(f.code, 0) << f.err;
  // the shipped cases pass
  for (const char* name : {"cube", "prism_voids", "tension", "brazilian", "bending", "biaxial", "cyclic", "sandstone",
                           "concrete_meso"}) {
    const nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + name + ".json");
    EXPECT_EQ(unit_slip(parse_case(j)), "") << name;
  }
}

TEST(Cli, RunWritesEveryOutput) {
  test::TempDir tmp("run");
  test::write_file(tmp.str("c.json"), kSmall);
  const CliRun r = cli({tmp.str("c.json"), "--out", tmp.str("o"), "--set", "output.snapshots=4"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"curve.csv", "cracks.csv", "summary.json", "case.json", "model.bin", "snapshots/index.csv",
                        "snapshots/snap_0000.bin", "snapshots/snap_0004.bin", "snapshots/snap_0005.bin"})
    EXPECT_TRUE(fs::exists(tmp.str("o/") + f)) << f;
  const auto s = nlohmann::json::parse(test::read_file(tmp.str("o/summary.json")));
  for (const char* k : {"case", "particles", "beams", "steps", "dt_s", "wall_s", "peak_load_N", "peak_stress_Pa",
                        "displacement_at_peak_m", "broken_beams", "young_modulus_Pa", "status"})
    EXPECT_TRUE(s.contains(k)) << k;
  EXPECT_EQ(s["status"], "completed");
  EXPECT_EQ(s["steps"], 400);
  const std::string curve = test::read_file(tmp.str("o/curve.csv"));
  EXPECT_EQ(curve.substr(0, curve.find('\n')), "step,time_s,displacement_m,load_N,stress_Pa,broken_beams,kinetic_energy_J");
  EXPECT_GE(std::count(curve.begin(), curve.end(), '\n'), 41);
  const std::string cracks = test::read_file(tmp.str("o/cracks.csv"));
  EXPECT_EQ(cracks.substr(0, cracks.find('\n')), "step,time_s,displacement_m,beam,i,j,x_m,y_m,type,mode,sigma_Pa,strength_Pa");
  // the effective case reads back as a case
  EXPECT_EQ(cli({tmp.str("o/case.json"), "--out", tmp.str("o2"), "--quiet"}).code, 0);
}

#ifdef BP2D_HAVE_RENDER
// A run that asks for no image creates no GL context and writes no PNG; one that asks does both.
TEST(Cli, ImagesOnlyWhenAsked) {
  test::TempDir tmp("img");
  test::write_file(tmp.str("c.json"), kSmall);
  const int before = render::gl_contexts_created();
  ASSERT_EQ(cli({tmp.str("c.json"), "--out", tmp.str("none"), "--quiet"}).code, 0);
  EXPECT_EQ(render::gl_contexts_created(), before);
  for (const auto& e : fs::recursive_directory_iterator(tmp.str("none")))
    EXPECT_NE(e.path().extension(), ".png") << e.path();
  ASSERT_EQ(cli({tmp.str("c.json"), "--out", tmp.str("some"), "--quiet", "--frames", "2"}).code, 0);
  EXPECT_GT(render::gl_contexts_created(), before);
  EXPECT_TRUE(fs::exists(tmp.str("some/crack_history.png")));
  EXPECT_TRUE(fs::exists(tmp.str("some/curve.png")));
  // a run with cracks also gets the box-counting plot (Fig. 9)
  const std::string cube = std::string(BP2D_SOURCE_DIR) + "/cases/cube.json";
  ASSERT_EQ(cli({cube, "--out", tmp.str("cube"), "--quiet", "--frames", "2", "--set", "loading.max_displacement=3e-4"}).code, 0);
  EXPECT_TRUE(fs::exists(tmp.str("cube/fractal.png")));
}
#endif

// solver.type = static (linear solves, one beam removed at a time) on the shipped cube against
// the dynamic solver: the same elastic slope (2 %: the dynamic one is fitted between 10 and 50 %
// of the peak) and a peak of the same size (15 %: no dynamics, no contact after breakage).
TEST(Cli, StaticLatticeSolverAgreesWithTheDynamicOne) {
  test::TempDir tmp("static");
  const std::string c = std::string(BP2D_SOURCE_DIR) + "/cases/cube.json";
  ASSERT_EQ(cli({c, "--out", tmp.str("dyn"), "--quiet", "--set", "output.frames=0"}).code, 0);
  ASSERT_EQ(cli({c, "--out", tmp.str("sta"), "--quiet", "--set", "output.frames=0", "--set", "solver.type=static"}).code, 0);
  const auto d = nlohmann::json::parse(test::read_file(tmp.str("dyn/summary.json")));
  const auto s = nlohmann::json::parse(test::read_file(tmp.str("sta/summary.json")));
  const double Ed = d["young_modulus_Pa"], Es = s["young_modulus_Pa"], Pd = d["peak_stress_Pa"], Ps = s["peak_stress_Pa"];
  std::printf("  initial modulus: dynamic %.4g Pa, static %.4g Pa; peak: dynamic %.4g Pa, static %.4g Pa\n", Ed, Es, Pd, Ps);
  EXPECT_NEAR(Es, Ed, 0.02 * Ed);
  EXPECT_NEAR(Ps, Pd, 0.15 * Pd);
  EXPECT_GT(s["broken_beams"].get<int>(), 10);
  const std::string cracks = test::read_file(tmp.str("sta/cracks.csv"));
  EXPECT_EQ(static_cast<int>(std::count(cracks.begin(), cracks.end(), '\n')) - 1, s["broken_beams"].get<int>());
}

TEST(Cli, HelpAndVersion) {
  testing::internal::CaptureStdout();
  EXPECT_EQ(cli({"--help"}).code, 0);
  const std::string help = testing::internal::GetCapturedStdout();
  EXPECT_NE(help.find("usage: bp2d"), std::string::npos);
  // every laboratory test, and where the case keys are
  EXPECT_EQ(help.find("Simulates uniaxial compression"), std::string::npos);
  for (const char* t : {"compression", "tension", "brazilian", "bending", "biaxial", "loading.history", "Case files"})
    EXPECT_NE(help.find(t), std::string::npos) << t;
  testing::internal::CaptureStdout();
  EXPECT_EQ(cli({"--version"}).code, 0);
  EXPECT_NE(testing::internal::GetCapturedStdout().find("bp2d "), std::string::npos);
}

// Ctrl-C on the real executable: status interrupted, every file kept and complete up to there.
TEST(Cli, InterruptKeepsEveryOutput) {
  test::TempDir tmp("int");
  test::write_file(tmp.str("c.json"), R"({"name": "long", "loading": {"velocity": 0.0001, "max_displacement": 1e-3},
      "solver": {"dt": 1e-6}})");
  const pid_t pid = fork();
  if (pid == 0) {
    dup2(open(tmp.str("err").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), STDERR_FILENO);
    execl(BP2D_EXE, BP2D_EXE, tmp.str("c.json").c_str(), "--out", tmp.str("o").c_str(), "--quiet", (char*)nullptr);
    _exit(127);
  }
  // wait until it is running (curve.csv has rows), then interrupt
  for (int k = 0; k < 200; ++k) {
    usleep(20000);
    const std::string c = test::read_file(tmp.str("o/curve.csv"));
    if (std::count(c.begin(), c.end(), '\n') > 20) break;
  }
  kill(pid, SIGINT);
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 3);  // interrupted: told apart from completed
  const auto s = nlohmann::json::parse(test::read_file(tmp.str("o/summary.json")));
  EXPECT_EQ(s["status"], "interrupted");
  // said on stderr under --quiet too
  const std::string err = test::read_file(tmp.str("err"));
  EXPECT_NE(err.find("bp2d long: interrupted by a signal"), std::string::npos) << err;
  const std::string curve = test::read_file(tmp.str("o/curve.csv"));
  EXPECT_GT(std::count(curve.begin(), curve.end(), '\n'), 20);
  EXPECT_EQ(curve.back(), '\n');
}

// Inverse analysis on a small specimen: both targets met within 2 %, and the written case, run
// again, gives them.
TEST(Cli, CalibrateMeetsItsTargets) {
  test::TempDir tmp("cal");
  test::write_file(tmp.str("c.json"), R"({"name": "cal", "specimen": {"width": 0.03, "height": 0.03},
      "loading": {"max_displacement": 3e-4}, "solver": {"dt": 1e-6}})");
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-modulus", "9e9", "--target-strength", "25e6",
                        "--out", tmp.str("cal")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("matched"), std::string::npos) << r.err;
  ASSERT_EQ(cli({tmp.str("cal/calibrated.json"), "--out", tmp.str("check"), "--quiet"}).code, 0);
  const auto s = nlohmann::json::parse(test::read_file(tmp.str("check/summary.json")));
  EXPECT_NEAR(s["young_modulus_Pa"].get<double>(), 9e9, 0.02 * 9e9);
  EXPECT_NEAR(s["peak_stress_Pa"].get<double>(), 25e6, 0.02 * 25e6);
  EXPECT_EQ(cli({"calibrate", tmp.str("c.json"), "--target-modulus", "abc"}).code, 2);
}

}  // namespace
}  // namespace bp2d
