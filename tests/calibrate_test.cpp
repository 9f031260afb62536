// SPDX-License-Identifier: MIT
// Tests for app/calibrate.cpp: every material scaled by common factors (a two-phase case keeps
// its ratios), the homogeneous fit as before, the two-target fit (the failure peak and the
// fractal dimension at it) met or reported NOT matched, the fit on two tests (compression and
// direct-tension peaks) met or reported NOT matched, and every bad flag refused with one line.
#include "app/calibrate.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bp2d/bp2d.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::cli;
using test::CliRun;

// the small specimen of cli_test's CalibrateMeetsItsTargets: 6 x 6 particles, ~0.1 s a run
constexpr const char* kSmallCal = R"({"name": "cal", "specimen": {"width": 0.03, "height": 0.03},
    "loading": {"max_displacement": 3e-4}, "solver": {"dt": 1e-6}})";

// Two phases on the small specimen: a 2.5 mm lattice with aggregates, reinforcing beams 2x as
// stiff and 3x as strong as the matrix with their own xi/eta, the bond at 0.6x the matrix.
constexpr const char* kTwoPhase = R"({"name": "two", "specimen": {"width": 0.03, "height": 0.03, "particle_diameter": 0.0025},
    "materials": {
      "matrix": {"E": 28e9, "G": 13e9, "tensile_strength": 31e6, "compressive_strength": 250e6, "eta": 1.6, "xi": 1.2,
                 "strength_scatter": 0.05},
      "reinforcing": {"E": 56e9, "G": 26e9, "tensile_strength": 93e6, "compressive_strength": 750e6, "xi": 1.5},
      "bond": {"tensile_strength": 18.6e6, "compressive_strength": 150e6}},
    "mesostructure": {"aggregates": {"area_fraction": 0.3, "grading": {"type": "fuller", "d_min": 0.005, "d_max": 0.008}}},
    "loading": {"max_displacement": 3e-4, "stop_load_fraction": 0.3}, "solver": {"dt_fraction": 0.9}})";

json summary(const std::string& dir) { return json::parse(test::read_file(dir + "/summary.json")); }

// The calibrated case's materials, every default and inherited value filled in.
std::array<Material, kBeamTypes> materials_of(const std::string& file) {
  return parse_case(read_json_file(file)).materials;
}

TEST(Calibrate, ScalingKeepsTheRatiosOfATwoPhaseCase) {
  test::TempDir tmp("cal_two");
  test::write_file(tmp.str("c.json"), kTwoPhase);
  const auto before = materials_of(tmp.str("c.json"));
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-modulus", "11e9", "--target-strength", "20e6",
                        "--target-ratio", "0.1", "--out", tmp.str("cal")});
  ASSERT_EQ(r.code, 0) << r.err;
  const auto after = materials_of(tmp.str("cal/calibrated.json"));
  // the fit moved something: otherwise the ratios are kept trivially
  EXPECT_GT(std::abs(after[0].E / before[0].E - 1), 0.01) << r.err;
  EXPECT_GT(std::abs(after[0].eta / before[0].eta - 1), 0.01) << r.err;
  for (int t = 0; t < kBeamTypes; ++t) {
    SCOPED_TRACE(to_string(static_cast<BeamType>(t)));
    // one factor for every material: E, G; eta, xi; the compressive strengths
    EXPECT_NEAR(after[t].E / before[t].E, after[0].E / before[0].E, 1e-9);
    EXPECT_NEAR(after[t].G / before[t].G, after[0].G / before[0].G, 1e-9);
    EXPECT_NEAR(after[t].eta / before[t].eta, after[0].eta / before[0].eta, 1e-9);
    EXPECT_NEAR(after[t].xi / before[t].xi, after[0].xi / before[0].xi, 1e-9);
    EXPECT_NEAR(after[t].compressive_strength / before[t].compressive_strength,
                after[0].compressive_strength / before[0].compressive_strength, 1e-9);
    EXPECT_DOUBLE_EQ(after[t].tensile_strength, before[t].tensile_strength);
    EXPECT_NEAR(after[t].xi / after[t].eta, before[t].xi / before[t].eta, 1e-9);  // each one's own xi/eta
  }
  EXPECT_NEAR(after[0].tensile_strength / after[0].compressive_strength, 0.1, 1e-9);
  EXPECT_NEAR(after[1].E / after[0].E, 2, 1e-9);
  EXPECT_NEAR(after[2].E / after[0].E, 1, 1e-9);  // the bond inherits the matrix's E, scaled with it
  EXPECT_NEAR(after[1].xi / after[1].eta, 1.5 / 1.6, 1e-9);
  // and the written case, run again, gives the targets
  ASSERT_EQ(cli({tmp.str("cal/calibrated.json"), "--out", tmp.str("check"), "--quiet"}).code, 0);
  const json s = summary(tmp.str("check"));
  EXPECT_NEAR(s["young_modulus_Pa"].get<double>(), 11e9, 0.02 * 11e9);
  EXPECT_NEAR(s["failure_peak_stress_Pa"].get<double>(), 20e6, 0.02 * 20e6);
}

