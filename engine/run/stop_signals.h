// SPDX-License-Identifier: MIT
// Ctrl-C and SIGTERM as a clean stop of a run, for both solvers.
#pragma once

#include <signal.h>

namespace bp2d {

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

}  // namespace bp2d
