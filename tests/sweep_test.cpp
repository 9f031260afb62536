// SPDX-License-Identifier: MIT
// Tests for app/sweep.cpp: expansion of sweep files, the local pool (runs, failures, resume
// after an interruption), collection into sweep.csv, and the Slurm job array on a localhost Slurm.

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "engine/setup/case.h"
#include "test_dir.h"
#include "app/sweep.h"

extern char** environ;

namespace bp2d {
namespace {

namespace fs = std::filesystem;
using test::cli;
using test::TestDir;
using ojson = nlohmann::ordered_json;

// a message holding a phrase (no gmock on Debian's libgtest-dev)
struct HasSubstr {
  explicit HasSubstr(std::string s) : part(std::move(s)) {}
  std::string part;
};
#define EXPECT_CONTAINS(text, has) \
  do { \
    const std::string text_ = (text); \
    EXPECT_NE(text_.find((has).part), std::string::npos) << "no \"" << (has).part << "\" in: " << text_; \
  } while (0)

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

// sweep.csv as rows of column -> text (no quoted commas in the columns compared here)
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& p) {
  std::ifstream in(p);
  std::string line;
  std::getline(in, line);
  auto split = [](const std::string& l) {
    std::vector<std::string> out;
    std::string cell;
    bool quoted = false;
    for (char c : l) {
      if (c == '"') quoted = !quoted;
      else if (c == ',' && !quoted) {
        out.push_back(cell);
        cell.clear();
      } else cell += c;
    }
    out.push_back(cell);
    return out;
  };
  const std::vector<std::string> header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split(line);
    std::map<std::string, std::string> row;
    for (size_t k = 0; k < header.size() && k < cells.size(); ++k) row[header[k]] = cells[k];
    rows.push_back(row);
  }
  return rows;
}

// a base case of a few milliseconds per run (tests/cli_runner.h kSmall)
fs::path write_base(const TestDir& dir) {
  const fs::path base = dir.path() / "small.json";
  write_text(base, test::kSmall);
  return base;
}

Sweep expand(const TestDir& dir, const std::string& sweep_text) {
  write_base(dir);
  const fs::path p = dir.path() / "sweep.json";
  write_text(p, sweep_text);
  return expand_sweep(p.string());
}

std::string refusal(const TestDir& dir, const std::string& sweep_text) {
  try {
    expand(dir, sweep_text);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

// ---- expansion ----

TEST(SweepExpansion, CrossesListsAndRangesWithSeedsInnermost) {
  TestDir dir("sweep");
  const Sweep s = expand(dir, R"({"base": "small.json",
      "vary": {"loading.platen_friction": [0.1, 0.2, 0.3], "specimen.width": {"from": 0.02, "to": 0.03, "count": 2}},
      "seeds": 4})");
  ASSERT_EQ(s.members.size(), 3u * 2u * 4u);
  EXPECT_EQ(s.name, "sweep");
  EXPECT_EQ(s.columns, (std::vector<std::string>{"loading.platen_friction", "specimen.width", "seed"}));
  std::set<std::string> seen;
  for (size_t i = 0; i < s.members.size(); ++i) {
    const SweepMember& m = s.members[i];
    const double mu = std::vector<double>{0.1, 0.2, 0.3}[i / 8];
    const double w = std::vector<double>{0.02, 0.03}[i / 4 % 2];
    const int seed = static_cast<int>(i % 4) + 1;
    EXPECT_EQ(m.params["loading.platen_friction"].get<double>(), mu);
    EXPECT_EQ(m.params["specimen.width"].get<double>(), w);
    EXPECT_EQ(m.params["seed"].get<int>(), seed);
    // the case file holds exactly those values, over the base's
    EXPECT_EQ(m.case_json["loading"]["platen_friction"].get<double>(), mu);
    EXPECT_EQ(m.case_json["specimen"]["width"].get<double>(), w);
    EXPECT_EQ(m.case_json["specimen"]["height"].get<double>(), 0.02);
    EXPECT_EQ(m.case_json["seed"].get<int>(), seed);
    EXPECT_EQ(m.folder, std::string(4 - std::to_string(i).size(), '0') + std::to_string(i));
    seen.insert(m.case_json.dump());
  }
  EXPECT_EQ(seen.size(), s.members.size());  // no two members alike
}

TEST(SweepExpansion, ZippedKeysMoveTogetherAndGroupsCross) {
  TestDir dir("sweep");
  const Sweep s = expand(dir, R"({"base": "small.json",
      "vary": {"specimen.width": [0.02, 0.04, 0.08], "specimen.height": [0.02, 0.04, 0.08],
               "loading.platen_friction": [0, 0.5]},
      "zip": [["specimen.width", "specimen.height"]]})");
  ASSERT_EQ(s.members.size(), 6u);
  for (const SweepMember& m : s.members)
    EXPECT_EQ(m.params["specimen.width"], m.params["specimen.height"]);
  EXPECT_EQ(s.members[1].params["loading.platen_friction"].get<double>(), 0.5);
  EXPECT_EQ(s.members[2].params["specimen.width"].get<double>(), 0.04);
  // without seeds every member keeps the base's seed (the default 1 here)
  EXPECT_EQ(s.members[0].params["seed"].get<int>(), 1);

  // seeds drawn at random instead of counted: one seed column
  const Sweep drawn = expand(dir, R"({"base": "small.json", "vary": {"seed": {"integers": [1, 1000], "count": 3}}})");
  EXPECT_EQ(drawn.columns, std::vector<std::string>{"seed"});
  EXPECT_EQ(drawn.members[2].case_json["seed"], drawn.members[2].params["seed"]);

  const Sweep all = expand(dir, R"({"base": "small.json", "zip": true,
      "vary": {"specimen.width": [0.02, 0.04], "loading.platen_friction": [0, 0.5]}})");
  EXPECT_EQ(all.members.size(), 2u);
}

