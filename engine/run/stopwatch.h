// SPDX-License-Identifier: MIT
// The stop conditions of a run that are not the physics': a signal (StopSignals) or
// solver.max_wall_s.
#pragma once

#include <chrono>
#include <string>

#include "engine/run/stop_signals.h"

namespace bp2d {

// Empty while the run may go on, else the stop reason.
class StopWatch {
 public:
  explicit StopWatch(double max_wall_s) : max_wall_s_(max_wall_s) {}
  double elapsed() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count(); }
  std::string stop_reason() const {
    if (StopSignals::requested()) return "interrupted by a signal";
    if (max_wall_s_ > 0 && elapsed() >= max_wall_s_) return "solver.max_wall_s reached";
    return {};
  }

 private:
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  double max_wall_s_;
};

}  // namespace bp2d
