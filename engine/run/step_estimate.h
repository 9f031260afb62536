// SPDX-License-Identifier: MIT
// How many steps a dynamic run takes: the estimate its first progress line and summary.json's
// estimated_steps give.
#pragma once

#include <cstdint>

#include "engine/setup/case.h"

namespace bp2d {

// Steps the dynamic run takes to reach loading.max_displacement (the ramp included), at most
// solver.max_steps.
int64_t expected_steps(const CaseSpec& c, double dt);

}  // namespace bp2d