TEST(SweepExpansion, StepRangesKeepIntegersAndLogRangesAreGeometric) {
  TestDir dir("sweep");
  const Sweep s = expand(dir, R"({"base": "small.json",
      "vary": {"output.snapshots": {"from": 2, "to": 8, "step": 3}}})");
  ASSERT_EQ(s.members.size(), 3u);
  EXPECT_TRUE(s.members[2].params["output.snapshots"].is_number_integer());
  EXPECT_EQ(s.members[2].params["output.snapshots"].get<int>(), 8);
  const Sweep g = expand(dir, R"({"base": "small.json",
      "vary": {"specimen.width": {"from": 0.01, "to": 0.08, "count": 4, "scale": "log"}}})");
  ASSERT_EQ(g.members.size(), 4u);
  EXPECT_DOUBLE_EQ(g.members[1].params["specimen.width"].get<double>(), 0.02);
  EXPECT_DOUBLE_EQ(g.members[3].params["specimen.width"].get<double>(), 0.08);
}

TEST(SweepExpansion, RandomDrawsAreSeededReproducibleAndInRange) {
  TestDir dir("sweep");
  const std::string text = R"({"base": "small.json", "draw_seed": 7,
      "vary": {"loading.platen_friction": {"uniform": [0.1, 0.3], "count": 50},
               "output.snapshots": {"integers": [2, 5], "count": 3}}})";
  const Sweep a = expand(dir, text), b = expand(dir, text);
  ASSERT_EQ(a.members.size(), 150u);
  std::set<double> mus;
  std::set<int> counts;
  for (size_t i = 0; i < a.members.size(); ++i) {
    EXPECT_EQ(a.members[i].case_json, b.members[i].case_json);
    const double mu = a.members[i].params["loading.platen_friction"].get<double>();
    EXPECT_GE(mu, 0.1);
    EXPECT_LT(mu, 0.3);
    mus.insert(mu);
    const int n = a.members[i].params["output.snapshots"].get<int>();
    EXPECT_GE(n, 2);
    EXPECT_LE(n, 5);
    counts.insert(n);
  }
  EXPECT_EQ(mus.size(), 50u);  // 50 distinct draws
  const Sweep c = expand(dir, R"({"base": "small.json", "draw_seed": 8,
      "vary": {"loading.platen_friction": {"uniform": [0.1, 0.3], "count": 50},
               "output.snapshots": {"integers": [2, 5], "count": 3}}})");
  EXPECT_NE(c.members[0].params["loading.platen_friction"], a.members[0].params["loading.platen_friction"]);
}

TEST(SweepExpansion, LatinHypercubePutsOneSampleInEveryStratumOfEveryKey) {
  TestDir dir("sweep");
  const int n = 10;
  const Sweep s = expand(dir, R"({"base": "small.json", "seeds": 2,
      "vary": {"loading.platen_friction": {"lhs": [0, 1], "count": 10},
               "contact.friction_angle_deg": {"lhs": [20, 40], "count": 10}}})");
  ASSERT_EQ(s.members.size(), static_cast<size_t>(n * 2));  // one joint design of 10 samples, 2 seeds each
  std::set<int> strata_mu, strata_phi;
  for (size_t i = 0; i < s.members.size(); i += 2) {
    strata_mu.insert(static_cast<int>(s.members[i].params["loading.platen_friction"].get<double>() * n));
    strata_phi.insert(static_cast<int>((s.members[i].params["contact.friction_angle_deg"].get<double>() - 20) / 20 * n));
    EXPECT_EQ(s.members[i].params["loading.platen_friction"], s.members[i + 1].params["loading.platen_friction"]);
  }
  EXPECT_EQ(strata_mu.size(), static_cast<size_t>(n));
  EXPECT_EQ(strata_phi.size(), static_cast<size_t>(n));
}

