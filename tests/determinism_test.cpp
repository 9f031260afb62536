// SPDX-License-Identifier: MIT
// The same case and seed give byte-identical curve.csv and cracks.csv (Box2D's creation-order
// determinism, one PRNG from the case seed, no FMA contraction).
#include <gtest/gtest.h>

#include "tests/fixture.h"
#include "app/cli.h"

namespace bp2d {
namespace {

TEST(Determinism, SameCaseSameBytes) {
  test::TempDir tmp("det");
  const std::string c = std::string(BP2D_SOURCE_DIR) + "/cases/prism_voids.json";
  for (const char* out : {"a", "b"}) {
    const std::string dir = tmp.str(out);
    const char* argv[] = {"bp2d", c.c_str(), "--out", dir.c_str(), "--quiet", "--set", "loading.max_displacement=3e-4"};
    ASSERT_EQ(cli_main(7, argv), 0);
  }
  for (const char* f : {"curve.csv", "cracks.csv", "snapshots/snap_0003.bin"}) {
    const std::string a = test::read_file(tmp.str("a/") + f), b = test::read_file(tmp.str("b/") + f);
    EXPECT_GT(a.size(), 100u) << f;
    EXPECT_EQ(a, b) << f;
  }
  const std::string cracks = test::read_file(tmp.str("a/cracks.csv"));
  EXPECT_GT(std::count(cracks.begin(), cracks.end(), '\n'), 10);  // breakage happened: the test can fail
}

// Leaving the enclosed particles out of Box2D changes no number: the contact forces add up in
// pair order, not in Box2D's order.
TEST(Determinism, LazyBodiesChangeNothing) {
  test::TempDir tmp("lazy");
  const std::string c = std::string(BP2D_SOURCE_DIR) + "/cases/prism_voids.json";
  const std::string a = tmp.str("lazy"), b = tmp.str("eager");
  const char* lazy[] = {"bp2d", c.c_str(), "--out", a.c_str(), "--quiet", "--set", "loading.max_displacement=3e-4"};
  const char* eager[] = {"bp2d", c.c_str(), "--out", b.c_str(), "--quiet", "--set", "loading.max_displacement=3e-4",
                         "--eager-bodies"};
  ASSERT_EQ(cli_main(7, lazy), 0);
  ASSERT_EQ(cli_main(8, eager), 0);
  EXPECT_EQ(test::read_file(a + "/curve.csv"), test::read_file(b + "/curve.csv"));
  EXPECT_EQ(test::read_file(a + "/cracks.csv"), test::read_file(b + "/cracks.csv"));
  const std::string sa = test::read_file(a + "/summary.json"), sb = test::read_file(b + "/summary.json");
  auto bodies = [](const std::string& s) { return std::stoi(s.substr(s.find("\"box2d_bodies\": ") + 16)); };
  EXPECT_LT(bodies(sa), bodies(sb));  // fewer live bodies
}

}  // namespace
}  // namespace bp2d
