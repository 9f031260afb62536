// SPDX-License-Identifier: MIT
// Ensembles: a sweep file expanded into member runs, run by a local pool of bp2d processes or
// submitted as one Slurm job array, then collected into sweep.csv (docs/usage.md "Sweeps").
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace bp2d {

// One run of a sweep: its case file and the parameter values that made it.
struct SweepMember {
  int index = 0;
  std::string folder;      // "0007": DIR/0007 is its run folder, DIR/cases/0007.json its case file
  nlohmann::ordered_json params;  // varied key -> value, in column order ("base" and "seed" included)
  nlohmann::json case_json;       // the exact case file the member runs
};

struct Sweep {
  std::string name;
  std::vector<std::string> columns;  // parameter columns of sweep.csv, in order
  std::vector<SweepMember> members;
  nlohmann::ordered_json plots = nlohmann::ordered_json::array();  // [{"x", "y", "kind"}], drawn by tools/python
  nlohmann::ordered_json slurm = nlohmann::ordered_json::object();  // defaults for --slurm
};

// Expands a sweep file (JSON; `base`, `set`, `vary`, `zip`, `seeds`, ...; docs/usage.md "Sweeps") into its
// members, every member's case validated. Throws CaseError naming the key and the fix.
// Same file, same members, byte for byte.
Sweep expand_sweep(const std::string& sweep_path);
Sweep expand_sweep_json(const nlohmann::ordered_json& sweep, const std::string& sweep_dir, const std::string& name);
// The same from a sweep file's text (`source` names it in messages, `sweep_dir` is where its base
// paths start): reads and validates only, runs and writes nothing (tests/fuzz/fuzz_sweep.cpp).
Sweep parse_sweep_text(const std::string& text, const std::string& source, const std::string& sweep_dir,
                       const std::string& name);

// `bp2d sweep ...`: argv[1] is "sweep". Returns the exit code: 0 every member completed (or
// submitted, or collected), 1 a member failed, 2 bad input, 3 interrupted.
int sweep_main(int argc, const char* const* argv);

}  // namespace bp2d
