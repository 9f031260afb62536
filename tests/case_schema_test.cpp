// SPDX-License-Identifier: MIT
// Tests for engine/setup/case_docs.cpp: `bp2d keys` is docs/case_reference.md, and `bp2d schema`
// is a JSON Schema (draft 2020-12) that every shipped case (and sweep member) passes and wrong
// cases fail, checked
// with Debian's python3-jsonschema (tools/bootstrap.sh installs it).
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/setup/case_keys.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;

struct Output {
  int code;
  std::string out;
};

// a command's exit code and stdout (stderr to the test's log)
Output run(const std::string& command) {
  Output r{-1, ""};
  FILE* p = popen(command.c_str(), "r");
  if (!p) return r;
  char buf[4096];
  size_t n;
  while ((n = fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  const int status = pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const fs::path kSource = BP2D_SOURCE_DIR;

TEST(CaseSchema, KeysPrintsTheReferenceInDocs) {
  const Output keys = run(std::string(BP2D_EXE) + " keys");
  ASSERT_EQ(keys.code, 0);
  EXPECT_EQ(keys.out, case_reference_markdown());
  EXPECT_EQ(keys.out, read_text(kSource / "docs" / "case_reference.md"))
      << "docs/case_reference.md differs from `bp2d keys`: run build/bp2d keys > docs/case_reference.md";
  // every row is in it, by its path (a section's as its heading)
  for (const CaseKey& k : case_keys()) {
    const bool section = k.type == KeyType::object && std::string(k.path).find('.') == std::string::npos;
    EXPECT_NE(keys.out.find((section ? "## `" : "| `") + std::string(k.path) + "`"), std::string::npos) << k.path;
  }
  EXPECT_EQ(run(std::string(BP2D_EXE) + " keys extra 2>/dev/null").code, 2);
}

// The shipped cases: cases/*.json, cases/concrete/, cases/shapes/ and the base cases of the sweeps
// in cases/sweeps/.
std::vector<fs::path> shipped_cases() {
  std::vector<fs::path> files;
  for (const char* dir : {"", "concrete", "shapes"})
    for (const auto& e : fs::directory_iterator(kSource / "cases" / dir))
      if (e.path().extension() == ".json") files.push_back(e.path());
  for (const auto& e : fs::directory_iterator(kSource / "cases" / "sweeps")) {
    if (e.path().extension() != ".json") continue;
    const nlohmann::json sweep = read_json_file(e.path().string());
    const nlohmann::json bases = sweep.at("base").is_array() ? sweep.at("base") : nlohmann::json::array({sweep.at("base")});
    for (const auto& b : bases) files.push_back(fs::weakly_canonical(e.path().parent_path() / b.get<std::string>()));
  }
  std::sort(files.begin(), files.end());
  files.erase(std::unique(files.begin(), files.end()), files.end());
  return files;
}

// python3-jsonschema over `files`: prints one line per file, "valid NAME" or "invalid NAME: why"
const char* kValidator = R"py(import json, sys
try:
    import jsonschema
except ImportError:
    print("python3-jsonschema is missing: apt-get install python3-jsonschema (tools/bootstrap.sh)")
    sys.exit(3)
schema = json.load(open(sys.argv[1]))
jsonschema.Draft202012Validator.check_schema(schema)
v = jsonschema.Draft202012Validator(schema)
for f in sys.argv[2:]:
    errors = sorted(v.iter_errors(json.load(open(f))), key=lambda e: list(e.path))
    print(("invalid %s: %s" % (f, errors[0].message)) if errors else "valid %s" % f)
)py";

std::vector<std::string> validate(const test::TestDir& dir, const std::vector<fs::path>& files) {
  const Output schema = run(std::string(BP2D_EXE) + " schema");
  EXPECT_EQ(schema.code, 0);
  EXPECT_EQ(nlohmann::ordered_json::parse(schema.out), case_json_schema());
  std::ofstream(dir.path() / "case.schema.json") << schema.out;
  std::ofstream(dir.path() / "validate.py") << kValidator;
  std::string command = "/usr/bin/python3 " + (dir.path() / "validate.py").string() + " " + (dir.path() / "case.schema.json").string();
  for (const fs::path& f : files) command += " '" + f.string() + "'";
  const Output r = run(command);
  EXPECT_EQ(r.code, 0) << r.out;
  std::vector<std::string> lines;
  std::istringstream in(r.out);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  EXPECT_EQ(lines.size(), files.size()) << r.out;
  return lines;
}

TEST(CaseSchema, EveryShippedCaseValidates) {
  const test::TestDir dir("case_schema");
  std::vector<fs::path> files = shipped_cases();
  ASSERT_GE(files.size(), 17u);
  // and every member case of the shipped sweeps (their bases with the sweep's values set)
  for (const auto& e : fs::directory_iterator(kSource / "cases" / "sweeps")) {
    if (e.path().extension() != ".json") continue;
    const fs::path out = dir.path() / ("sweep_" + e.path().stem().string());
    ASSERT_EQ(run(std::string(BP2D_EXE) + " sweep '" + e.path().string() + "' --dry-run --quiet --out '" + out.string() + "' >/dev/null").code, 0)
        << e.path();
    size_t members = 0;
    for (const auto& m : fs::directory_iterator(out / "cases")) files.push_back(m.path()), ++members;
    EXPECT_GT(members, 0u) << e.path();
  }
  for (const std::string& line : validate(dir, files)) EXPECT_EQ(line.rfind("valid ", 0), 0u) << line;
}

// Wrong cases the parser refuses fail the schema too: an unknown key (in each kind of object), a
// wrong type, a value out of range, a name not in an enum, a list item without a required key.
TEST(CaseSchema, WrongCasesFailIt) {
  const test::TestDir dir("case_schema");
  const std::vector<std::string> wrong = {
      R"({"specimen": {"widht": 0.1}})",
      R"({"typo": 1})",
      R"({"materials": {"bond": {"E": 1e9, "poisson": 0.2}}})",
      R"({"materials": {"concrete": {}}})",
      R"({"specimen": {"width": "0.1"}})",
      R"({"specimen": {"width": -0.1}})",
      R"({"specimen": {"width": 0}})",
      R"({"contact": {"friction_angle_deg": 90}})",
      R"({"output": {"frames": 2.5}})",
      R"({"output": {"image_width": 10}})",
      R"({"loading": {"test": "shear"}})",
      R"({"output": {"crack_colour": "red"}})",
      R"({"failure": {"enabled": 1}})",
      R"({"defects": {"notches": [{"x0": 0, "y0": 0, "x1": 0.01}]}})",
      R"({"defects": {"notches": [{"x0": 0, "y0": 0, "x1": 0.01, "y1": 0, "z": 1}]}})",
      R"({"mesostructure": {"aggregates": {"grading": {"type": "sieve", "fractions": [{"d_min": 0.004, "fraction": 1}]}}}})",
      R"({"loading": {"history": []}})",
      R"({"loading": {"history": [-1e-4]}})",
      R"({"specimen": null})",
  };
  std::vector<fs::path> files;
  for (size_t k = 0; k < wrong.size(); ++k) {
    files.push_back(dir.path() / ("wrong_" + std::to_string(k) + ".json"));
    std::ofstream(files.back()) << wrong[k];
    EXPECT_THROW((void)parse_case(nlohmann::json::parse(wrong[k])), CaseError) << wrong[k];
  }
  const std::vector<std::string> lines = validate(dir, files);
  for (size_t k = 0; k < lines.size() && k < wrong.size(); ++k)
    EXPECT_EQ(lines[k].rfind("invalid ", 0), 0u) << wrong[k] << " passes the schema: " << lines[k];
  // and a case that sets a key of each kind passes it
  const std::vector<fs::path> right = {dir.path() / "right.json"};
  std::ofstream(right[0]) << R"({"name": "r", "seed": 3, "materials": {"bond": {"strength_law": "weibull", "weibull_modulus": 6}},
      "defects": {"notches": [{"x0": 0, "y0": 0.03, "x1": 0.01, "y1": 0.03}]}, "loading": {"test": "confined",
      "lateral_pressure": 1e6, "history": [1e-4, 5e-5, 2e-4]}, "output": {"frames": 2e0, "crack_colour": "stage"}})";
  EXPECT_NO_THROW((void)parse_case(read_json_file(right[0].string())));
  for (const std::string& line : validate(dir, right)) EXPECT_EQ(line.rfind("valid ", 0), 0u) << line;
}

}  // namespace
}  // namespace bp2d
