// SPDX-License-Identifier: MIT
// Beam failure, Eq. 7: sigma = eta N/A + xi max(|M_i|, |M_j|)/W against the beam's strength.
//
// The paper does not say how tension and compression are told apart. bp2d's default ("fibre")
// checks both extreme fibres of the section: the tensile fibre eta N/A + xi M/W against the
// tensile strength and the compressive fibre -eta N/A + xi M/W against the compressive strength;
// the larger ratio decides the mode. "axial_sign" instead takes the sign of N: N >= 0 uses
// eta N/A + xi M/W against the tensile strength, N < 0 uses eta |N|/A + xi M/W against the
// compressive one. With no bending the two agree.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/case.h"
#include "engine/state.h"

namespace bp2d {

struct FailureCheck {
  double ratio;       // sigma / strength; the beam breaks at >= 1 [-]
  double sigma;       // the governing Eq. 7 stress [Pa]
  BeamStatus mode;    // broken_tension or broken_compression
};

inline FailureCheck failure_check(FailureCriterion criterion, double N, double M_i, double M_j, double A,
                                  double W, double eta, double xi, double ft, double fc) {
  const double axial = eta * N / A;
  const double bending = xi * std::max(std::abs(M_i), std::abs(M_j)) / W;
  double st, sc;
  if (criterion == FailureCriterion::fibre) {
    st = axial + bending;
    sc = -axial + bending;
  } else {
    st = N >= 0 ? axial + bending : -INFINITY;
    sc = N < 0 ? -axial + bending : -INFINITY;
  }
  if (st / ft >= sc / fc) return {st / ft, st, BeamStatus::broken_tension};
  return {sc / fc, sc, BeamStatus::broken_compression};
}

// One beam that broke in this step.
struct BreakEvent {
  int32_t beam;
  double sigma;      // [Pa]
  BeamStatus mode;
};

// Bookkeeping of the broken beams found by the beam stage (cf. LAMMPS' process_broken):
// flags, break steps, per-particle intact counts.
void process_broken(const Model& m, State& s, const std::vector<BreakEvent>& events);

}  // namespace bp2d
