// SPDX-License-Identifier: MIT
// Tests for hostile inputs (issue 8): whatever the case file, a --set or a calibrate flag holds,
// bp2d answers with exit code 2 and one short line naming the key (or file) and the fix, fast,
// before allocating anything big, and touches no output folder.
#include "app/cli.h"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/core/rng.h"
#include "engine/setup/specimen.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;

const std::string kCube = std::string(BP2D_SOURCE_DIR) + "/cases/cube.json";

using test::cli;
using test::CliRun;

// The rule for bad input: exit 2, one line that names `key`, at most a few hundred characters,
// no output folder, and no hang (the bound guards against the audit's hangs and tens of seconds,
// loosely enough for a loaded machine and a sanitizer build; speed is not measured here).
constexpr double kHangSeconds = 60;
void expect_refused(const std::vector<std::string>& args, const std::string& key, const fs::path& out,
                    const std::string& what) {
  const CliRun r = cli(args);
  EXPECT_EQ(r.code, 2) << what << ": " << r.err.substr(0, 300);
  EXPECT_NE(r.err.find(key), std::string::npos) << what << ": " << r.err.substr(0, 300);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << what << ": " << r.err.substr(0, 300);
  EXPECT_LT(r.err.size(), kMaxMessageChars + 30) << what;
  EXPECT_LT(r.seconds, kHangSeconds) << what;
  EXPECT_FALSE(fs::exists(out)) << what;
}

std::string nested(int depth) { return std::string(depth, '[') + std::string(depth, ']'); }

struct Hostile : testing::Test {
  test::TempDir tmp{"hostile"};
  std::string out() const { return tmp.str("out"); }
  std::string file(const std::string& text) const {
    const std::string f = tmp.str("case.json");
    test::write_file(f, text);
    return f;
  }
  void refused(const std::string& case_text, std::vector<std::string> extra, const std::string& key,
               const std::string& what) {
    std::vector<std::string> args = {file(case_text), "--out", out()};
    args.insert(args.end(), extra.begin(), extra.end());
    expect_refused(args, key, out(), what);
  }
  void refused_set(const std::string& assignment, const std::string& key, const std::string& what) {
    expect_refused({kCube, "--out", out(), "--set", assignment}, key, out(), what);
  }
};

// 1. Deep nesting crashed in dump() (stack overflow); now refused at parse time, file named.
TEST_F(Hostile, DeepNestingIsRefusedAtParseTime) {
  for (int depth : {65, 10'000, 100'000}) {
    refused(R"({"name": "d", "specimen": {"width": )" + nested(depth) + "}}", {}, "case.json: nested deeper than 64",
            "file, depth " + std::to_string(depth));
    refused_set("specimen.width=" + nested(depth), "specimen.width", "--set, depth " + std::to_string(depth));
    refused_set("specimen.width=" + std::string(depth, '['), "specimen.width", "--set, unclosed, depth " + std::to_string(depth));
  }
  // at the bound it parses (and the case is then refused for what it is, a wrong type)
  EXPECT_NO_THROW(parse_json_text(nested(kMaxJsonDepth), "x.json"));
  EXPECT_THROW(parse_json_text(nested(kMaxJsonDepth + 1), "x.json"), CaseError);
  refused(R"({"name": )" + nested(60) + "}", {}, "name: must be a string", "deep but allowed: a wrong type");
}

// 2. An error line quoted a value whole (50 MB); now every quoted value is cut.
TEST_F(Hostile, QuotedValuesAreCut) {
  const std::string huge(5'000'000, 'a');
  refused(R"({"name": "q", "specimen": {"width": ")" + huge + R"("}})", {}, "specimen.width", "huge string value");
  refused_set("specimen.width=" + huge, "specimen.width", "huge --set value");
  refused_set("specimen." + huge + "=1", "unknown key", "huge key");
  refused(R"({"name": "q", ")" + huge + R"(": 1})", {}, "unknown key", "huge unknown key in the file");
  std::string long_array = "[0";
  for (int k = 0; k < 100000; ++k) long_array += ",1";
  refused(R"({"name": "q", "specimen": {"width": )" + long_array + "]}}", {}, "specimen.width", "long array");
  refused(R"({"name": ")" + huge, {}, "not valid JSON", "unterminated huge string");
  EXPECT_EQ(quote_value(json(huge)).size(), kEchoChars + 2);
  EXPECT_EQ(quote_value(json::array({1, 2, 3})), "an array of 3 values");
  // control characters never break the line
  refused(R"({"name": "q", "spec\nimen": 1})", {}, "unknown key", "raw newline in a key");
  refused_set("spec\nimen.width=1", "unknown key", "newline in a --set key");
  refused_set("name=a\nb\n", "name", "newline in a --set value");
  // a file bigger than any case is refused before it is read
  const std::string big = tmp.str("big.json");
  {
    std::ofstream o(big);
    o << R"({"name": ")";
    const std::string mb(1 << 20, 'x');
    for (int k = 0; k < 17; ++k) o << mb;
    o << "\"}";
  }
  expect_refused({big, "--out", out()}, "big.json", out(), "17 MiB case file");
}

