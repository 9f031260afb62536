// SPDX-License-Identifier: MIT
// A whole loading run: build, check, step until a stop condition, stream every output.
#pragma once

#include <cstdint>
#include <functional>
#include <string>

#include "engine/setup/case.h"

namespace bp2d {

class RunFolder;
struct Model;
struct State;

struct RunOptions {
  std::string out_dir;       // empty: out/<case name>
  bool overwrite = false;    // replace an earlier bp2d run in the folder (never anything else)
  bool quiet = false;        // no start/end report and no progress line
  bool force = false;        // accept a step over the stability limit
  bool lazy_bodies = true;
  std::string command_line;  // recorded in summary.json
  // continue the run in out_dir from its newest checkpoint (engine/run/checkpoint.h); the case must
  // be the one it started with
  bool resume = false;
  // tests only: raise this signal once the run has reached test_signal_at steps (beam removals),
  // or, with test_signal_at == -2, when the images begin, -3 once the specimen is built
  int test_signal = 0;
  int64_t test_signal_at = -1;
  // The images the case asks for (frames, video, plots), drawn by the run once its other outputs
  // are whole, while it holds the folder's lock: returns 0, 3 when a signal stopped it, or 1
  // with `error` set ("<file>: <reason>"). Empty: the case asks for none (or no renderer).
  std::function<int(RunFolder& folder, std::string& error)> draw_images;
  // Called after every step (beam removal, static solver) the run takes, with the state the run's
  // outputs see (bp2d's Python callbacks, python/bp2d_module.cpp); false stops the run there as a
  // signal would: `interrupted`, a checkpoint written, bp2d --resume continues it.
  std::function<bool(const Model& m, const State& s, int64_t counter)> after_step;
};

struct RunResult {
  std::string status;        // completed | interrupted | failed: why (exit_code() in exit_codes.h)
  double render_s = 0;       // wall time of the images [s]
  std::string stop_reason;
  int64_t steps = 0;
  double wall_s = 0;
  double peak_load_N = 0, peak_stress_Pa = 0, displacement_at_peak_m = 0;
  double young_modulus_Pa = 0;
  int broken_beams = 0;
  int particles = 0, beams = 0;
};

// Throws CaseError (before any output is written) for an impossible case or an output folder
// bp2d may not write (run_folder.h), and with `resume` for a checkpoint that cannot be used.
// A failed write ends the run as `failed: <file>: <reason>`. Both solvers run in the one run
// object of engine/run/run_loop.h.
RunResult run_case(const CaseSpec& c, const RunOptions& o);

// The run's output folder, and what chose it (named in messages): --out, or the case's name.
std::string output_dir(const CaseSpec& c, const RunOptions& o);
std::string output_flag(const RunOptions& o);

}  // namespace bp2d