TEST(SweepExpansion, SeveralBasesAreAParameter) {
  TestDir dir("sweep");
  write_text(dir.path() / "other.json", R"({"name": "other", "specimen": {"width": 0.03, "height": 0.02},
      "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6}})");
  const Sweep s = expand(dir, R"({"base": ["small.json", "other.json"], "seeds": 3, "set": {"output.snapshots": 2}})");
  ASSERT_EQ(s.members.size(), 6u);
  EXPECT_EQ(s.columns.front(), "base");
  EXPECT_EQ(s.members[4].params["base"], "other.json");
  EXPECT_EQ(s.members[4].case_json["specimen"]["width"].get<double>(), 0.03);
  EXPECT_EQ(s.members[4].case_json["output"]["snapshots"].get<int>(), 2);
  EXPECT_EQ(s.members[4].case_json["name"], "sweep_0004");
}

TEST(SweepExpansion, BadInputNamesTheKeyAndTheFix) {
  TestDir dir("sweep");
  EXPECT_CONTAINS(refusal(dir, R"({"vary": {}})"), HasSubstr("sweep.base: missing"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "nothere.json"})"), HasSubstr("sweep.base: nothere.json is not a file"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "seed": 3})"), HasSubstr("sweep.seed: unknown key"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "vary": {"specimen.width": []}})"),
              HasSubstr("vary.specimen.width: an empty list"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "vary": {"specimen.width": {"from": 1, "count": 2}}})"),
              HasSubstr("vary.specimen.width.to: needs a number"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "vary": {"a.b": {"uniform": [2, 1], "count": 2}}})"),
              HasSubstr("vary.a.b.uniform: needs [low, high]"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "zip": [["specimen.width", "specimen.height"]],
                               "vary": {"specimen.width": [0.02, 0.03], "specimen.height": [0.02]}})"),
              HasSubstr("zipped keys need the same number of values"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "seeds": 0})"), HasSubstr("sweep.seeds: needs a whole number from 1"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "vary": {"seed": {"integers": [0, 1e300], "count": 2}}})"),
                  HasSubstr("vary.seed.integers: needs whole numbers"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "seeds": 2, "first_seed": 9223372036854775807})"),
                  HasSubstr("sweep.first_seed: needs a whole number from 0 to 2^53"));
  // a member whose case is bad is named with its values, before anything runs
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "vary": {"specimen.width": [0.02, -1]}})"),
              HasSubstr("member 0001 (specimen.width=-1): specimen.width: must be > 0"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "vary": {"specimen.typo": [1]}})"), HasSubstr("specimen.typo"));
  EXPECT_CONTAINS(refusal(dir, R"({"base": "small.json", "vary": {"a": {"from": 1, "to": 2, "count": 2, "scale": 5}}})"),
                  HasSubstr("vary.a.scale: \"linear\" or \"log\""));

  // on the command line: exit 2, one line
  write_text(dir.path() / "bad.json", R"({"base": "small.json", "vary": {"specimen.width": [0.02, -1]}})");
  const auto r = cli({"sweep", (dir.path() / "bad.json").string(), "--out", (dir.path() / "o").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "o"));
  EXPECT_EQ(cli({"sweep", (dir.path() / "bad.json").string(), "-j", "0"}).code, 2);
  EXPECT_EQ(cli({"sweep", "--collect", dir.str()}).code, 2);  // not a sweep's folder
}

// A range whose values a double cannot hold is the range's fault, not a member's: refused
// naming the axis, before any member is made.
TEST(SweepExpansion, ARangePastADoublesRangeIsRefusedNamingTheAxis) {
  TestDir dir("sweep");
  for (const char* vary : {R"({"loading.velocity": {"from": 1e-300, "to": 1e300, "count": 3, "scale": "log"}})",
                           R"({"loading.velocity": {"from": -1e308, "to": 1e308, "count": 3}})",
                           R"({"loading.velocity": {"uniform": [-1e308, 1e308], "count": 3}})",
                           R"({"loading.velocity": {"lhs": [-1e308, 1e308], "count": 3}})",
                           R"({"loading.velocity": {"from": 1e-320, "to": 1e-310, "count": 3, "scale": "log"}})"}) {
    const std::string why = refusal(dir, std::string(R"({"base": "small.json", "vary": )") + vary + "}");
    EXPECT_CONTAINS(why, HasSubstr("vary.loading.velocity"));
    EXPECT_CONTAINS(why, HasSubstr("narrow the range"));
    EXPECT_EQ(why.find("member"), std::string::npos) << why;
  }
  write_text(dir.path() / "far.json",
             R"({"base": "small.json", "vary": {"loading.velocity": {"from": 1e-300, "to": 1e300, "count": 3, "scale": "log"}}})");
  const auto r = cli({"sweep", (dir.path() / "far.json").string(), "--out", (dir.path() / "o").string()});
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_FALSE(fs::exists(dir.path() / "o"));
}