// 3. A far origin hit a Box2D assertion; now bounded where a double still resolves the motion.
TEST_F(Hostile, OriginIsBounded) {
  for (const char* v : {"1e38", "-1e38", "1.0000001e6", "1e300"}) {
    refused_set(std::string("specimen.origin_x=") + v, "specimen.origin_x", v);
    refused_set(std::string("specimen.origin_y=") + v, "specimen.origin_y", v);
  }
  const CaseSpec c = test::spec_from(R"({"specimen": {"origin_x": 1e6, "origin_y": -1e6}})");
  EXPECT_EQ(c.specimen.origin_x, 1e6);
}

// 4. Number overflow (nlohmann's out_of_range, not parse_error) gave exit 1 and no key.
TEST_F(Hostile, NumberOverflowNamesTheKey) {
  refused("{\n  \"name\": \"o\",\n  \"specimen\": {\"width\": 1e400}\n}", {}, "case.json: specimen.width: number 1e400 at line 3",
          "1e400 in the file");
  refused(R"({"name": "o", "seed": )" + std::string(400, '9') + "}", {}, "case.json: seed", "a 400-digit integer");
  refused(R"({"name": "o", "x": [1, -1e999]})", {}, "x[1]", "overflow in an array");
  refused_set("specimen.width=1e400", "specimen.width", "1e400 in --set");
  refused_set("specimen.width=-1e400", "specimen.width", "-1e400 in --set");
  // an underflow is not an error of the parser: 1e-400 reads as 0 and is refused as a width
  refused_set("specimen.width=1e-400", "specimen.width", "1e-400");
}

// 5. calibrate aborted on 1e400 in its case and on --out a file, and took --max-runs -1.
TEST_F(Hostile, CalibrateChecksItsInput) {
  const std::string bad_case = file(R"({"name": "c", "specimen": {"width": 1e400}})");
  const std::string a_file = tmp.str("a_file");
  test::write_file(a_file, "x");
  const std::vector<std::string> ok = {"calibrate", kCube, "--target-modulus", "12.8e9", "--target-strength", "30e6",
                                       "--out", out()};
  expect_refused({"calibrate", bad_case, "--target-modulus", "12.8e9", "--target-strength", "30e6", "--out", out()},
                 "specimen.width", out(), "1e400 in the case");
  {
    std::vector<std::string> args = ok;
    args.back() = a_file;
    const CliRun r = cli(args);
    EXPECT_EQ(r.code, 2) << r.err;
    EXPECT_NE(r.err.find("--out"), std::string::npos) << r.err;
    EXPECT_EQ(test::read_file(a_file), "x");
  }
  const std::vector<std::pair<std::string, std::string>> flags = {
      {"--max-runs", "-1"}, {"--max-runs", "0"}, {"--max-runs", "2.5"}, {"--max-runs", "1e9"}, {"--max-runs", "x"},
      {"--tolerance", "-0.1"}, {"--tolerance", "0"}, {"--tolerance", "nan"}, {"--tolerance", "inf"},
      {"--target-modulus", "-1"}, {"--target-modulus", "1e400"}, {"--target-modulus", "12e9x"},
      {"--target-modulus", ""}, {"--target-strength", "nan"}, {"--target-strength", "1e-320"},
      {"--target-ratio", "-0.1"}, {"--target-ratio", "0"}, {"--target-ratio", "inf"}};
  for (const auto& [flag, value] : flags) {
    std::vector<std::string> args = ok;
    args.push_back(flag);
    args.push_back(value);
    expect_refused(args, flag, out(), flag + " " + value);
  }
  std::vector<std::string> missing = ok;
  missing.push_back("--max-runs");
  expect_refused(missing, "--max-runs", out(), "a flag with no value");
}

