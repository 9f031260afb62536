// SPDX-License-Identifier: MIT
// What the case fuzz targets (fuzz_case, fuzz_set) check of a case that parsed, and of a
// refusal: anything else than these outcomes aborts, so libFuzzer reports it.
#pragma once

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/setup/specimen.h"

namespace bp2d::fuzz {

// past this the fuzzer would spend its time building lattices, not reading cases
inline constexpr double kBuildParticles = 2e4;

[[noreturn]] inline void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz: %s: %s\n", what, detail.substr(0, 2000).c_str());
  std::abort();
}

// the effective case (case.json of a run) reads back as the same case, and when cheap the
// specimen builds with about the estimated particles
inline void check_parsed_case(const CaseSpec& c) {
  const std::string effective = to_json(c).dump(2);
  const CaseSpec back = parse_case(parse_json_text(effective, "case.json"));
  if (to_json(back).dump(2) != effective) bug("case.json does not read back as the same case", effective);
  if (estimate_specimen(c).particles < kBuildParticles) {
    const Model m = build_specimen(c);
    if (m.np() <= 0 || m.np() > 1.01 * estimate_specimen(c).particles + 100)
      bug("particles off the estimate", std::to_string(m.np()));
  }
}

// bad input gets one short line
inline void check_refusal(const CaseError& e) {
  const std::string m = e.what();
  if (m.empty() || m.find('\n') != std::string::npos || m.size() > kMaxMessageChars) bug("CaseError not one short line", m);
}

// The one contract of both targets: make_case() either gives a case that passes
// check_parsed_case or refuses it with a short CaseError; anything else is a bug.
template <class MakeCase>
void check_case_input(MakeCase make_case) {
  try {
    check_parsed_case(make_case());
  } catch (const CaseError& e) {
    check_refusal(e);
  } catch (const std::exception& e) {
    bug("exception other than CaseError", e.what());
  }
}

}  // namespace bp2d::fuzz