// ---- the local pool ----

std::vector<std::string> sweep_args(const fs::path& sweep, const fs::path& out, std::vector<std::string> more = {}) {
  std::vector<std::string> args = {"sweep", sweep.string(), "--out", out.string(), "--bp2d", BP2D_EXE, "--quiet"};
  args.insert(args.end(), more.begin(), more.end());
  return args;
}

TEST(SweepLocal, RunsEveryMemberAndCollectsOneRowEach) {
  TestDir dir("sweep");
  write_base(dir);
  const fs::path sweep = dir.path() / "tiny.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "small.json", "set": {"output.snapshots": 2},
      "vary": {"loading.platen_friction": [0.1, 0.4]}, "seeds": 2})");
  const auto r = cli(sweep_args(sweep, out, {"-j", "2"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const auto rows = read_csv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (size_t i = 0; i < rows.size(); ++i) {
    const std::string folder = "000" + std::to_string(i);
    EXPECT_EQ(rows[i].at("folder"), folder);
    EXPECT_EQ(rows[i].at("status"), "completed");
    EXPECT_EQ(rows[i].at("seed"), std::to_string(i % 2 + 1));
    EXPECT_EQ(rows[i].at("loading.platen_friction"), i < 2 ? "0.1" : "0.4");
    // every scalar of the member's summary.json, nested keys joined with '.'
    const nlohmann::json summary = nlohmann::json::parse(read_text(out / folder / "summary.json"));
    EXPECT_EQ(rows[i].at("peak_load_N"), summary["peak_load_N"].dump());
    EXPECT_EQ(rows[i].at("broken_by_type.matrix"), summary["broken_by_type"]["matrix"].dump());
    EXPECT_EQ(rows[i].at("case"), "tiny_" + folder);
    // the member ran its case file, exactly
    const nlohmann::json input = nlohmann::json::parse(read_text(out / "cases" / (folder + ".json")));
    const nlohmann::json ran = nlohmann::json::parse(read_text(out / folder / "case.json"));
    EXPECT_EQ(ran, to_json(parse_case(input)));
  }
  // --collect writes the same file again
  const std::string csv = read_text(out / "sweep.csv");
  EXPECT_EQ(cli({"sweep", "--collect", out.string(), "--quiet"}).code, 0);
  EXPECT_EQ(read_text(out / "sweep.csv"), csv);

  // a second folder from the same sweep file: the same members, byte for byte, and the same results
  const fs::path again = dir.path() / "again";
  ASSERT_EQ(cli(sweep_args(sweep, again, {"-j", "1"})).code, 0);
  EXPECT_EQ(read_text(again / "sweep.json"), read_text(out / "sweep.json"));
  for (const char* f : {"0000.json", "0001.json", "0002.json", "0003.json"})
    EXPECT_EQ(read_text(again / "cases" / f), read_text(out / "cases" / f));
  const auto rows2 = read_csv(again / "sweep.csv");
  for (size_t i = 0; i < rows.size(); ++i)
    for (const char* k : {"peak_load_N", "broken_beams", "fractal_dimension_final", "young_modulus_Pa", "steps"})
      EXPECT_EQ(rows2[i].at(k), rows[i].at(k)) << k;

  // a different sweep into the same folder is refused, the folder untouched
  write_text(sweep, R"({"base": "small.json", "vary": {"loading.platen_friction": [0.2]}})");
  const auto other = cli(sweep_args(sweep, out));
  EXPECT_EQ(other.code, 2);
  EXPECT_CONTAINS(other.err, HasSubstr("holds another sweep"));
  EXPECT_EQ(read_text(out / "sweep.csv"), csv);
}

TEST(SweepLocal, AFailedMemberIsReportedAndTheOthersRun) {
  TestDir dir("sweep");
  write_base(dir);
  const fs::path sweep = dir.path() / "fails.json", out = dir.path() / "out";
  // a step 100x over the stability limit: the run refuses it (exit 2), the sweep goes on
  write_text(sweep, R"({"base": "small.json", "vary": {"solver.dt": [1e-6, 1e-4, 5e-7]}})");
  const auto r = cli(sweep_args(sweep, out, {"-j", "1"}));
  EXPECT_EQ(r.code, 1);
  EXPECT_CONTAINS(r.err, HasSubstr("member 0001 failed (exit 2)"));
  const auto rows = read_csv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("status"), "completed");
  EXPECT_EQ(rows[1].at("status").rfind("failed: ", 0), 0u) << rows[1].at("status");
  EXPECT_EQ(rows[2].at("status"), "completed");
  EXPECT_EQ(rows[1].at("peak_load_N"), "");
}

// A member's folder counts as done only when it holds the member's own case.
TEST(SweepLocal, AMemberFolderHoldingAnotherCaseIsNotTakenForTheMember) {
  TestDir dir("sweep");
  write_base(dir);
  const fs::path sweep = dir.path() / "tiny.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "small.json", "set": {"output.snapshots": 2}, "seeds": 3})");
  ASSERT_EQ(cli(sweep_args(sweep, out, {"-j", "2"})).code, 0);
  // member 2's folder replaced by another run (a run folder of bp2d's, completed)
  write_text(dir.path() / "tension.json", R"({"name": "tension", "specimen": {"width": 0.02, "height": 0.02},
      "loading": {"max_displacement": 2e-5, "platen_friction": 0.3}, "solver": {"dt": 1e-6}})");
  fs::remove_all(out / "0002");
  ASSERT_EQ(cli({(dir.path() / "tension.json").string(), "--out", (out / "0002").string(), "--quiet"}).code, 0);

  ASSERT_EQ(cli({"sweep", "--collect", out.string(), "--quiet"}).code, 0);
  auto rows = read_csv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_EQ(rows[0].at("status"), "completed");
  EXPECT_EQ(rows[2].at("status").rfind("failed: ", 0), 0u) << rows[2].at("status");
  EXPECT_CONTAINS(rows[2].at("status"), HasSubstr((out / "0002").string() + " holds another case"));
  EXPECT_EQ(rows[2].at("case"), "");  // not the other run's numbers
  EXPECT_EQ(rows[2].at("peak_load_N"), "");

  // a rerun runs it again, and says so
  const auto r = cli(sweep_args(sweep, out));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_CONTAINS(r.err, HasSubstr("member 0002"));
  EXPECT_CONTAINS(r.err, HasSubstr("holds another case"));
  rows = read_csv(out / "sweep.csv");
  EXPECT_EQ(rows[2].at("status"), "completed");
  EXPECT_EQ(rows[2].at("case"), "tiny_0002");
  EXPECT_EQ(nlohmann::json::parse(read_text(out / "0002" / "case.json")),
            to_json(parse_case(nlohmann::json::parse(read_text(out / "cases" / "0002.json")))));
}

