// SPDX-License-Identifier: MIT
// Displacement control: the top platen moves down at the loading velocity (optionally ramped
// up linearly over ramp_time, to start without a shock); the bottom platen stays put.
#pragma once

#include "engine/case.h"
#include "engine/state.h"

namespace bp2d {

double platen_velocity(const LoadingSpec& l, double t);
void advance_platen(const LoadingSpec& l, State& s, double dt);

}  // namespace bp2d
