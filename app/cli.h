// SPDX-License-Identifier: MIT
// bp2d's command line: bp2d CASE.json [--out DIR] [--set key.path=value ...] [--quiet] [--force]
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"

namespace bp2d {

class RunFolder;

// Returns the process exit code: 0 done (also when interrupted), 1 run failed, 2 bad input.
int cli_main(int argc, const char* const* argv);

// The case as `bp2d CASE.json --set ... [--force] [--threads N]` runs it (bp2d's Python module
// too, python/bp2d_module.cpp): the overrides applied, parsed (files it names, an SVG or a disc
// list, relative to base_dir: the case file's folder), a value typed in the wrong unit
// refused unless force or resume (CaseError), solver.threads set (threads 0: the case's) and held
// to the machine's cores (a warning).
CaseSpec case_to_run(nlohmann::json j, const std::vector<std::string>& sets, const std::string& base_dir, bool force,
                     bool resume, int threads);

// The image stage of a run (RunOptions::draw_images) for the images the case asks for; empty when
// it asks for none, or (a warning) when this bp2d was built without the renderer.
std::function<int(RunFolder& folder, std::string& error)> image_stage(const CaseSpec& spec, bool quiet);

}  // namespace bp2d
