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

#include "engine/setup/case.h"
#include "tests/fuzz/case_checks.h"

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

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const nlohmann::json cube = bp2d::parse_json_text(kCube, "cube.json");
  const std::string text(reinterpret_cast<const char*>(data), size);
  bp2d::fuzz::check_case_input([&] {
    nlohmann::json j = cube;
    for (size_t start = 0; start <= text.size();) {
      size_t end = text.find('\n', start);
      if (end == std::string::npos) end = text.size();
      const std::string line = text.substr(start, end - start);
      if (!line.empty()) bp2d::apply_override(j, line);
      start = end + 1;
    }
    return bp2d::parse_case(j);
  });
  return 0;
}
