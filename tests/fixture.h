// SPDX-License-Identifier: MIT
// Shared helpers of the test suites: inline cases, hand-built models, temporary folders.
#pragma once

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/core/model.h"

namespace bp2d::test {

inline CaseSpec spec_from(const std::string& json_text) { return parse_case(nlohmann::json::parse(json_text)); }

// A straight chain of n particles of diameter l along the direction `angle`, one beam per link.
inline Model chain(int n, double l, double angle, const Material& mat, double thickness = 0.05,
                   double density = 7845) {
  Model m;
  m.thickness = thickness;
  for (int k = 0; k < n; ++k)
    m.add_particle(k * l * std::cos(angle), k * l * std::sin(angle), 0.5 * l, density, ParticleType::matrix);
  for (int k = 0; k + 1 < n; ++k) m.add_beam(k, k + 1, BeamType::matrix, mat);
  m.finish();
  return m;
}

// A fresh empty folder under the system temp dir, removed at scope exit.
struct TempDir {
  std::filesystem::path path;
  explicit TempDir(const std::string& tag) {
    path = std::filesystem::temp_directory_path() / ("bp2d_test_" + tag + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(path);
    std::filesystem::create_directories(path);
  }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string str(const std::string& sub = "") const { return (path / sub).string(); }
};

inline std::string read_file(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

inline void write_file(const std::string& p, const std::string& text) { std::ofstream(p) << text; }

}  // namespace bp2d::test
