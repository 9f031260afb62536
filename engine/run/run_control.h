// SPDX-License-Identifier: MIT
// What every run does around its solver, for both solvers: Ctrl-C and SIGTERM as a clean stop,
// the wall-clock limit, the time estimate, the exit code of a status, and the provenance that
// summary.json records.
#pragma once

#include <signal.h>

#include <chrono>
#include <cstdint>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "engine/setup/case.h"

namespace bp2d {

// Exit codes of `bp2d CASE.json` (docs/usage.md "Exit codes").
inline constexpr int kExitCompleted = 0, kExitFailed = 1, kExitBadInput = 2, kExitInterrupted = 3;
// completed -> 0, interrupted (a signal, solver.max_wall_s) -> 3, failed: ... -> 1
int exit_code(const std::string& status);

// SIGINT and SIGTERM ask the run to stop (it finishes the step, writes everything, says
// `interrupted`) while this lives; the handlers in place before come back after it. Nested, the
// outermost one clears an earlier request and the inner ones keep what came before them: the
// command line takes the signals from its first moment, before the case is read, and the run's
// own handlers then see a signal sent while it was read.
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;
  static bool requested();

 private:
  struct sigaction old_int_ = {}, old_term_ = {};
  static int depth_;
};

// The stop conditions that are not the physics': a signal or solver.max_wall_s. Empty while the
// run may go on, else the stop reason.
class StopWatch {
 public:
  explicit StopWatch(double max_wall_s) : max_wall_s_(max_wall_s) {}
  double elapsed() const;
  std::string stop_reason() const;

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double max_wall_s_;
};

// Steps the dynamic run takes to reach loading.max_displacement (the ramp included), at most
// solver.max_steps.
int64_t expected_steps(const CaseSpec& c, double dt);

// Refuses (CaseError) a platen that would reach the stop in too few steps, or move more than a
// small fraction of a particle per step: that is no displacement control, only a shock.
void check_platen_travel(const CaseSpec& c, double dt);

// Who wrote a run folder: bp2d's version and git hash, the command line, the machine, the start
// time (UTC), the process id.
nlohmann::json provenance(const std::string& command_line);

// "HhMMm", "MmSSs" or "S.Ss": a duration for people
std::string human_duration(double seconds);

}  // namespace bp2d
