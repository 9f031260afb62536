// SPDX-License-Identifier: MIT
// Beam stage: forces and torques of every intact beam (Eq. 3-6), checked against Eq. 7.
#pragma once

#include <vector>

#include "engine/case.h"
#include "engine/beam_kernel.h"
#include "engine/failure.h"
#include "engine/model.h"
#include "engine/state.h"
#include "engine/thread_team.h"

namespace bp2d {

inline BeamConstants beam_constants(const Model& m, int b) {
  return {m.b_alpha[b], m.b_s[b], m.b_beta[b], m.b_length[b], m.beam_dx0(b), m.beam_dy0(b)};
}

// Adds beam forces into s.fx, s.fy, s.tau. With failure on, a beam at or past its strength is
// reported in `broken` and contributes nothing: it is removed in the step it fails.
void accumulate_beam_forces(const Model& m, State& s, const FailureSpec& failure,
                            std::vector<BreakEvent>& broken);

// Scratch of the threaded beam stage: each beam's forces of this step.
struct BeamPass {
  struct Forces {
    double fx, fy;       // on particle i; j gets the opposite [N]
    double tau_i, tau_j; // [N m]
  };
  std::vector<Forces> forces;                   // per beam (nb)
  std::vector<uint8_t> adds;                    // per beam: it added its forces this step
  std::vector<std::vector<BreakEvent>> broken;  // per thread: the breaks of its beams, in beam order
};

// The same on the team's threads, the same bytes: s.f* = s.ext_f* plus the beams, where each
// thread computes the forces of a fixed, contiguous range of beams into `pass`, and then each
// particle sums its beams in increasing beam index (Model::adj_beam's order), the order the
// serial scatter adds them in, so every sum is the same floating-point sequence. `broken`: the
// threads' breaks concatenated, beam order as the serial stage.
void accumulate_beam_forces_threaded(const Model& m, State& s, const FailureSpec& failure,
                                     std::vector<BreakEvent>& broken, BeamPass& pass, ThreadTeam& team);

// Total elastic energy of the intact beams [J].
double beam_energy_total(const Model& m, const State& s);

}  // namespace bp2d