// A folder lock still held by a member of an earlier sweep (killed, its members finishing):
// the rerun waits for it, and the logs keep every attempt.
TEST(SweepLocal, ARerunWaitsForAMemberFolderStillBeingWritten) {
  TestDir dir("sweep");
  write_base(dir);
  const fs::path sweep = dir.path() / "tiny.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "small.json", "set": {"output.snapshots": 2}, "seeds": 2})");
  ASSERT_EQ(cli(sweep_args(sweep, out, {"-j", "2"})).code, 0);
  fs::remove(out / "0001" / "summary.json");  // not completed: the rerun runs it
  const int fd = ::open((out / "0001" / ".bp2d-run").c_str(), O_RDWR);
  ASSERT_GE(fd, 0);
  ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
  std::thread release([fd] {
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ::close(fd);
  });
  const auto r = cli({"sweep", sweep.string(), "--out", out.string(), "--bp2d", BP2D_EXE});
  release.join();
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_CONTAINS(r.err, HasSubstr("waiting"));
  EXPECT_GE(r.seconds, 1.4);
  EXPECT_EQ(read_csv(out / "sweep.csv")[1].at("status"), "completed");
  const std::string log = read_text(out / "logs" / "0001.log");
  size_t attempts = 0;
  for (size_t at = log.find("---- bp2d sweep"); at != std::string::npos; at = log.find("---- bp2d sweep", at + 1)) ++attempts;
  EXPECT_EQ(attempts, 2u) << log;
}

// The processes (under /proc) whose command line names a file in `folder`: the members running there.
std::vector<pid_t> processes_in(const fs::path& folder) {
  std::vector<pid_t> pids;
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.empty() || !std::all_of(name.begin(), name.end(), ::isdigit)) continue;
    std::string cmd = read_text(e.path() / "cmdline");
    std::replace(cmd.begin(), cmd.end(), '\0', ' ');
    if (cmd.find(folder.string() + "/") != std::string::npos && std::stoi(name) != getpid()) pids.push_back(std::stoi(name));
  }
  return pids;
}


