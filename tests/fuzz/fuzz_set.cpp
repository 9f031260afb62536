// SPDX-License-Identifier: MIT
// Fuzz target: the bytes are one or more `--set key.path=value` assignments, one a line, applied
// as bp2d applies them to cases/cube.json (embedded below), then parse_case and, when cheap,
// build_specimen. A CaseError is the expected answer to bad input and must be one short line;
// anything else (another exception, a crash, a sanitizer report, a hang) is a bug.
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/case.h"
#include "engine/specimen.h"

namespace {

// cases/cube.json
const char* kCube = R"({
  "name": "cube",
  "$comment": "Figs. 3 and 5: 60 x 60 mm cube of hexagonally packed 5 mm steel rods, 50 mm thick, Table 1 properties, loaded to 1.2 mm as in Fig. 3.",
  "seed": 1,
  "specimen": {"width": 0.06, "height": 0.06, "thickness": 0.05, "particle_diameter": 0.005, "density": 7845},
  "materials": {"matrix": {"E": 28e9, "G": 13e9, "tensile_strength": 31e6, "compressive_strength": 250e6, "eta": 1.7, "xi": 1.32, "strength_scatter": 0.05}},
  "contact": {"friction_angle_deg": 45, "normal_stiffness": 2.6e8, "shear_stiffness": 2.6e8},
  "loading": {"velocity": 0.05, "max_displacement": 1.2e-3, "platen_friction": 0.2},
  "solver": {"dt": 1e-6, "damping_kind": "local", "damping": 0.7},
  "output": {"curve_every": 10, "snapshots": 24, "frames": 4}
})";

constexpr double kBuildParticles = 2e4;

[[noreturn]] void bug(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_set: %s: %s\n", what, detail.substr(0, 2000).c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const nlohmann::json cube = bp2d::parse_json_text(kCube, "cube.json");
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    nlohmann::json j = cube;
    for (size_t start = 0; start <= text.size();) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      const std::string line = text.substr(start, end - start);
      if (!line.empty()) bp2d::apply_override(j, line);
      start = end + 1;
    }
    const bp2d::CaseSpec c = bp2d::parse_case(j);
    const std::string effective = bp2d::to_json(c).dump(2);
    const bp2d::CaseSpec back = bp2d::parse_case(bp2d::parse_json_text(effective, "case.json"));
    if (bp2d::to_json(back).dump(2) != effective) bug("case.json does not read back as the same case", effective);
    if (bp2d::estimate_specimen(c).particles < kBuildParticles) {
      const bp2d::Model m = bp2d::build_specimen(c);
      if (m.np() <= 0 || m.np() > 1.01 * bp2d::estimate_specimen(c).particles + 100) bug("particles off the estimate", std::to_string(m.np()));
    }
  } catch (const bp2d::CaseError& e) {
    const std::string m = e.what();
    if (m.empty() || m.find('\n') != std::string::npos || m.size() > bp2d::kMaxMessageChars)
      bug("CaseError not one short line", m);
  } catch (const std::exception& e) {
    bug("exception other than CaseError", e.what());
  }
  return 0;
}
