// SPDX-License-Identifier: MIT
#include "engine/beams.h"

#include "engine/beam_kernel.h"

namespace bp2d {

void accumulate_beam_forces(const Model& m, State& s, const FailureSpec& failure,
                            std::vector<BreakEvent>& broken) {
  broken.clear();
  const int nb = m.nb();
  for (int b = 0; b < nb; ++b) {
    if (s.beam_status[b] != BeamStatus::intact) continue;
    const int i = m.b_i[b], j = m.b_j[b];
    const BeamForces f =
        beam_forces(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j]);
    if (failure.enabled) {
      const FailureCheck c = failure_check(failure.criterion, f.N, f.M_i, f.M_j, m.b_area[b], m.b_modulus[b],
                                           m.b_eta[b], m.b_xi[b], m.b_tensile[b], m.b_compressive[b]);
      if (c.ratio >= 1.0) {
        broken.push_back({b, c.sigma, c.mode});
        continue;
      }
    }
    s.fx[i] += f.fx;
    s.fy[i] += f.fy;
    s.fx[j] -= f.fx;
    s.fy[j] -= f.fy;
    s.tau[i] += f.tau_i;
    s.tau[j] += f.tau_j;
  }
}

double beam_energy_total(const Model& m, const State& s) {
  double e = 0;
  for (int b = 0; b < m.nb(); ++b) {
    if (s.beam_status[b] != BeamStatus::intact) continue;
    const int i = m.b_i[b], j = m.b_j[b];
    e += beam_energy(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j]);
  }
  return e;
}

}  // namespace bp2d
