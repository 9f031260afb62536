// SPDX-License-Identifier: MIT
// Displacement control: the top platen moves at the loading velocity (optionally ramped up
// linearly over ramp_time, to start without a shock) in the test's loading sense (down for
// compression and the Brazilian test, up for tension); the bottom platen stays put. With a
// loading.history the platen visits its targets in turn, reversing at each (cyclic loading).
#pragma once

#include "engine/setup/case.h"
#include "engine/core/state.h"

namespace bp2d {

double platen_velocity(const LoadingSpec& l, double t);
void advance_platen(const LoadingSpec& l, State& s, double dt);
// The platen's whole path [m]: the history's legs summed, or max_displacement.
double loading_travel(const LoadingSpec& l);
// How far along its path the loading is, as a displacement of a monotonic run to
// max_displacement (what the snapshots are spread over) [m].
double loading_progress(const LoadingSpec& l, const State& s);
// Every target of the history visited.
bool history_done(const LoadingSpec& l, const State& s);
// Refuses (CaseError) a platen that would reach the stop in too few steps, or move more than a
// small fraction of a particle per step: that is no displacement control, only a shock.
void check_platen_travel(const CaseSpec& c, double dt);

}  // namespace bp2d
