// SPDX-License-Identifier: MIT
// Integration stage: damping, then the central-difference (leapfrog) update of the paper,
// v(t + h/2) = v(t - h/2) + h F/m, x(t + h) = x(t) + h v(t + h/2), for x, y and theta.
#pragma once

#include "engine/case.h"
#include "engine/model.h"
#include "engine/state.h"

namespace bp2d {

// Local non-viscous damping (Cundall): each force component loses damping x |F| against the
// sign of its velocity. It removes energy in proportion to the unbalanced force, so it settles
// quasi-static states without slowing rigid motion at constant velocity. The sign is taken from
// the on-step velocity v(t - h/2) + h/2 F/m, as YADE does, not from the half-step velocity alone:
// in modes near the stability limit the half-step velocity flips sign every step and the
// damping would then push instead of brake (measured: a broken cube blown apart at 1 us).
// Viscous: F -= damping x m v (rate in 1/s), for comparison.
void apply_damping(const Model& m, State& s, DampingKind kind, double damping, double dt);
void integrate(const Model& m, State& s, double dt);
// Both on particles [first, last) only: each particle's update is its own, so threads that split
// the particles into ranges compute the very same numbers.
void apply_damping(const Model& m, State& s, DampingKind kind, double damping, double dt, int first, int last);
void integrate(const Model& m, State& s, double dt, int first, int last);

}  // namespace bp2d