// --modulus interior fits summary.json's interior_modulus_Pa (gauge lines away from the platens)
// instead of the apparent one: the calibrated case, run again, has the target interior modulus
// and a lower apparent one; calibrate says which it fits and the case's comment records it.
TEST(Calibrate, FitsTheInteriorModulusWhenAsked) {
  test::TempDir tmp("cal_interior");
  test::write_file(tmp.str("c.json"), kSmallCal);
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-modulus", "20e9", "--modulus", "interior",
                        "--target-strength", "25e6", "--out", tmp.str("cal")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("fitting the interior modulus (summary.json's interior_modulus_Pa"), std::string::npos) << r.err;
  const json cal = read_json_file(tmp.str("cal/calibrated.json"));
  EXPECT_NE(cal["$comment"].get<std::string>().find("interior modulus"), std::string::npos) << cal["$comment"];
  ASSERT_EQ(cli({tmp.str("cal/calibrated.json"), "--out", tmp.str("check"), "--quiet"}).code, 0);
  const json s = summary(tmp.str("check"));
  EXPECT_NEAR(s["interior_modulus_Pa"].get<double>(), 20e9, 0.02 * 20e9);
  EXPECT_LT(s["apparent_modulus_Pa"].get<double>(), 0.9 * 20e9);
  EXPECT_EQ(s["apparent_modulus_Pa"], s["young_modulus_Pa"]);
  // the default is the apparent one, and says so
  const CliRun a = cli({"calibrate", tmp.str("c.json"), "--target-modulus", "9e9", "--target-strength", "25e6",
                        "--out", tmp.str("cal2")});
  ASSERT_EQ(a.code, 0) << a.err;
  EXPECT_NE(a.err.find("fitting the apparent modulus (summary.json's apparent_modulus_Pa"), std::string::npos) << a.err;
}

// A homogeneous case: the same fit as before the scaling (cli_test's CalibrateMeetsItsTargets),
// written for the matrix alone.
TEST(Calibrate, HomogeneousFitIsUnchanged) {
  test::TempDir tmp("cal_homo");
  test::write_file(tmp.str("c.json"), kSmallCal);
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-modulus", "9e9", "--target-strength", "25e6",
                        "--out", tmp.str("cal")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("calibrate: matched after"), std::string::npos) << r.err;
  const json cal = read_json_file(tmp.str("cal/calibrated.json"));
  EXPECT_FALSE(cal["materials"].contains("reinforcing"));
  EXPECT_FALSE(cal["materials"].contains("bond"));
  const auto m = materials_of(tmp.str("cal/calibrated.json"));
  EXPECT_NEAR(m[0].G / m[0].E, 13.0 / 28.0, 1e-12);
  EXPECT_NEAR(m[0].xi / m[0].eta, 1.32 / 1.7, 1e-12);
  ASSERT_EQ(cli({tmp.str("cal/calibrated.json"), "--out", tmp.str("check"), "--quiet"}).code, 0);
  const json s = summary(tmp.str("check"));
  EXPECT_NEAR(s["young_modulus_Pa"].get<double>(), 9e9, 0.02 * 9e9);
  EXPECT_NEAR(s["peak_stress_Pa"].get<double>(), 25e6, 0.02 * 25e6);
  // the peak alone: E as given
  const CliRun p = cli({"calibrate", tmp.str("c.json"), "--target-strength", "22e6", "--out", tmp.str("peak")});
  ASSERT_EQ(p.code, 0) << p.err;
  EXPECT_NE(p.err.find("E as given"), std::string::npos) << p.err;
  EXPECT_DOUBLE_EQ(materials_of(tmp.str("peak/calibrated.json"))[0].E, 28e9);
}