pid_t spawn(const std::vector<std::string>& args) {
  std::vector<char*> argv;
  std::vector<std::string> copy = args;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = -1;
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_addopen(&fa, 2, "/dev/null", O_WRONLY, 0);
  EXPECT_EQ(posix_spawn(&pid, argv[0], &fa, nullptr, argv.data(), environ), 0);
  posix_spawn_file_actions_destroy(&fa);
  return pid;
}

std::string status_of(const fs::path& run) {
  if (!fs::exists(run / "summary.json")) return "missing";
  try {
    return nlohmann::json::parse(read_text(run / "summary.json")).value("status", "");
  } catch (const nlohmann::json::exception&) {
    return "unreadable";
  }
}

TEST(SweepLocal, ResumesAfterAnInterruptionWithoutRedoingFinishedMembers) {
  TestDir dir("sweep");
  // members of about a second each, one at a time
  write_text(dir.path() / "slow.json", R"({"name": "slow", "specimen": {"width": 0.04, "height": 0.04},
      "loading": {"max_displacement": 3e-4, "velocity": 0.01}, "solver": {"dt": 1e-6}, "output": {"snapshots": 2}})");
  const fs::path sweep = dir.path() / "resume.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "slow.json", "seeds": 4})");
  const pid_t pid = spawn({BP2D_EXE, "sweep", sweep.string(), "--out", out.string(), "-j", "1"});
  // Ctrl-C once the first member has completed
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (status_of(out / "0000") != "completed" && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  ASSERT_EQ(status_of(out / "0000"), "completed");
  kill(pid, SIGINT);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus));
  EXPECT_EQ(WEXITSTATUS(wstatus), 3);
  // the member that ran when the signal came stopped and kept its outputs; none came after it
  std::vector<std::string> before;
  size_t completed = 0;
  for (const char* f : {"0000", "0001", "0002", "0003"}) {
    before.push_back(status_of(out / f));
    completed += before.back() == "completed";
  }
  ASSERT_LT(completed, 4u) << "every member finished before the interruption; make them slower";
  EXPECT_EQ(std::count(before.begin(), before.end(), "interrupted") + std::count(before.begin(), before.end(), "missing") +
                static_cast<long>(completed),
            4);
  EXPECT_TRUE(fs::exists(out / "sweep.csv"));
  std::map<std::string, std::string> started;  // a completed member's run, as it was
  for (const char* f : {"0000", "0001", "0002", "0003"})
    if (status_of(out / f) == "completed") started[f] = read_text(out / f / "summary.json");

  // the same command again: only the others run
  const auto r = cli({"sweep", sweep.string(), "--out", out.string(), "--bp2d", BP2D_EXE, "-j", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string skipped = std::to_string(completed) + " skipped)";
  EXPECT_CONTAINS(r.err, HasSubstr(skipped));
  for (const auto& [f, summary] : started) EXPECT_EQ(read_text(out / f / "summary.json"), summary) << f;
  const auto rows = read_csv(out / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u);
  for (const auto& row : rows) EXPECT_EQ(row.at("status"), "completed");
}

// A sweep of two slow members started in the background, once both run and have stepped a little.
pid_t start_two_members(const fs::path& sweep, const fs::path& out) {
  const pid_t pid = spawn({BP2D_EXE, "sweep", sweep.string(), "--out", out.string(), "-j", "2", "--quiet"});
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while ((status_of(out / "0000") != "running" || status_of(out / "0001") != "running") &&
         std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return pid;
}

// A sweep killed outright (SIGKILL) takes its members with it: each stops as on Ctrl-C, with
// a checkpoint, and the rerun continues them from it.
TEST(SweepLocal, AKilledSweepTakesItsMembersWithItAndTheRerunResumesThem) {
  TestDir dir("sweep");
  // members of several seconds each (3e5 steps), two at once
  write_text(dir.path() / "slow.json", R"({"name": "slow", "specimen": {"width": 0.04, "height": 0.04},
      "loading": {"max_displacement": 3e-3, "velocity": 0.01}, "solver": {"dt": 1e-6}, "output": {"snapshots": 2}})");
  const fs::path sweep = dir.path() / "killed.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "slow.json", "seeds": 2})");
  const pid_t pid = start_two_members(sweep, out);
  ASSERT_EQ(status_of(out / "0001"), "running");
  kill(pid, SIGKILL);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  // the members go within a few seconds
  const auto gone_by = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (!processes_in(out).empty() && std::chrono::steady_clock::now() < gone_by)
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  const std::vector<pid_t> left = processes_in(out);
  for (pid_t p : left) kill(p, SIGKILL);  // ours: the members of the sweep this test started
  ASSERT_TRUE(left.empty()) << left.size() << " members still running 10 s after the sweep was killed";
  EXPECT_EQ(status_of(out / "0000"), "interrupted");
  EXPECT_EQ(status_of(out / "0001"), "interrupted");

  const auto r = cli({"sweep", sweep.string(), "--out", out.string(), "--bp2d", BP2D_EXE, "-j", "2"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"0000", "0001"}) {
    const nlohmann::json s = nlohmann::json::parse(read_text(out / f / "summary.json"));
    EXPECT_EQ(s["status"], "completed") << f;
    EXPECT_TRUE(s["provenance"].contains("resumed_at")) << f;
    size_t attempts = 0;
    const std::string log = read_text(out / "logs" / (std::string(f) + ".log"));
    for (size_t at = log.find("---- bp2d sweep"); at != std::string::npos; at = log.find("---- bp2d sweep", at + 1)) ++attempts;
    EXPECT_EQ(attempts, 2u) << log;
  }
}

