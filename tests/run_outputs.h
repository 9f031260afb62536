// SPDX-License-Identifier: MIT
// Two run folders compared file by file (the suites that rerun one case another way:
// checkpoint_test's resumed runs, threads_test's thread counts).
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <initializer_list>
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "tests/fixture.h"

namespace bp2d::test {

// every file of a run folder but the checkpoints and summary.json, by relative path
inline std::map<std::string, std::string> outputs_of(const std::string& dir) {
  namespace fs = std::filesystem;
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (!e.is_regular_file()) continue;
    const std::string rel = fs::relative(e.path(), dir).string();
    if (rel == "summary.json" || rel.rfind("checkpoint.", 0) == 0 || rel == ".bp2d-run") continue;
    files[rel] = read_file(e.path().string());
  }
  return files;
}

// summary.json without the fields that are wall clock or provenance (docs/outputs.md), nor the
// ones named
inline nlohmann::json summary_results(const std::string& dir, std::initializer_list<const char*> also_without = {}) {
  nlohmann::json j = nlohmann::json::parse(read_file(dir + "/summary.json"));
  for (const char* k : {"wall_s", "estimated_wall_s", "stage_wall_s", "provenance"}) j.erase(k);
  for (const char* k : also_without) j.erase(k);
  return j;
}

// the same files, byte for byte, and the same summary results
inline void expect_same_files(const std::string& ref, const std::string& run, const std::string& what,
                              std::initializer_list<const char*> summary_without = {}) {
  const auto a = outputs_of(ref), b = outputs_of(run);
  ASSERT_EQ(a.size(), b.size()) << what;
  for (const auto& [name, bytes] : a) {
    ASSERT_TRUE(b.count(name)) << what << ": " << name << " missing";
    EXPECT_TRUE(bytes == b.at(name)) << what << ": " << name << " differs";
  }
  EXPECT_EQ(summary_results(ref, summary_without), summary_results(run, summary_without)) << what;
}

}  // namespace bp2d::test
