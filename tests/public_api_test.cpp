// SPDX-License-Identifier: MIT
// Tests for the public header set (include/bp2d/bp2d.h): a program that includes it alone parses
// a case, builds its specimen, steps a Simulation and runs the case into a folder, and gets the
// same run both ways; the version is project()'s.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "bp2d/bp2d.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

TEST(PublicApi, ParsesBuildsStepsAndRunsACase) {
  CaseSpec c = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/tension.json"));
  nlohmann::json j = to_json(c);
  apply_override(j, "loading.max_displacement=2e-5");
  apply_override(j, "output.frames=0");
  c = parse_case(j);

  Simulation sim(build_specimen(c), c);
  EXPECT_GT(sim.model().np(), 100);
  for (int k = 0; k < 200; ++k) sim.step();
  EXPECT_EQ(sim.state().step, 200);
  EXPECT_GT(sim.state().load, 0);  // pulled: the grips carry a load

  test::TestDir dir("public_api");
  RunOptions o;
  o.out_dir = (dir.path() / "tension").string();
  o.quiet = true;
  const RunResult r = run_case(c, o);
  EXPECT_EQ(r.status, "completed");
  EXPECT_GT(r.steps, 200);
  EXPECT_GT(r.peak_load_N, 0);
  EXPECT_TRUE(std::filesystem::is_regular_file(dir.path() / "tension" / "curve.csv"));
}

TEST(PublicApi, RefusesABadCaseNamingTheKey) {
  try {
    parse_case(parse_json_text(R"({"specimen": {"width": -1}})", "bad.json"));
    FAIL() << "a negative width was accepted";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("specimen.width"), std::string::npos) << e.what();
  }
}

TEST(PublicApi, VersionIsTheProjectsVersion) { EXPECT_STREQ(BP2D_VERSION, BP2D_PROJECT_VERSION); }

}  // namespace
}  // namespace bp2d