// An interrupted member is continued from its checkpoint (bp2d --resume), to the same curve as
// a run never stopped; one whose checkpoint is unusable runs again from the start.
TEST(SweepLocal, AnInterruptedMemberIsResumedToTheSameCurve) {
  TestDir dir("sweep");
  write_text(dir.path() / "slow.json", R"({"name": "slow", "specimen": {"width": 0.04, "height": 0.04},
      "loading": {"max_displacement": 2e-3, "velocity": 0.01}, "solver": {"dt": 1e-6}, "output": {"snapshots": 2}})");
  const fs::path sweep = dir.path() / "stopped.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "slow.json", "seeds": 2})");
  const pid_t pid = start_two_members(sweep, out);
  ASSERT_EQ(status_of(out / "0001"), "running");
  kill(pid, SIGINT);
  int wstatus = 0;
  ASSERT_EQ(waitpid(pid, &wstatus, 0), pid);
  ASSERT_TRUE(WIFEXITED(wstatus));
  EXPECT_EQ(WEXITSTATUS(wstatus), 3);
  ASSERT_EQ(status_of(out / "0000"), "interrupted") << "member 0000 finished before the interruption; make it slower";
  ASSERT_EQ(status_of(out / "0001"), "interrupted");
  for (const char* c : {"checkpoint.0.bin", "checkpoint.1.bin"})  // member 1's checkpoints damaged
    if (fs::exists(out / "0001" / c)) write_text(out / "0001" / c, "not a checkpoint");

  const auto r = cli({"sweep", sweep.string(), "--out", out.string(), "--bp2d", BP2D_EXE, "-j", "2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"0000", "0001"}) {
    const fs::path ref = dir.path() / (std::string("ref") + f);
    ASSERT_EQ(cli({(out / "cases" / (std::string(f) + ".json")).string(), "--out", ref.string(), "--quiet"}).code, 0);
    EXPECT_EQ(read_text(out / f / "curve.csv"), read_text(ref / "curve.csv")) << f;
    const nlohmann::json s = nlohmann::json::parse(read_text(out / f / "summary.json"));
    EXPECT_EQ(s["status"], "completed");
    EXPECT_EQ(s["provenance"].contains("resumed_at"), std::string(f) == "0000") << f;
  }
  EXPECT_CONTAINS(read_text(out / "logs" / "0001.log"), HasSubstr("resume was refused"));
}

// ---- collect ----

TEST(SweepCollect, ADamagedSweepFileGetsAdviceTheRerunFollows) {
  TestDir dir("sweep");
  write_base(dir);
  const fs::path sweep = dir.path() / "tiny.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "small.json", "set": {"output.snapshots": 2}, "seeds": 2})");
  ASSERT_EQ(cli(sweep_args(sweep, out)).code, 0);
  write_text(out / "sweep.json", "{\"name\": \"tiny\", \"columns\": [");
  const auto c = cli({"sweep", "--collect", out.string()});
  EXPECT_EQ(c.code, 2);
  EXPECT_EQ(std::count(c.err.begin(), c.err.end(), '\n'), 1) << c.err;
  EXPECT_CONTAINS(c.err, HasSubstr((out / "sweep.json").string() + " is damaged"));
  EXPECT_CONTAINS(c.err, HasSubstr("another --out"));
  const auto r = cli(sweep_args(sweep, out));
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.err, c.err);  // the same advice, whichever command met it
  // the advice works: another --out runs the sweep
  EXPECT_EQ(cli(sweep_args(sweep, dir.path() / "other")).code, 0);
}

