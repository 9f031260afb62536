// SPDX-License-Identifier: MIT
#include "tools/cli.h"

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/case.h"
#include "engine/run.h"
#include "tools/calibrate.h"

namespace bp2d {
namespace {

const char* kUsage =
    "usage: bp2d CASE.json [--out DIR] [--set key.path=value ...] [--quiet] [--force]\n"
    "       bp2d calibrate CASE.json --target-modulus E --target-strength S [--target-ratio ft/fc]\n"
    "\n"
    "Simulates uniaxial compression of a beam-particle specimen (see README.md).\n"
    "  --out DIR          output folder (default out/<case name>)\n"
    "  --set key=value    override a case value by its path, e.g. --set specimen.width=0.1\n"
    "                     --set failure.enabled=false (value parsed as JSON, else a string)\n"
    "  --quiet            no report and no progress line\n"
    "  --force            run even with a time step over the stability limit\n"
    "  --eager-bodies     make every particle a Box2D body from the start (for comparison)\n"
    "  --help, --version\n"
    "Exit codes: 0 done (completed or interrupted), 1 the run failed, 2 bad input.\n";

int bad_input(const std::string& msg) {
  std::fprintf(stderr, "bp2d: error: %s\n", msg.c_str());
  return 2;
}

}  // namespace

int cli_main(int argc, const char* const* argv) {
  if (argc > 1 && std::string(argv[1]) == "calibrate") return calibrate_main(argc, argv);
  std::string case_path;
  std::vector<std::string> sets;
  RunOptions opts;
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&](const char* flag) -> const char* {
      if (a + 1 >= argc) return nullptr;
      (void)flag;
      return argv[++a];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--version") {
      std::printf("bp2d %s\n", BP2D_VERSION);
      return 0;
    } else if (arg == "--out") {
      const char* v = value("--out");
      if (!v) return bad_input("--out needs a folder, e.g. --out out/run1");
      opts.out_dir = v;
    } else if (arg == "--set") {
      const char* v = value("--set");
      if (!v) return bad_input("--set needs key.path=value, e.g. --set specimen.width=0.1");
      sets.push_back(v);
    } else if (arg.rfind("--set=", 0) == 0) {
      sets.push_back(arg.substr(6));
    } else if (arg == "--quiet" || arg == "-q") {
      opts.quiet = true;
    } else if (arg == "--force") {
      opts.force = true;
    } else if (arg == "--eager-bodies") {
      opts.lazy_bodies = false;
    } else if (!arg.empty() && arg[0] == '-') {
      return bad_input("unknown option " + arg + "; see bp2d --help");
    } else if (case_path.empty()) {
      case_path = arg;
    } else {
      return bad_input("more than one case file (" + case_path + ", " + arg + "); give one");
    }
  }
  if (case_path.empty()) return bad_input("no case file; usage: bp2d CASE.json (see bp2d --help)");
  try {
    nlohmann::json j = read_json_file(case_path);
    for (const std::string& s : sets) apply_override(j, s);
    const CaseSpec spec = parse_case(j);
    const RunResult r = run_case(spec, opts);
    return r.status.rfind("failed", 0) == 0 ? 1 : 0;
  } catch (const CaseError& e) {
    return bad_input(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bp2d: error: %s\n", e.what());
    return 1;
  }
}

}  // namespace bp2d