// 6. Sizes past the machine's memory reached gigabytes before bad_alloc; now refused from the
// geometry alone with the estimate.
TEST_F(Hostile, HugeSpecimensAreRefusedFromTheirEstimate) {
  refused(R"({"name": "h", "specimen": {"particle_diameter": 1e-9, "width": 1, "height": 1}, "loading": {"max_displacement": 1e-10}})",
          {}, "specimen.particle_diameter / width / height", "1e-9 m particles");
  refused_set("specimen.width=1e15", "particles", "width 1e15");
  expect_refused({kCube, "--out", out(), "--set", "specimen.width=1e300", "--set", "specimen.height=1e300"},
                 "specimen.particle_diameter / width / height", out(), "1e300 square");
  refused_set("specimen.particle_diameter=5e-324", "specimen", "the smallest double as a diameter");
  // a big but reasonable specimen passes, and the estimate is the count built
  CaseSpec c = test::spec_from(R"({"specimen": {"width": 0.3, "height": 0.4}})");
  const SpecimenEstimate e = estimate_specimen(c);
  const Model m = build_specimen(c);
  EXPECT_EQ(e.particles, m.np());
  EXPECT_EQ(e.beams, m.nb());
  for (const char* g : {R"({"specimen": {"width": 0.06, "height": 0.06}})", R"({"specimen": {"width": 0.0625, "height": 0.1}})",
                        R"({"specimen": {"width": 0.0999, "height": 0.0094}})"}) {
    c = test::spec_from(g);
    EXPECT_EQ(estimate_specimen(c).particles, build_specimen(c).np()) << g;
    EXPECT_EQ(estimate_specimen(c).beams, build_specimen(c).nb()) << g;
  }
  // the static solver's factorisation costs more per particle
  c.solver.type = SolverType::static_lattice;
  EXPECT_GT(estimate_specimen(c).bytes_per_particle, kDynamicBytesPerParticle);
  // a CaseSpec made in code gets the same checks from build_specimen
  c = test::spec_from(R"({"name": "x"})");
  c.specimen.height = INFINITY;
  EXPECT_THROW(build_specimen(c), CaseError);
  c.specimen.height = 1e300;
  EXPECT_THROW(build_specimen(c), CaseError);
}

// The O(n^2) placement of before the grid: same RNG draws, same acceptance test.
std::vector<double> reference_void_x(const CaseSpec& c) {
  const double R = c.voids.radius, d = c.specimen.particle_diameter;
  Rng rng(c.seed);
  std::vector<double> vx, vy;
  for (int a = 0; a < 10000 * c.voids.count && static_cast<int>(vx.size()) < c.voids.count; ++a) {
    const double x = rng.uniform(R, c.specimen.width - R), y = rng.uniform(R, c.specimen.height - R);
    bool clear = true;
    for (size_t v = 0; v < vx.size(); ++v)
      if (std::hypot(x - vx[v], y - vy[v]) < 2 * R + d) clear = false;
    if (clear) vx.push_back(x), vy.push_back(y);
  }
  return vx;
}

// 7. 3e5 voids hung and 1e3 tiny ones took 43 s to be refused; the row count overflowed int.
TEST_F(Hostile, VoidPlacementIsFastBoundedAndUnchanged) {
  refused_set("defects.voids.count=300000", "defects.voids.count", "3e5 voids");
  expect_refused({kCube, "--out", out(), "--set", "defects.voids.count=1000", "--set", "defects.voids.radius=1e-4"},
                 "defects.voids.count", out(), "1e3 tiny voids");
  expect_refused({kCube, "--out", out(), "--set", "defects.voids.count=1000000", "--set", "defects.voids.radius=1e-4",
                  "--set", "specimen.width=5", "--set", "specimen.height=5"},
                 "defects.voids.count", out(), "1e6 voids in a 5 m square");
  // past the random packing's jamming density: fits on paper, not by random tries; bounded
  CaseSpec c = test::spec_from(R"({"specimen": {"width": 1, "height": 1}, "loading": {"max_displacement": 1e-4},
                                   "defects": {"voids": {"count": 20000, "radius": 0.001}}})");
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_THROW(build_specimen(c), CaseError);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), kHangSeconds);
  // the grid places exactly what the O(n^2) search placed (shipped cases stay byte-identical)
  for (const char* g : {R"({"seed": 7, "specimen": {"height": 0.15}, "defects": {"voids": {"count": 6, "radius": 0.005}}})",
                        R"({"seed": 3, "specimen": {"width": 0.3, "height": 0.3}, "defects": {"voids": {"count": 150, "radius": 0.004}}})",
                        R"({"seed": 11, "specimen": {"width": 0.5, "height": 0.5}, "defects": {"voids": {"count": 800, "radius": 0.001}}})"}) {
    c = test::spec_from(g);
    EXPECT_EQ(build_specimen(c).void_x, reference_void_x(c)) << g;
  }
}