// The peak and D at it together on the small specimen, then a pair no xi/eta reaches.
TEST(Calibrate, TwoTargetsPeakAndFractalDimension) {
  test::TempDir tmp("cal_two_targets");
  test::write_file(tmp.str("c.json"), kSmallCal);
  const double tol_D = 0.05;
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-strength", "25e6", "--target-fractal", "1.3",
                        "--fractal-tolerance", "0.05", "--out", tmp.str("cal")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("calibrate: matched after"), std::string::npos) << r.err;
  const auto m = materials_of(tmp.str("cal/calibrated.json"));
  EXPECT_GT(std::abs(m[0].xi / m[0].eta / (1.32 / 1.7) - 1), 0.01) << "xi/eta was moved";
  ASSERT_EQ(cli({tmp.str("cal/calibrated.json"), "--out", tmp.str("check"), "--quiet"}).code, 0);
  const json s = summary(tmp.str("check"));
  EXPECT_NEAR(s["failure_peak_stress_Pa"].get<double>(), 25e6, 0.02 * 25e6);
  EXPECT_NEAR(s["fractal_dimension_at_peak"].get<double>(), 1.3, tol_D);

  // D = 1.95: a crack pattern nearly filling the plane before the peak is out of reach
  const CliRun u = cli({"calibrate", tmp.str("c.json"), "--target-strength", "25e6", "--target-fractal", "1.95",
                        "--max-runs", "40", "--out", tmp.str("far")});
  EXPECT_EQ(u.code, 1) << u.err;
  EXPECT_NE(u.err.find("NOT matched (closest point)"), std::string::npos) << u.err;
  EXPECT_NE(u.err.find("calibrate: NOT matched: "), std::string::npos) << u.err;
  EXPECT_TRUE(fs::exists(tmp.str("far/calibrated.json")));  // the closest point, written
  const json far = read_json_file(tmp.str("far/calibrated.json"));
  EXPECT_NE(far["$comment"].get<std::string>().find("NOT matched"), std::string::npos);
}

// Two tests, one material: the compression peak and the direct-tension peak of the same materials
// (the case pulled between glued end rows), by xi/eta; then an ft/fc below what any xi/eta in
// [0.05, 5] gives on this small specimen (measured: 0.137 at 0.05).
TEST(Calibrate, TwoTestsCompressionAndTension) {
  test::TempDir tmp("cal_tension");
  test::write_file(tmp.str("c.json"), kSmallCal);
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-strength", "25e6", "--target-tensile", "4.5e6", "--out",
                        tmp.str("cal")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("calibrate: matched after"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("ft/fc"), std::string::npos) << r.err;
  const auto m = materials_of(tmp.str("cal/calibrated.json"));
  EXPECT_LT(m[0].xi / m[0].eta, 0.9 * 1.32 / 1.7) << "xi/eta was lowered: the lattice's ft/fc is 0.39 at the case's";
  EXPECT_DOUBLE_EQ(m[0].tensile_strength, 31e6);  // the beams' strengths are not the knob
  // the tension specimen written beside it: the same materials, a tension test
  const json t = read_json_file(tmp.str("cal/calibrated_tension.json"));
  EXPECT_EQ(t["loading"]["test"], "tension");
  EXPECT_EQ(t["materials"], read_json_file(tmp.str("cal/calibrated.json"))["materials"]);
  // both, run again, give their targets (the peak within 2 %, the tensile within 5 %)
  ASSERT_EQ(cli({tmp.str("cal/calibrated.json"), "--out", tmp.str("check"), "--quiet"}).code, 0);
  EXPECT_NEAR(summary(tmp.str("check"))["failure_peak_stress_Pa"].get<double>(), 25e6, 0.02 * 25e6);
  ASSERT_EQ(cli({tmp.str("cal/calibrated_tension.json"), "--out", tmp.str("check_t"), "--quiet"}).code, 0);
  EXPECT_NEAR(summary(tmp.str("check_t"))["peak_stress_Pa"].get<double>(), 4.5e6, 0.05 * 4.5e6);

  // ft/fc = 0.08 here: xi/eta runs into its bound; the closest point is written, NOT matched
  const CliRun u = cli({"calibrate", tmp.str("c.json"), "--target-strength", "25e6", "--target-tensile", "2e6", "--out",
                        tmp.str("far")});
  EXPECT_EQ(u.code, 1) << u.err;
  EXPECT_NE(u.err.find("NOT matched (closest point)"), std::string::npos) << u.err;
  EXPECT_NE(u.err.find("calibrate: NOT matched: FT is not reached within xi/eta"), std::string::npos) << u.err;
  const json far = read_json_file(tmp.str("far/calibrated.json"));
  EXPECT_NE(far["$comment"].get<std::string>().find("NOT matched"), std::string::npos);
  EXPECT_NEAR(materials_of(tmp.str("far/calibrated.json"))[0].xi / materials_of(tmp.str("far/calibrated.json"))[0].eta,
              0.05, 1e-9);
}