// A write that fails (here a file-size limit; a full disk alike) is a failure, exit 1, naming
// the file, not bad input; sweep.csv stays whole.
TEST(SweepCollect, AFailedWriteExitsOneAndNamesTheFile) {
  TestDir dir("sweep");
  write_base(dir);
  const fs::path sweep = dir.path() / "tiny.json", out = dir.path() / "out";
  write_text(sweep, R"({"base": "small.json", "set": {"output.snapshots": 2}, "seeds": 3})");
  ASSERT_EQ(cli(sweep_args(sweep, out)).code, 0);
  const std::string csv = read_text(out / "sweep.csv");
  ASSERT_GT(csv.size(), 1024u);
  const fs::path err = dir.path() / "err.txt";
  const pid_t pid = test::spawn_bp2d({"sweep", "--collect", out.string(), "--quiet"}, err.string(), 1024);
  EXPECT_EQ(test::wait_exit(pid), 1);
  const std::string msg = read_text(err);
  EXPECT_CONTAINS(msg, HasSubstr((out / "sweep.csv").string() + ": File too large"));
  EXPECT_EQ(std::count(msg.begin(), msg.end(), '\n'), 1) << msg;
  EXPECT_EQ(read_text(out / "sweep.csv"), csv);
  EXPECT_FALSE(fs::exists(out / "sweep.csv.tmp"));
}

// ---- Slurm ----

// tests/slurm_localhost.sh starts munge, slurmctld and slurmd on this machine (the ctest
// fixture) and writes what it found into this file: "up" or the reason it could not
std::string slurm_state() {
  const char* f = std::getenv("BP2D_SLURM_STATE");
  const std::string path = f ? f : std::string(BP2D_BINARY_DIR) + "/slurm/state";
  std::string s = read_text(path);
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s.empty() ? "tests/slurm_localhost.sh has not run (no " + path + ")" : s;
}

TEST(SweepSlurm, AJobArrayRunsTheMembersAndCollectsTheSameValuesAsTheLocalPool) {
  const std::string state = slurm_state();
  if (state != "up") GTEST_SKIP() << "no localhost Slurm: " << state;
  TestDir dir("sweep");
  write_base(dir);
  const fs::path sweep = dir.path() / "array.json", local = dir.path() / "local", slurm = dir.path() / "slurm";
  write_text(sweep, R"({"base": "small.json", "set": {"output.snapshots": 2},
      "vary": {"loading.platen_friction": [0.1, 0.4]}, "seeds": 2})");
  ASSERT_EQ(cli(sweep_args(sweep, local, {"-j", "2"})).code, 0);

  // every member as one array, at most 2 tasks at once
  const auto r = cli(sweep_args(sweep, slurm, {"--slurm", "--wait", "--throttle", "2", "--time", "00:05:00"}));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string script = read_text(slurm / "slurm" / "submit_0.sh");
  EXPECT_CONTAINS(script, HasSubstr("SLURM_ARRAY_TASK_ID"));
  EXPECT_EQ(read_text(slurm / "slurm" / "submit_0.txt"), "0000\n0001\n0002\n0003\n");
  EXPECT_EQ(cli({"sweep", "--collect", slurm.string(), "--quiet"}).code, 0);
  const auto a = read_csv(local / "sweep.csv"), b = read_csv(slurm / "sweep.csv");
  ASSERT_EQ(a.size(), 4u);
  ASSERT_EQ(b.size(), 4u);
  for (size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(b[i].at("status"), "completed");
    for (const char* k : {"loading.platen_friction", "seed", "peak_load_N", "broken_beams", "fractal_dimension_final",
                          "young_modulus_Pa", "steps", "displacement_at_peak_m"})
      EXPECT_EQ(b[i].at(k), a[i].at(k)) << "member " << i << " " << k;
  }

  // a rerun submits only what is missing: remove one member's run, submit again
  fs::remove_all(slurm / "0002");
  const auto again = cli(sweep_args(sweep, slurm, {"--slurm", "--wait"}));
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(read_text(slurm / "slurm" / "submit_1.txt"), "0002\n");
  EXPECT_EQ(read_csv(slurm / "sweep.csv")[2].at("peak_load_N"), a[2].at("peak_load_N"));
  // and nothing at all once every member completed
  const auto none = cli({"sweep", sweep.string(), "--out", slurm.string(), "--bp2d", BP2D_EXE, "--slurm"});
  EXPECT_EQ(none.code, 0);
  EXPECT_CONTAINS(none.err, HasSubstr("nothing to submit"));
  EXPECT_FALSE(fs::exists(slurm / "slurm" / "submit_2.txt"));
}

}  // namespace
}  // namespace bp2d
