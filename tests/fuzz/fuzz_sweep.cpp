// SPDX-License-Identifier: MIT
// Fuzz target: the bytes are a sweep file's text, read and validated as `bp2d sweep` reads one
// (parse_sweep_text: the case files' depth and duplicate checks, then every member expanded and
// its case validated), in-process: no member runs, nothing is written but the two base cases of a
// scratch folder the sweep files name ("small.json", "other.json"). A CaseError is the expected
// answer to bad input and must be one short line; anything else (another exception, a member
// whose case does not parse, two members in one folder, a crash, a hang) is a bug.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "tests/fuzz/case_checks.h"
#include "app/sweep.h"

namespace {

namespace fs = std::filesystem;
using bp2d::fuzz::bug;

// the scratch folder with the base cases, made once, removed at exit (the path kept on the heap:
// the exit handler runs after static strings are destroyed)
const std::string& scratch() {
  static const std::string* dir = [] {
    char tmpl[] = "/tmp/bp2d_fuzz_sweep_XXXXXX";
    if (!::mkdtemp(tmpl)) bug("cannot make a scratch folder", tmpl);
    std::ofstream(std::string(tmpl) + "/small.json")
        << R"({"name": "small", "specimen": {"width": 0.02, "height": 0.02}, "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6}})";
    std::ofstream(std::string(tmpl) + "/other.json")
        << R"({"name": "other", "specimen": {"width": 0.03, "height": 0.02}, "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6}})";
    std::atexit([] {
      std::error_code ec;
      fs::remove_all(*dir, ec);
    });
    return new std::string(tmpl);
  }();
  return *dir;
}

void check_sweep(const bp2d::Sweep& s) {
  if (s.members.empty()) bug("a sweep without members", s.name);
  std::set<std::string> folders;
  for (const bp2d::SweepMember& m : s.members) {
    if (!folders.insert(m.folder).second) bug("two members in one folder", m.folder);
    for (auto it = m.params.begin(); it != m.params.end(); ++it)
      if (it->is_number() && !std::isfinite(it->get<double>())) bug("a parameter past a double", m.params.dump());
    try {
      (void)bp2d::parse_case(m.case_json);  // what the member's run reads: cases/NNNN.json
    } catch (const bp2d::CaseError& e) {
      bug("a member's case does not parse", e.what());
    }
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    check_sweep(bp2d::parse_sweep_text(text, "fuzz.json", scratch(), "fuzz"));
  } catch (const bp2d::CaseError& e) {
    bp2d::fuzz::check_refusal(e);
  } catch (const std::exception& e) {
    bug("exception other than CaseError", e.what());
  }
  return 0;
}