// The tension specimen given as a file: its geometry and loading, the case's materials; and the
// bond knob moves the bond's strengths alone (a two-phase case).
TEST(Calibrate, TensionCaseAndBondKnob) {
  test::TempDir tmp("cal_tension_case");
  test::write_file(tmp.str("c.json"), kSmallCal);
  test::write_file(tmp.str("t.json"), R"({"name": "t", "specimen": {"width": 0.02, "height": 0.04},
      "materials": {"matrix": {"eta": 9, "xi": 9}},
      "loading": {"test": "tension", "ramp_time": 1e-4, "max_displacement": 1e-4}, "solver": {"dt": 1e-6}})");
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-strength", "25e6", "--target-tensile", "4.5e6",
                        "--tension-case", tmp.str("t.json"), "--max-runs", "12", "--out", tmp.str("cal")});
  ASSERT_NE(r.code, 2) << r.err;
  const json t = read_json_file(tmp.str("cal/calibrated_tension.json"));
  EXPECT_EQ(t["specimen"]["height"], 0.04);  // the file's geometry
  EXPECT_EQ(t["materials"], read_json_file(tmp.str("cal/calibrated.json"))["materials"]);  // the case's materials

  test::write_file(tmp.str("two.json"), kTwoPhase);
  const auto before = materials_of(tmp.str("two.json"));
  const CliRun b = cli({"calibrate", tmp.str("two.json"), "--target-strength", "20e6", "--target-tensile", "2e6",
                        "--tensile-knob", "bond", "--max-runs", "14", "--out", tmp.str("bond")});
  ASSERT_NE(b.code, 2) << b.err;
  EXPECT_NE(b.err.find("bond strength factor = "), std::string::npos) << b.err;
  const auto after = materials_of(tmp.str("bond/calibrated.json"));
  const double k = after[0].eta / before[0].eta, q = after[2].tensile_strength / before[2].tensile_strength;
  EXPECT_GT(std::abs(q - 1), 0.01) << b.err;  // the bond was moved
  EXPECT_NEAR(after[2].compressive_strength / before[2].compressive_strength, q, 1e-9);
  for (int t = 0; t < 2; ++t) {  // the matrix's and the aggregates' strengths are not
    EXPECT_DOUBLE_EQ(after[t].tensile_strength, before[t].tensile_strength);
    EXPECT_DOUBLE_EQ(after[t].compressive_strength, before[t].compressive_strength);
  }
  for (int t = 0; t < kBeamTypes; ++t) {  // eta and xi by the one factor k, each one's xi/eta kept
    EXPECT_NEAR(after[t].eta / before[t].eta, k, 1e-9);
    EXPECT_NEAR(after[t].xi / before[t].xi, k, 1e-9);
  }
}

// Each evaluation over N seeds: the run count is N per evaluation and the spread is reported.
TEST(Calibrate, SeedsAverageAndReportTheSpread) {
  test::TempDir tmp("cal_seeds");
  test::write_file(tmp.str("c.json"), kSmallCal);
  const CliRun r = cli({"calibrate", tmp.str("c.json"), "--target-strength", "25e6", "--seeds", "3", "--out", tmp.str("cal")});
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.err.find("over 3 seeds"), std::string::npos) << r.err;
  const size_t at = r.err.find("matched after ");
  ASSERT_NE(at, std::string::npos) << r.err;
  EXPECT_EQ(std::stoi(r.err.substr(at + 14)) % 3, 0) << r.err;
  // the case's own seed is kept
  EXPECT_EQ(read_json_file(tmp.str("cal/calibrated.json")).value("seed", 1), 1);
}

