// SPDX-License-Identifier: MIT
// Beam stage: forces and torques of every intact beam (Eq. 3-6), checked against Eq. 7.
#pragma once

#include <vector>

#include "engine/case.h"
#include "engine/beam_kernel.h"
#include "engine/failure.h"
#include "engine/model.h"
#include "engine/state.h"

namespace bp2d {

inline BeamConstants beam_constants(const Model& m, int b) {
  return {m.b_alpha[b], m.b_s[b], m.b_beta[b], m.b_length[b], m.b_dx0[b], m.b_dy0[b]};
}

// Adds beam forces into s.fx, s.fy, s.tau. With failure on, a beam at or past its strength is
// reported in `broken` and contributes nothing: it is removed in the step it fails.
void accumulate_beam_forces(const Model& m, State& s, const FailureSpec& failure,
                            std::vector<BreakEvent>& broken);

// Total elastic energy of the intact beams [J].
double beam_energy_total(const Model& m, const State& s);

}  // namespace bp2d
