// SPDX-License-Identifier: MIT
// Fuzz target: the bytes are a case file's text, read exactly as bp2d reads one (parse_json_text:
// depth and duplicate checks), then parse_case (which estimates the specimen), then
// build_specimen when the estimate says it is cheap. A CaseError is the expected answer to bad
// input and must be one short line; anything else (another exception, a crash, a sanitizer
// report, a hang) is a bug.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/case.h"
#include "engine/specimen.h"

namespace {

// past this the fuzzer would spend its time building lattices, not reading cases
constexpr double kBuildParticles = 2e4;

[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_case: %s: %s\n", what, detail.substr(0, 2000).c_str());
  std::abort();
}

void check_message(const bp2d::CaseError& e) {
  const std::string m = e.what();
  if (m.empty() || m.find('\n') != std::string::npos || m.size() > bp2d::kMaxMessageChars)
    bug("CaseError not one short line", m);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = bp2d::parse_json_text(text, "fuzz.json");
    const bp2d::CaseSpec c = bp2d::parse_case(j);
    // the effective case (case.json of a run) must read back as the same case
    const std::string effective = bp2d::to_json(c).dump(2);
    const bp2d::CaseSpec back = bp2d::parse_case(bp2d::parse_json_text(effective, "case.json"));
    if (bp2d::to_json(back).dump(2) != effective) bug("case.json does not read back as the same case", effective);
    if (bp2d::estimate_specimen(c).particles < kBuildParticles) {
      const bp2d::Model m = bp2d::build_specimen(c);
      if (m.np() <= 0 || m.np() > 1.01 * bp2d::estimate_specimen(c).particles + 100) bug("particles off the estimate", std::to_string(m.np()));
    }
  } catch (const bp2d::CaseError& e) {
    check_message(e);
  } catch (const std::exception& e) {
    bug("exception other than CaseError", e.what());
  }
  return 0;
}