TEST(Calibrate, BadFlagsExitTwoWithOneLine) {
  test::TempDir tmp("cal_bad");
  test::write_file(tmp.str("c.json"), kSmallCal);
  const std::vector<std::string> ok = {"calibrate", tmp.str("c.json"), "--target-strength", "25e6", "--out", tmp.str("out")};
  const std::vector<std::pair<std::vector<std::string>, std::string>> bad = {
      {{"--target-fractal", "0"}, "--target-fractal"},
      {{"--target-fractal", "2.5"}, "--target-fractal"},
      {{"--target-fractal", "-1"}, "--target-fractal"},
      {{"--target-fractal", "nan"}, "--target-fractal"},
      {{"--target-fractal"}, "--target-fractal"},
      {{"--seeds", "0"}, "--seeds"},
      {{"--seeds", "1.5"}, "--seeds"},
      {{"--seeds", "1000"}, "--seeds"},
      {{"--seeds", "x"}, "--seeds"},
      {{"--fractal-tolerance", "0"}, "--fractal-tolerance"},
      {{"--fractal-tolerance", "2"}, "--fractal-tolerance"},
      {{"--target-tensile", "0"}, "--target-tensile"},
      {{"--target-tensile", "-3e6"}, "--target-tensile"},
      {{"--target-tensile", "nan"}, "--target-tensile"},
      {{"--target-tensile"}, "--target-tensile"},
      {{"--target-tensile", "3e6", "--tensile-tolerance", "0"}, "--tensile-tolerance"},
      {{"--target-tensile", "3e6", "--tensile-tolerance", "0.9"}, "--tensile-tolerance"},
      {{"--target-tensile", "3e6", "--tensile-knob", "eta"}, "--tensile-knob"},
      {{"--target-tensile", "3e6", "--tensile-knob"}, "--tensile-knob"},
      {{"--target-tensile", "3e6", "--tension-case"}, "--tension-case"},
      {{"--target-tensile", "3e6", "--tension-case", "/nonexistent/t.json"}, "t.json"},
      {{"--target-tensile", "3e6", "--tension-case", "CASE"}, "--tension-case"},  // a compression case
      {{"--target-tensile", "3e6", "--tensile-knob", "bond"}, "materials.bond"},  // no bond to scale
      {{"--target-tensile", "3e6", "--target-fractal", "1.3"}, "--target-fractal"},
      {{"--tension-case", "CASE"}, "--target-tensile"},
      {{"--tensile-knob", "bond"}, "--target-tensile"},
      {{"--max-runs", "0"}, "--max-runs"},
      {{"--target-modulus", "abc"}, "--target-modulus"},
      {{"--target-modulus", "9e9", "--modulus", "platen"}, "--modulus"},
      {{"--target-modulus", "9e9", "--modulus"}, "--modulus"},
      {{"--modulus", "interior"}, "--target-modulus"},
      {{"--bogus"}, "--bogus"},
  };
  for (const auto& [extra, key] : bad) {
    std::vector<std::string> args = ok;
    for (const std::string& e : extra) args.push_back(e == "CASE" ? tmp.str("c.json") : e);
    const CliRun r = cli(args);
    EXPECT_EQ(r.code, 2) << extra[0] << ": " << r.err;
    EXPECT_NE(r.err.find(key), std::string::npos) << extra[0] << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << extra[0] << ": " << r.err;
    EXPECT_FALSE(fs::exists(tmp.str("out"))) << extra[0];
  }
  // no peak target, and D without eta and xi to move
  EXPECT_EQ(cli({"calibrate", tmp.str("c.json"), "--target-modulus", "9e9", "--out", tmp.str("out")}).code, 2);
  EXPECT_EQ(cli({"calibrate", tmp.str("c.json"), "--target-fractal", "1.3", "--out", tmp.str("out")}).code, 2);
  test::write_file(tmp.str("noxi.json"), R"({"name": "n", "specimen": {"width": 0.03, "height": 0.03},
      "materials": {"matrix": {"xi": 0}}, "solver": {"dt": 1e-6}})");
  const CliRun n = cli({"calibrate", tmp.str("noxi.json"), "--target-strength", "25e6", "--target-fractal", "1.3",
                        "--out", tmp.str("out")});
  EXPECT_EQ(n.code, 2) << n.err;
  EXPECT_NE(n.err.find("xi/eta"), std::string::npos) << n.err;
  EXPECT_FALSE(fs::exists(tmp.str("out")));
  // the help names the new flags
  testing::internal::CaptureStdout();
  EXPECT_EQ(cli({"calibrate", "--help"}).code, 0);
  const std::string help = testing::internal::GetCapturedStdout();
  for (const char* f : {"--target-fractal", "--seeds", "--target-ratio", "--fractal-tolerance", "direct-tension", "--target-tensile",
                        "--tension-case", "--tensile-knob", "--tensile-tolerance"})
    EXPECT_NE(help.find(f), std::string::npos) << f;
}

}  // namespace
}  // namespace bp2d
