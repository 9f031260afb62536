// SPDX-License-Identifier: MIT
// The exit codes of `bp2d CASE.json` (docs/usage.md "Exit codes"), and of a run's status.
#pragma once

#include <string>

namespace bp2d {

inline constexpr int kExitCompleted = 0, kExitFailed = 1, kExitBadInput = 2, kExitInterrupted = 3;

// completed -> 0, interrupted (a signal, solver.max_wall_s) -> 3, failed: ... -> 1
inline int exit_code(const std::string& status) {
  if (status == "completed") return kExitCompleted;
  if (status == "interrupted") return kExitInterrupted;
  return kExitFailed;
}

}  // namespace bp2d
