// SPDX-License-Identifier: MIT
// bp2d's public C++ interface: what a program that runs the beam-particle model needs, and the
// only header it should include. The rest of engine/ (the stages' kernels, the contact world,
// the checkpoint and output formats, the thread partition) is internal and may change between
// versions; the command line (app/), the renderer and the tests use it directly.
//
//   #include "bp2d/bp2d.h"
//   bp2d::CaseSpec c = bp2d::parse_case(bp2d::read_json_file("cases/cube.json"));  // throws CaseError
//   // a whole run into a folder, every output of docs/outputs.md:
//   bp2d::RunOptions o;
//   o.out_dir = "out/cube";
//   bp2d::RunResult r = bp2d::run_case(c, o);   // r.status, r.peak_stress_Pa, ...
//   // or step it yourself: the specimen (Model) and its state, one time step at a time
//   bp2d::Simulation sim(bp2d::build_specimen(c), c);
//   for (int k = 0; k < 1000; ++k) sim.step();
//   double load = sim.state().load;              // sim.breaks(), sim.energy(), sim.contact_stats()
//
// What it brings:
//   the case        CaseSpec, parse_case, read_json_file, parse_json_text, apply_override (--set),
//                   to_json, CaseError (engine/setup/case.h)
//   the specimen    build_specimen, estimate_specimen -> Model (engine/setup/specimen.h,
//                   engine/core/model.h)
//   a run           run_case, RunOptions, RunResult (engine/run/run.h)
//   stepping        Simulation, SimulationOptions, State (engine/step/simulation.h,
//                   engine/core/state.h)
//   the version     BP2D_VERSION (bp2d/version.h, from project() in CMakeLists.txt)
// Link bp2d_engine (CMake) for all of it.
#pragma once

#include <nlohmann/json.hpp>  // a case is JSON: parse_case(read_json_file(...)), to_json, apply_override

#include "bp2d/version.h"
#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/run/run.h"
#include "engine/setup/case.h"
#include "engine/setup/specimen.h"
#include "engine/step/simulation.h"
