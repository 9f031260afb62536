// SPDX-License-Identifier: MIT
// The command line run in-process exactly as a user runs it, with stderr captured (the suites
// of cli_test, output_folder_test and hostile_input_test).
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "tools/cli.h"

namespace bp2d::test {

// a 4 x 4 specimen run for 400 steps: a whole run in milliseconds
inline constexpr const char* kSmall = R"({"name": "small", "specimen": {"width": 0.02, "height": 0.02},
                                          "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6}})";

struct CliRun {
  int code;
  std::string err;
  double seconds;
};

inline CliRun cli(std::vector<std::string> args) {
  args.insert(args.begin(), "bp2d");
  std::vector<const char*> argv;
  for (auto& a : args) argv.push_back(a.c_str());
  testing::internal::CaptureStderr();
  const auto t0 = std::chrono::steady_clock::now();
  const int code = cli_main(static_cast<int>(argv.size()), argv.data());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {code, testing::internal::GetCapturedStderr(), s};
}

}  // namespace bp2d::test
