// SPDX-License-Identifier: MIT
#include "engine/beams.h"

#include "engine/beam_kernel.h"

namespace bp2d {
namespace {

// Beam b's forces, if it is intact and holds: false if it is broken, or breaks now (then it is
// reported in `broken`). Inlined into the loops, which then load the Model's array pointers and
// its loop-invariant flags (depth rule, strength factors) once, not per beam.
[[gnu::always_inline]] inline bool intact_beam_forces(const Model& m, const State& s, const FailureSpec& failure, int b, BeamForces& f,
                               std::vector<BreakEvent>& broken) {
  if (s.beam_status[b] != BeamStatus::intact) return false;
  const int i = m.b_i[b], j = m.b_j[b];
  f = beam_forces(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j]);
  if (failure.enabled) {
    const FailureCheck c = failure_check(failure.criterion, f.N, f.M_i, f.M_j, m.beam_area(b), m.beam_modulus(b),
                                         m.beam_eta(b), m.beam_xi(b), m.beam_tensile(b), m.beam_compressive(b));
    if (c.ratio >= 1.0) {
      broken.push_back({b, c.sigma, c.mode});
      return false;
    }
  }
  return true;
}

}  // namespace

void accumulate_beam_forces(const Model& m, State& s, const FailureSpec& failure,
                            std::vector<BreakEvent>& broken) {
  broken.clear();
  const int nb = m.nb();
  for (int b = 0; b < nb; ++b) {
    BeamForces f;
    if (!intact_beam_forces(m, s, failure, b, f, broken)) continue;
    const int i = m.b_i[b], j = m.b_j[b];
    s.fx[i] += f.fx;
    s.fy[i] += f.fy;
    s.fx[j] -= f.fx;
    s.fy[j] -= f.fy;
    s.tau[i] += f.tau_i;
    s.tau[j] += f.tau_j;
  }
}

void accumulate_beam_forces_threaded(const Model& m, State& s, const FailureSpec& failure,
                                     std::vector<BreakEvent>& broken, BeamPass& pass, ThreadTeam& team) {
  const int nb = m.nb(), np = m.np();
  pass.forces.resize(nb);
  pass.adds.resize(nb);
  pass.broken.resize(team.size());
  for (std::vector<BreakEvent>& list : pass.broken) list.clear();
  team.run([&](int t, int T) {
    int first, last;
    ThreadTeam::range(nb, t, T, first, last);
    std::vector<BreakEvent>& mine = pass.broken[t];
    for (int b = first; b < last; ++b) {
      BeamForces f;
      pass.adds[b] = intact_beam_forces(m, s, failure, b, f, mine);
      if (pass.adds[b]) pass.forces[b] = {f.fx, f.fy, f.tau_i, f.tau_j};
    }
    team.barrier();
    // each particle's sum over its beams, in increasing beam index; i < j, so p is a beam's i
    // end when the other end is above it
    ThreadTeam::range(np, t, T, first, last);
    for (int p = first; p < last; ++p) {
      double fx = s.ext_fx[p], fy = s.ext_fy[p], tau = s.ext_tau[p];
      if (s.intact_beams[p] == 0) {  // no beam of it was intact at the start of the step
        s.fx[p] = fx, s.fy[p] = fy, s.tau[p] = tau;
        continue;
      }
      for (int k = m.adj_start[p]; k < m.adj_start[p + 1]; ++k) {
        const int b = m.adj_beam[k];
        if (!pass.adds[b]) continue;
        const BeamPass::Forces& f = pass.forces[b];
        if (m.other_end(k, p) > p) {
          fx += f.fx;
          fy += f.fy;
          tau += f.tau_i;
        } else {
          fx -= f.fx;
          fy -= f.fy;
          tau += f.tau_j;
        }
      }
      s.fx[p] = fx;
      s.fy[p] = fy;
      s.tau[p] = tau;
    }
  });
  broken.clear();
  for (const std::vector<BreakEvent>& list : pass.broken) broken.insert(broken.end(), list.begin(), list.end());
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
