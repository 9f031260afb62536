// SPDX-License-Identifier: MIT
#include "engine/beams.h"

#include <algorithm>
#include <chrono>
#include <cmath>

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
  FailureCheck c;
  if (failure.enabled && beam_breaks(failure.criterion, f.N, f.M_i, f.M_j, m.beam_area(b), m.beam_modulus(b),
                                     m.beam_eta(b), m.beam_xi(b), m.beam_tensile(b), m.beam_compressive(b), c)) {
    broken.push_back({b, c.sigma, c.mode});
    return false;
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

void BeamPass::partition(const Model& m, int team_size, const std::vector<double>& share) {
  threads = team_size;
  const int nb = m.nb(), np = m.np();
  beam_first.resize(threads + 1);
  double upto = 0;
  for (int t = 0; t <= threads; ++t) {
    beam_first[t] = share.empty() ? static_cast<int>(int64_t(nb) * t / threads)
                                  : std::clamp(static_cast<int>(std::lround(upto * nb)), beam_first[std::max(t - 1, 0)], nb);
    if (t < threads && !share.empty()) upto += share[t];
  }
  beam_first[0] = 0, beam_first[threads] = nb;
  auto thread_of = [&](int b) {
    return static_cast<int>(std::upper_bound(beam_first.begin(), beam_first.end(), b) - beam_first.begin()) - 1;
  };
  owner.assign(np, 0);  // a particle without beams: thread 0's (it has nothing to add)
  for (int p = 0; p < np; ++p) {
    if (m.adj_start[p] == m.adj_start[p + 1]) continue;
    // adj_beam is in increasing beam order: the first and last beams bound its threads
    const int first = thread_of(m.adj_beam[m.adj_start[p]]), last = thread_of(m.adj_beam[m.adj_start[p + 1] - 1]);
    owner[p] = first == last ? static_cast<uint8_t>(first) : kShared;
  }
  slot_beam.clear();
  slot_first.assign(threads + 1, 0);
  std::vector<int32_t> slot_of(nb, -1);
  for (int t = 0; t < threads; ++t) {
    slot_first[t] = static_cast<int>(slot_beam.size());
    for (int b = beam_first[t]; b < beam_first[t + 1]; ++b)
      if (owner[m.b_i[b]] != t || owner[m.b_j[b]] != t) {
        slot_of[b] = static_cast<int32_t>(slot_beam.size());
        slot_beam.push_back(b);
      }
  }
  slot_first[threads] = static_cast<int>(slot_beam.size());
  shared.clear();
  shared_start.assign(1, 0);
  shared_slot.clear();
  for (int p = 0; p < np; ++p) {
    if (owner[p] != kShared) continue;
    shared.push_back(p);
    shared_start.push_back(shared_start.back() + m.adj_start[p + 1] - m.adj_start[p]);
    for (int k = m.adj_start[p]; k < m.adj_start[p + 1]; ++k) shared_slot.push_back(slot_of[m.adj_beam[k]]);
  }
  slot_forces.resize(slot_beam.size());
  slot_adds.resize(slot_beam.size());
  broken.resize(threads);
  busy_s.assign(threads, {0.0});
  steps_since_balance = 0;
}

void BeamPass::balance(const Model& m) {
  // each thread's cost per beam over its range; new ranges in proportion to the inverse, half
  // way from the old ones (the cost varies along the beams, so a full step would overshoot)
  double slowest = 0, fastest = INFINITY;
  for (const PerThread<double>& b : busy_s) slowest = std::max(slowest, b.value), fastest = std::min(fastest, b.value);
  if (!(slowest > 1.02 * fastest)) {
    busy_s.assign(threads, {0.0});
    steps_since_balance = 0;
    return;
  }
  std::vector<double> share(threads);
  double sum = 0;
  for (int t = 0; t < threads; ++t) {
    const double beams = beam_first[t + 1] - beam_first[t];
    share[t] = beams / std::max(busy_s[t].value, 1e-12);  // beams per second
    sum += share[t];
  }
  for (int t = 0; t < threads; ++t)
    share[t] = 0.5 * share[t] / sum + 0.5 * double(beam_first[t + 1] - beam_first[t]) / m.nb();
  partition(m, threads, share);
}

void accumulate_beam_forces_threaded(const Model& m, State& s, const FailureSpec& failure,
                                     std::vector<BreakEvent>& broken, BeamPass& pass, ThreadTeam& team) {
  if (pass.threads != team.size()) pass.partition(m, team.size());
  if (++pass.steps_since_balance > BeamPass::kBalanceEvery) pass.balance(m);
  const int np = m.np();
  for (PerThread<std::vector<BreakEvent>>& list : pass.broken) list.value.clear();
  team.run([&](int t, int T) {
    int first, last;
    ThreadTeam::range(np, t, T, first, last);
    for (int p = first; p < last; ++p) s.fx[p] = s.ext_fx[p], s.fy[p] = s.ext_fy[p], s.tau[p] = s.ext_tau[p];
    team.barrier();
    const auto start = std::chrono::steady_clock::now();
    std::vector<BreakEvent>& mine = pass.broken[t].value;
    const uint8_t me = static_cast<uint8_t>(t);
    int slot = pass.slot_first[t];
    for (int b = pass.beam_first[t]; b < pass.beam_first[t + 1]; ++b) {
      const int i = m.b_i[b], j = m.b_j[b];
      const bool own_i = pass.owner[i] == me, own_j = pass.owner[j] == me;
      BeamForces f;
      const bool adds = intact_beam_forces(m, s, failure, b, f, mine);
      if (!(own_i && own_j)) {  // the beam's slot, next in beam order
        pass.slot_adds[slot] = adds;
        if (adds) pass.slot_forces[slot] = {f.fx, f.fy, f.tau_i, f.tau_j};
        ++slot;
      }
      if (!adds) continue;
      if (own_i) {
        s.fx[i] += f.fx;
        s.fy[i] += f.fy;
        s.tau[i] += f.tau_i;
      }
      if (own_j) {
        s.fx[j] -= f.fx;
        s.fy[j] -= f.fy;
        s.tau[j] += f.tau_j;
      }
    }
    pass.busy_s[t].value += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    team.barrier();
    // the shared particles: ext_f plus their beams in increasing beam index; i < j, so p is a
    // beam's i end when b_i is p
    const int shared = static_cast<int>(pass.shared.size());
    ThreadTeam::range(shared, t, T, first, last);
    for (int e = first; e < last; ++e) {
      const int p = pass.shared[e];
      int entry = pass.shared_start[e];
      double fx = s.ext_fx[p], fy = s.ext_fy[p], tau = s.ext_tau[p];
      for (int k = m.adj_start[p]; k < m.adj_start[p + 1]; ++k, ++entry) {
        const int sl = pass.shared_slot[entry];
        if (!pass.slot_adds[sl]) continue;
        const BeamPass::Forces& f = pass.slot_forces[sl];
        if (m.b_i[pass.slot_beam[sl]] == p) {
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
  for (const PerThread<std::vector<BreakEvent>>& list : pass.broken) broken.insert(broken.end(), list.value.begin(), list.value.end());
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