// 8. A trailing dot was accepted, --set specimen={} reset the section, duplicate keys took the last.
TEST_F(Hostile, SetSetsOneValueAndKeysAreUnique) {
  for (const char* a : {"specimen.width.=1", ".specimen.width=1", "specimen..width=1", "specimen.=1", ".=1"})
    refused_set(a, "empty key", a);
  for (const char* a : {"specimen={}", "specimen=[]", "specimen.width=[0.1]", R"(specimen={"width": 0.1})",
                        R"(materials.matrix={"E": 1e9, "E": 2e9})"})
    refused_set(a, "--set sets one value", a);
  refused_set("a.b.c.d.e.f.g.h.i=1", "keys", "a path deeper than any case");
  refused(R"({"name": "d", "specimen": {"width": 0.06, "width": 0.1}})", {}, "case.json: specimen.width appears twice",
          "duplicate key");
  refused(R"({"name": "d", "name": "e"})", {}, "case.json: name appears twice", "duplicate top key");
  refused(R"({"name": "d", "x": [{"a": 1}, {"a": 1, "a": 2}]})", {}, "x[1].a appears twice", "duplicate in an array");
  // the same key in two objects is no duplicate
  EXPECT_NO_THROW(parse_json_text(R"({"a": {"k": 1}, "b": {"k": 1}})", "x.json"));
  json j = json::parse(R"({"specimen": {"width": 0.06}})");
  apply_override(j, "specimen.height=0.1");
  apply_override(j, "defects.voids.count=2");
  EXPECT_EQ(j["specimen"]["width"], 0.06);
  EXPECT_EQ(j["defects"]["voids"]["count"], 2);
}

// 9. What else a hostile user finds: integers past their type, NULs, broken UTF-8, odd sizes.
TEST_F(Hostile, OtherValuesThatOverflowOrBreak) {
  refused_set("seed=18446744073709551615", "seed", "seed past INT64_MAX (a cast would wrap it)");
  refused_set("seed=-1", "seed", "negative seed");
  refused_set("solver.max_steps=1e20", "solver.max_steps", "1e20 steps (a cast would be undefined)");
  refused_set("solver.max_steps=9223372036854775808.0", "solver.max_steps", "2^63 steps");
  refused_set("output.curve_every=1e10", "output.curve_every", "curve_every past int");
  refused_set("defects.voids.count=2.5", "defects.voids.count", "a fractional count");
  refused_set("output.curve_every=nan", "output.curve_every", "nan as a bare word");
  refused_set(R"(name="a\u0000b")", "name", "NUL in the name");
  refused_set("name=\xff\xfe", "name", "broken UTF-8 in the name (case.json's dump() would throw)");
  refused_set("name=\xc0\x80", "name", "an overlong NUL");
  refused_set(R"(output.crack_colour="mode\u0000")", "output.crack_colour", "NUL in a choice");
  refused_set("specimen.thickness=1e300", "specimen.thickness", "a beam stiffness out of range");
  refused_set("specimen.density=1e-300", "specimen.density", "an inertia that underflows");
  refused_set("materials.matrix.G=1e-300", "materials.matrix", "a beam stiffness out of range");
  refused(R"([1, 2])", {}, "case", "not an object");
  refused(R"("just text")", {}, "case", "a string");
  refused("", {}, "not valid JSON", "empty file");
  refused("{\"name\": \"x\"} trailing", {}, "not valid JSON", "trailing garbage");
  expect_refused({tmp.str(), "--out", out()}, "folder", out(), "a folder as the case file");
  // integers written as floats read as integers when whole and in range
  const CaseSpec c = test::spec_from(R"({"solver": {"max_steps": 2e6}, "output": {"curve_every": 1e1}, "seed": 1e3})");
  EXPECT_EQ(c.solver.max_steps, 2'000'000);
  EXPECT_EQ(c.output.curve_every, 10);
  EXPECT_EQ(c.seed, 1000u);
}

}  // namespace
}  // namespace bp2d
