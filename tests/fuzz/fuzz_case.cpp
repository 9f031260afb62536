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

#include "engine/setup/case.h"
#include "tests/fuzz/case_checks.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  bp2d::fuzz::check_case_input([&] { return bp2d::parse_case(bp2d::parse_json_text(text, "fuzz.json")); });
  return 0;
}
