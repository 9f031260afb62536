// SPDX-License-Identifier: MIT
#include "engine/step/beams.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/step/beam_kernel.h"
#include "engine/step/cohesive_law.h"
#include "engine/core/lanes.h"

namespace bp2d {
namespace {

// The beam stage a run of consecutive beams at a time, side by side (structure of arrays), so
// that the beams' arithmetic runs in vector lanes and the beams overlap: one beam alone is a
// chain of dependent square root, divisions and atan2 longer than the processor's window. Each
// lane computes what beam_forces does for one beam, operation for operation (IEEE division and
// square root round the same in a lane as alone, -ffp-contract=off keeps every product rounded),
// and the chord's rotation is chord_rotation_series' (libm's double, or libm where it declines):
// the bits are the one-beam kernel's. Eq. 7 is screened in the lanes and decided by beam_breaks
// itself. A run's broken beams are computed too (cheaper than leaving lanes out) and dropped; a
// run with none intact is skipped.
struct BeamRun {
  static constexpr int kSize = 64;
  // gathered from the two ends, the sections and the strength records
  double dx0[kSize], dy0[kSize], dux[kSize], duy[kSize], theta_i[kSize], theta_j[kSize];
  double length[kSize], alpha[kSize], s[kSize], beta[kSize];  // Model::beam_section
  double depth[kSize], eta[kSize], xi[kSize], ft[kSize], fc[kSize];  // Model::beam_depth, ..., Eq7Source::gathered
  // The lanes' flags are as wide as their doubles: a bool array makes GCC's vectoriser take 32
  // beams a vector iteration (one byte each in a ymm), every double value then 8 registers, and
  // the loop spills about one instruction in two; 8-byte flags keep it at 4 beams an iteration.
  uint64_t redo[kSize];  // chord_rotation_series declined, or an end's rotation from the chord is past +-pi
  double fx[kSize], fy[kSize], tau_i[kSize], tau_j[kSize];
  double N[kSize], M_i[kSize], M_j[kSize];   // with failure on
  uint64_t suspect[kSize];                    // Eq. 7 may break it by the one bound
  bool fibre_suspect[kSize];                  // and by each fibre's own: beam_breaks decides
  bool holds[kSize];                          // intact, and does not break now
  // failure.law "cohesive": the effective shear force, the law's values (gathered) and damage
  double Q[kSize], coh_c[kSize], coh_mu[kSize], damage[kSize];
  double kappa[kSize];  // max(State::beam_kappa, 1): the loading function's bound so far
  double crush[kSize];  // State::beam_crush, the compressive damage D_c (compression_cap.h), or 0
};

// Where the lanes find a beam's section depth and Eq. 7 values: gathered into the run (a random
// packing's depth from the radii, or several records), or read in the lanes as Model's accessors
// compute them (0.618 l, the one record, times the strength law's factor).
enum class Eq7Source { gathered, uniform, uniform_scattered };

// The per-beam arrays the lanes read, and the Eq. 7 record when every beam has the same one.
struct BeamArrays {
  const double* __restrict factor;  // the strength law's, or null
  double thickness;
  Model::Strength record;           // strengths[0]
  Eq7Source source;
  bool axial_sign;                  // FailureCriterion::axial_sign: N's sign picks the fibre
  CohesiveMaterial cohesive;        // failure.law "cohesive": cohesive[0]
  bool fast = false;                // solver.tier "fast" (the brittle law's runs)
};


// Beam k's section depth and Eq. 7 values: Model::beam_depth, beam_eta, beam_xi, beam_tensile,
// beam_compressive.
template <Eq7Source source>
[[gnu::always_inline]] inline void eq7_values(const BeamArrays& a, int b0, int k, const BeamRun& R, double& h, double& eta,
                                              double& xi, double& ft, double& fc) {
  if constexpr (source == Eq7Source::gathered) {
    h = R.depth[k], eta = R.eta[k], xi = R.xi[k], ft = R.ft[k], fc = R.fc[k];
  } else {
    const int b = b0 + k;
    const double factor = source == Eq7Source::uniform_scattered ? a.factor[b] : 1.0;
    h = 0.618 * R.length[k], eta = a.record.eta, xi = a.record.xi;
    ft = a.record.tensile * factor, fc = a.record.compressive * factor;
  }
}

// Beam k's cohesion and friction coefficient (failure.law "cohesive"), as eq7_values.
template <Eq7Source source>
[[gnu::always_inline]] inline void cohesive_values(const BeamArrays& a, int b0, int k, const BeamRun& R, double& c,
                                                   double& mu) {
  if constexpr (source == Eq7Source::gathered) {
    c = R.coh_c[k], mu = R.coh_mu[k];
  } else {
    const double factor = source == Eq7Source::uniform_scattered ? a.factor[b0 + k] : 1.0;
    c = a.cohesive.cohesion * factor, mu = a.cohesive.friction;
  }
}

// Beam k's Eq. 7 screen in the lanes. Both fibre stresses are at most eta |N| / A + xi max|M| / W
// = (eta |N| h + 6 xi max|M|) / (d h^2) (A = d h, W = d h^2 / 6). Under 0.49 of the lower
// strength, without the divisions (their rounding is ulps, the margin 2 %), beam_breaks' own
// prefilter clears the beam too: it holds. The rest are screened again fibre by fibre
// (fibre_screen), and what remains gets beam_breaks itself, after the lanes.
template <Eq7Source source>
[[gnu::always_inline]] inline void eq7_screen(const BeamArrays& a, int b0, int k, const BeamForces& f, BeamRun& R) {
  double h, eta, xi, ft, fc;
  eq7_values<source>(a, b0, k, R, h, eta, xi, ft, fc);
  const double bending = std::max(std::abs(f.M_i), std::abs(f.M_j));
  R.suspect[k] = !(eta * std::abs(f.N) * h + 6.0 * xi * bending < 0.49 * std::min(ft, fc) * (a.thickness * h * h));
  R.N[k] = f.N, R.M_i[k] = f.M_i, R.M_j[k] = f.M_j;
}

// Beam k of the run: forces, and with failure on whether Eq. 7 may break it. In the lanes the
// chord's rotation is chord_rotation_series' and the end rotations from the chord are taken
// unwrapped; R.redo says where either is not what beam_forces does, and those beams are done
// again one at a time with libm's atan2 and wrap_angle.
template <bool failure, Eq7Source source, bool lanes, bool cohesive = false>
[[gnu::always_inline]] inline void beam_run_beam(const BeamArrays& a, int b0, int k, BeamRun& R) {
  const BeamConstants bc{R.alpha[k], R.s[k], R.beta[k], R.length[k], R.dx0[k], R.dy0[k]};
  const BeamChord c = beam_chord(bc, R.dux[k], R.duy[k]);
  double ti, tj;
  if constexpr (lanes) {
    bool exact;
    const double psi = chord_rotation_series(c.sin_arg, c.cos_arg, exact);
    ti = R.theta_i[k] - psi, tj = R.theta_j[k] - psi;
    constexpr double pi = std::numbers::pi;
    R.redo[k] = !exact | (ti > pi) | (ti < -pi) | (tj > pi) | (tj < -pi);  // | : no branch
  } else {
    const double psi = std::atan2(c.sin_arg, c.cos_arg);
    ti = wrap_angle(R.theta_i[k] - psi), tj = wrap_angle(R.theta_j[k] - psi);
  }
  BeamForces f;
  beam_end_forces(bc, c, ti, tj, f);
  R.fx[k] = f.fx, R.fy[k] = f.fy, R.tau_i[k] = f.tau_i, R.tau_j[k] = f.tau_j;
  if constexpr (cohesive) {
    R.N[k] = f.N, R.Q[k] = f.Q, R.M_i[k] = f.M_i, R.M_j[k] = f.M_j;
    // cohesive_loading's r^2 > 1 and its cap, times (ft A h S)^2 and A h (S = (c + mu sigma_c) A):
    // no division. A 2 % margin over their rounding; cohesive_update decides the suspects.
    double h, eta, xi, ft, fc, coh, mu;
    eq7_values<source>(a, b0, k, R, h, eta, xi, ft, fc);
    cohesive_values<source>(a, b0, k, R, coh, mu);
    const double A = a.thickness * h, ftAh = ft * A * h;
    const double bending = 3.0 * std::abs(f.M_i - f.M_j), axial = f.N * h;  // 6 |M_mid| and N h
    const double S = coh * A + mu * std::max(-f.N, 0.0);
    const double st = std::max(axial + bending, 0.0) * S, sq = std::abs(f.Q) * ftAh, lim = ftAh * S * R.kappa[k];
    // suspect: past (or near) the largest loading so far, or at the cap; cohesive_update decides
    R.suspect[k] = (st * st + sq * sq > 0.96 * (lim * lim)) | (bending - axial >= 0.98 * fc * A * h);
    // the beam's damage as it is: damage_forces, here in the lanes (a suspect's are redone after)
    const double D = R.damage[k], keep = 1.0 - D, compressive = (D - R.crush[k]) * std::min(f.N, 0.0);
    R.fx[k] = keep * f.fx + compressive * (c.dx / c.L), R.fy[k] = keep * f.fy + compressive * (c.dy / c.L);
    R.tau_i[k] = keep * f.tau_i, R.tau_j[k] = keep * f.tau_j;
  }
  if constexpr (failure) eq7_screen<source>(a, b0, k, f, R);
}

// solver.tier "fast": beam k of the run by beam_forces_fast; R.redo where it does not apply (the
// caller then computes the beam by beam_run_beam<..., false>, as the exact tier).
template <bool failure, Eq7Source source>
[[gnu::always_inline]] inline void beam_run_beam_fast(const BeamArrays& a, int b0, int k, BeamRun& R) {
  const BeamConstants bc{R.alpha[k], R.s[k], R.beta[k], R.length[k], R.dx0[k], R.dy0[k]};
  BeamForces f;
  bool redo;
  beam_forces_fast(bc, R.dux[k], R.duy[k], R.theta_i[k], R.theta_j[k], f, redo);
  R.redo[k] = redo;
  R.fx[k] = f.fx, R.fy[k] = f.fy, R.tau_i[k] = f.tau_i, R.tau_j[k] = f.tau_j;
  if constexpr (failure) eq7_screen<source>(a, b0, k, f, R);
}

// A suspect of the one bound again, each fibre against its own strength: Eq. 7's fibre stresses
// times d h^2 are eta N h + 6 xi max|M| in tension and -eta N h + 6 xi max|M| in compression,
// each under 0.49 of its strength times d h^2 (the same margin), and the beam holds. In a loaded
// specimen the one bound passes most beams on (71.5 % at the moonshot's checkpoint), each then
// costing beam_breaks' divisions and a mispredicted branch; a second pass, over runs with a
// suspect only, keeps a specimen at rest as cheap as before. A fibre the criterion does not
// check is -inf to beam_breaks, under any strength (> 0). | and &: no branch.
template <Eq7Source source>
[[gnu::always_inline]] inline bool fibre_screen(const BeamArrays& a, int b0, int k, const BeamRun& R) {
  double h, eta, xi, ft, fc;
  eq7_values<source>(a, b0, k, R, h, eta, xi, ft, fc);
  const double N = R.N[k];
  const double axial = eta * N * h, bending = 6.0 * xi * std::max(std::abs(R.M_i[k]), std::abs(R.M_j[k]));
  const double section = a.thickness * h * h;
  const bool tension_under = (axial + bending < 0.49 * ft * section) | (a.axial_sign & (N < 0));
  const bool compression_under = (bending - axial < 0.49 * fc * section) | (a.axial_sign & (N >= 0));
  return !(tension_under & compression_under);
}

// Some flag of the run is set: an OR of 8-byte flags, vectorised (a bool would be a serial
// chain); most runs have no redo, and this is one OR instead of a branch a beam.
[[gnu::always_inline]] inline bool any_flag(const uint64_t* flag, int n) {
  uint64_t any = 0;
  for (int k = 0; k < n; ++k) any |= flag[k];
  return any != 0;
}

// True: some beam of the run is a suspect of the one bound (only with failure on); then
// fibre_suspect holds the second screen's verdicts.
template <bool failure, Eq7Source source, bool fast = false>
[[gnu::always_inline]] inline bool beam_run_forces_with(const BeamArrays& a, int b0, int n, BeamRun& R) {
  if constexpr (fast)
    for (int k = 0; k < n; ++k) beam_run_beam_fast<failure, source>(a, b0, k, R);
  else
    for (int k = 0; k < n; ++k) beam_run_beam<failure, source, true>(a, b0, k, R);
  if (any_flag(R.redo, n))
    for (int k = 0; k < n; ++k)
      if (R.redo[k]) beam_run_beam<failure, source, false>(a, b0, k, R);
  if constexpr (failure) {
    if (!any_flag(R.suspect, n)) return false;
    for (int k = 0; k < n; ++k) R.fibre_suspect[k] = fibre_screen<source>(a, b0, k, R);
    return true;
  }
  return false;
}

// failure.law "cohesive": in the lanes the effective forces, the envelope's screen (cohesive_loading
// against the beam's largest loading so far, without a division) and, for the beams it passes,
// their damage's forces (damage_forces): R.suspect for a beam loading past its history or at the
// cap, whose forces stay effective for cohesive_update to decide after the lanes. True: a suspect.
template <Eq7Source source>
[[gnu::always_inline]] inline bool beam_run_cohesive_with(const BeamArrays& a, int b0, int n, BeamRun& R) {
  for (int k = 0; k < n; ++k) beam_run_beam<false, source, true, true>(a, b0, k, R);
  if (any_flag(R.redo, n))
    for (int k = 0; k < n; ++k)
      if (R.redo[k]) beam_run_beam<false, source, false, true>(a, b0, k, R);
  return any_flag(R.suspect, n);
}
[[gnu::always_inline]] inline bool beam_run_cohesive_any(const BeamArrays& a, int b0, int n, BeamRun& R) {
  if (a.source == Eq7Source::gathered) return beam_run_cohesive_with<Eq7Source::gathered>(a, b0, n, R);
  if (a.source == Eq7Source::uniform) return beam_run_cohesive_with<Eq7Source::uniform>(a, b0, n, R);
  return beam_run_cohesive_with<Eq7Source::uniform_scattered>(a, b0, n, R);
}
[[gnu::target("avx2")]] bool beam_run_cohesive_avx2(const BeamArrays& a, int b0, int n, BeamRun& R) {
  return beam_run_cohesive_any(a, b0, n, R);
}
bool beam_run_cohesive_baseline(const BeamArrays& a, int b0, int n, BeamRun& R) {
  return beam_run_cohesive_any(a, b0, n, R);
}

// The lanes' loop, built for AVX2 and for the baseline (engine/core/lanes.h: the same bits).
[[gnu::always_inline]] inline bool beam_run_forces_any(const BeamArrays& a, int b0, int n, bool failure, BeamRun& R) {
  // one loop per case, so that no branch is in the lanes
  if (!failure) return beam_run_forces_with<false, Eq7Source::gathered>(a, b0, n, R);
  if (a.source == Eq7Source::gathered) return beam_run_forces_with<true, Eq7Source::gathered>(a, b0, n, R);
  if (a.source == Eq7Source::uniform) return beam_run_forces_with<true, Eq7Source::uniform>(a, b0, n, R);
  return beam_run_forces_with<true, Eq7Source::uniform_scattered>(a, b0, n, R);
}
// solver.tier "fast": its own functions, so that the exact tier's stay as they were (in one
// function the eight loops outgrow GCC's inlining limits and the exact ones leave the lanes)
[[gnu::always_inline]] inline bool beam_run_forces_fast_any(const BeamArrays& a, int b0, int n, bool failure, BeamRun& R) {
  if (!failure) return beam_run_forces_with<false, Eq7Source::gathered, true>(a, b0, n, R);
  if (a.source == Eq7Source::gathered) return beam_run_forces_with<true, Eq7Source::gathered, true>(a, b0, n, R);
  if (a.source == Eq7Source::uniform) return beam_run_forces_with<true, Eq7Source::uniform, true>(a, b0, n, R);
  return beam_run_forces_with<true, Eq7Source::uniform_scattered, true>(a, b0, n, R);
}
[[gnu::target("avx2")]] bool beam_run_forces_avx2(const BeamArrays& a, int b0, int n, bool failure, BeamRun& R) {
  return beam_run_forces_any(a, b0, n, failure, R);
}
bool beam_run_forces_baseline(const BeamArrays& a, int b0, int n, bool failure, BeamRun& R) {
  return beam_run_forces_any(a, b0, n, failure, R);
}
[[gnu::target("avx2")]] bool beam_run_forces_fast_avx2(const BeamArrays& a, int b0, int n, bool failure, BeamRun& R) {
  return beam_run_forces_fast_any(a, b0, n, failure, R);
}
bool beam_run_forces_fast_baseline(const BeamArrays& a, int b0, int n, bool failure, BeamRun& R) {
  return beam_run_forces_fast_any(a, b0, n, failure, R);
}

// Beams [b0, b0 + n), n <= kSize: R's forces of each, `holds` for the intact ones that do not
// break now; those that break now are appended to `broken` (beam order). False: none is intact.
[[gnu::always_inline]] inline bool beam_run(const Model& m, const State& s, const BeamArrays& a,
                                            const FailureSpec& failure, int b0, int n, BeamRun& R,
                                            std::vector<BreakEvent>& broken) {
  const BeamStatus* status = s.beam_status.data() + b0;
  int intact = 0;
  for (int k = 0; k < n; ++k) intact += status[k] == BeamStatus::intact;
  if (intact == 0) return false;
  const int32_t *bi = m.b_i.data() + b0, *bj = m.b_j.data() + b0;
  const double *x0 = m.p_x0.data(), *y0 = m.p_y0.data(), *ux = s.ux.data(), *uy = s.uy.data(), *theta = s.theta.data();
  for (int k = 0; k < n; ++k) {
    const int i = bi[k], j = bj[k];
    R.dx0[k] = x0[j] - x0[i], R.dy0[k] = y0[j] - y0[i];  // Model::beam_dx0, beam_dy0
    R.dux[k] = ux[j] - ux[i], R.duy[k] = uy[j] - uy[i];
    R.theta_i[k] = theta[i], R.theta_j[k] = theta[j];
  }
  for (int k = 0; k < n; ++k) {
    const Model::Section& c = m.beam_section(b0 + k);
    R.length[k] = c.length, R.alpha[k] = c.alpha, R.s[k] = c.s, R.beta[k] = c.beta;
  }
  if (failure.enabled && a.source == Eq7Source::gathered) {  // Model::beam_depth, beam_eta, ... beam_compressive
    for (int k = 0; k < n; ++k) {
      const int b = b0 + k;
      R.depth[k] = m.section_depth(bi[k], bj[k], R.length[k]);
      const Model::Strength& r = m.strengths[m.b_strength[b]];
      const double factor = a.factor ? a.factor[b] : 1.0;
      R.eta[k] = r.eta, R.xi[k] = r.xi, R.ft[k] = r.tensile * factor, R.fc[k] = r.compressive * factor;
    }
  }
  const bool avx2 = lanes_use_avx2();
  const bool suspects = a.fast ? (avx2 ? beam_run_forces_fast_avx2(a, b0, n, failure.enabled, R)
                                       : beam_run_forces_fast_baseline(a, b0, n, failure.enabled, R))
                               : (avx2 ? beam_run_forces_avx2(a, b0, n, failure.enabled, R)
                                       : beam_run_forces_baseline(a, b0, n, failure.enabled, R));
  for (int k = 0; k < n; ++k) R.holds[k] = status[k] == BeamStatus::intact;
  if (!suspects) return true;
  for (int k = 0; k < n; ++k) {
    // one branch, taken for the few that may break (each of these alone would mispredict)
    if (!(R.holds[k] & R.suspect[k] & R.fibre_suspect[k])) continue;
    const int b = b0 + k;
    FailureCheck c;
    if (beam_breaks(failure.criterion, R.N[k], R.M_i[k], R.M_j[k], m.beam_area(b), m.beam_modulus(b), m.beam_eta(b),
                    m.beam_xi(b), m.beam_tensile(b), m.beam_compressive(b), c)) {
      broken.push_back({b0 + k, c.sigma, c.mode});
      R.holds[k] = false;
    }
  }
  return true;
}

// beam_run for failure.law "cohesive": the same contract (R's forces, `holds`, breaks appended),
// the forces those of the beams' damage, the damage and its dissipation updated in `s`.
[[gnu::always_inline]] inline bool beam_run_cohesive(const Model& m, State& s, const BeamArrays& a, int b0, int n,
                                                     BeamRun& R, std::vector<BreakEvent>& broken) {
  const BeamStatus* status = s.beam_status.data() + b0;
  int intact = 0;
  for (int k = 0; k < n; ++k) intact += status[k] == BeamStatus::intact;
  if (intact == 0) return false;
  const int32_t *bi = m.b_i.data() + b0, *bj = m.b_j.data() + b0;
  const double *x0 = m.p_x0.data(), *y0 = m.p_y0.data(), *ux = s.ux.data(), *uy = s.uy.data(), *theta = s.theta.data();
  for (int k = 0; k < n; ++k) {
    const int i = bi[k], j = bj[k];
    R.dx0[k] = x0[j] - x0[i], R.dy0[k] = y0[j] - y0[i];
    R.dux[k] = ux[j] - ux[i], R.duy[k] = uy[j] - uy[i];
    R.theta_i[k] = theta[i], R.theta_j[k] = theta[j];
  }
  for (int k = 0; k < n; ++k) {
    const Model::Section& c = m.beam_section(b0 + k);
    R.length[k] = c.length, R.alpha[k] = c.alpha, R.s[k] = c.s, R.beta[k] = c.beta;
  }
  const double *damage = s.beam_damage.data() + b0, *kappa = s.beam_kappa.data() + b0;
  for (int k = 0; k < n; ++k) R.damage[k] = damage[k], R.kappa[k] = std::max(kappa[k], 1.0);
  if (s.beam_crush.empty()) std::fill(R.crush, R.crush + n, 0.0);
  else std::copy(s.beam_crush.data() + b0, s.beam_crush.data() + b0 + n, R.crush);
  if (a.source == Eq7Source::gathered) {  // Model::beam_depth, ..., beam_cohesive
    for (int k = 0; k < n; ++k) {
      const int b = b0 + k;
      R.depth[k] = m.section_depth(bi[k], bj[k], R.length[k]);
      const uint8_t record = m.b_strength[b];
      const Model::Strength& st = m.strengths[record];
      const CohesiveMaterial& p = m.cohesive[record];
      const double factor = a.factor ? a.factor[b] : 1.0;
      R.ft[k] = st.tensile * factor, R.fc[k] = st.compressive * factor, R.coh_c[k] = p.cohesion * factor;
      R.coh_mu[k] = p.friction;
    }
  }
  const bool suspects = lanes_use_avx2() ? beam_run_cohesive_avx2(a, b0, n, R) : beam_run_cohesive_baseline(a, b0, n, R);
  for (int k = 0; k < n; ++k) R.holds[k] = status[k] == BeamStatus::intact;
  const bool plastic = !s.beam_plastic_N.empty();
  // with a plastic part: the beams with a permanent deformation get their forces about it (the lanes'
  // are about the rest state); a suspect's are redone below anyway
  if (plastic)
    for (int k = 0; k < n; ++k) {
      const int b = b0 + k;
      const PlasticForces p{s.beam_plastic_N[b], s.beam_plastic_Mi[b], s.beam_plastic_Mj[b]};
      if (!R.holds[k] || (p.N == 0 && p.M_i == 0 && p.M_j == 0)) continue;
      const double dx = R.dx0[k] + R.dux[k], dy = R.dy0[k] + R.duy[k], L = std::sqrt(dx * dx + dy * dy);
      plastic_damage_forces(R.damage[k], p, R.N[k], R.M_i[k], R.M_j[k], L, dx / L, dy / L, R.fx[k], R.fy[k],
                            R.tau_i[k], R.tau_j[k]);
    }
  if (!suspects) return true;
  for (int k = 0; k < n; ++k) {
    if (!(R.holds[k] & R.suspect[k])) continue;
    const int b = b0 + k;
    const CohesiveRecord r = cohesive_record(m, b);
    const double A = m.beam_area(b), W = m.beam_modulus(b), N = R.N[k];
    const EffectiveForces f{N, R.Q[k], R.M_i[k], R.M_j[k], 0.5 * N * N / R.alpha[k],
                            bending_energy(R.s[k], R.beta[k], R.M_i[k], R.M_j[k])};
    CompressionState cs{R.crush[k]};  // the compression cap's softening (never with a plastic part: refused)
    PlasticForces p{};
    if (plastic) p = {s.beam_plastic_N[b], s.beam_plastic_Mi[b], s.beam_plastic_Mj[b]};
    const CohesiveStep st = plastic ? cohesive_update_plastic(r, A, W, f, R.alpha[k], R.s[k], R.beta[k], s.beam_damage[b],
                                                              s.beam_kappa[b], p)
                                    : cohesive_update(r, A, W, f, s.beam_damage[b], s.beam_kappa[b],
                                                      s.beam_crush.empty() ? nullptr : &cs);
    if (!s.beam_crush.empty()) s.beam_crush[b] = cs.crush, s.beam_dissipated[b] += cs.dissipated;
    if (st.crushed) {
      broken.push_back({b, cohesive_loading(r, A, W, N, f.Q, f.M_i, f.M_j).sigma_compressive, BeamStatus::broken_compression});
      R.holds[k] = false;
      continue;
    }
    s.beam_damage[b] = st.D, s.beam_kappa[b] = st.kappa, s.beam_dissipated[b] += st.dissipated;
    if (st.dissipated > 0) s.beam_dissipated_II[b] += st.dissipated * (1.0 - st.mode_I);
    if (plastic) s.beam_plastic_N[b] = p.N, s.beam_plastic_Mi[b] = p.M_i, s.beam_plastic_Mj[b] = p.M_j;
    if (st.D >= 1.0) {  // fully damaged: removed, its particles to the contact law
      broken.push_back({b, st.kappa * r.ft, BeamStatus::broken_tension});
      R.holds[k] = false;
      continue;
    }
    // the effective forces again (beam_end_forces' expressions), then the new damage's
    const double dx = R.dx0[k] + R.dux[k], dy = R.dy0[k] + R.duy[k], L = std::sqrt(dx * dx + dy * dy);
    const double ex = dx / L, ey = dy / L;
    if (plastic) {
      plastic_damage_forces(st.D, p, N, f.M_i, f.M_j, L, ex, ey, R.fx[k], R.fy[k], R.tau_i[k], R.tau_j[k]);
      continue;
    }
    R.fx[k] = N * ex + f.Q * ey, R.fy[k] = N * ey - f.Q * ex, R.tau_i[k] = -f.M_i, R.tau_j[k] = -f.M_j;
    if (st.D > 0) damage_forces(st.D, N, ex, ey, R.fx[k], R.fy[k], R.tau_i[k], R.tau_j[k]);
    if (cs.crush > 0) crush_forces(cs.crush, N, ex, ey, R.fx[k], R.fy[k]);
  }
  return true;
}

// One run of the stage by the case's law.
[[gnu::always_inline]] inline bool beam_run_law(const Model& m, State& s, const BeamArrays& a, const FailureSpec& failure,
                                                int b0, int n, BeamRun& R, std::vector<BreakEvent>& broken) {
  if (failure.cohesive()) return beam_run_cohesive(m, s, a, b0, n, R, broken);
  return beam_run(m, s, a, failure, b0, n, R, broken);
}

// Adds beam k's forces into its ends as `fx[i] += fx_k; fx[j] -= fx_k; ...` would, beam after
// beam: the i end's sums stay in registers while consecutive beams share it (a lattice's beams
// go by their lower end, about three a particle), so each particle gets the same sums in the same
// order without the chain of a store and a load per beam. A j end that is the held particle (a
// beam order not by the lower end, or the threaded stage's beam whose i is another thread's) is
// added to the held sums, in its turn as well.
struct ScatterToEnds {
  double *fx, *fy, *tau;
  int held = -1;
  double hx = 0, hy = 0, ht = 0;
  [[gnu::always_inline]] void add_i(int i, const BeamRun& R, int k) {
    if (i != held) {
      flush();
      held = i, hx = fx[i], hy = fy[i], ht = tau[i];
    }
    hx += R.fx[k], hy += R.fy[k], ht += R.tau_i[k];
  }
  [[gnu::always_inline]] void add_j(int j, const BeamRun& R, int k) {
    if (j == held)
      hx -= R.fx[k], hy -= R.fy[k], ht += R.tau_j[k];
    else
      fx[j] -= R.fx[k], fy[j] -= R.fy[k], tau[j] += R.tau_j[k];
  }
  void flush() {
    if (held >= 0) fx[held] = hx, fy[held] = hy, tau[held] = ht;
    held = -1;
  }
};

BeamArrays beam_arrays(const Model& m, const FailureSpec& failure, SolverTier tier) {
  const double* factor = m.b_strength_factor.empty() ? nullptr : m.b_strength_factor.data();
  const Eq7Source source = m.beam_depth_rule == Model::Depth::radii || m.strengths.size() != 1 ? Eq7Source::gathered
                           : factor                                                              ? Eq7Source::uniform_scattered
                                                                                                 : Eq7Source::uniform;
  return {factor, m.thickness,
          m.strengths.empty() ? Model::Strength{} : m.strengths[0], source,
          failure.criterion == FailureCriterion::axial_sign, m.cohesive.empty() ? CohesiveMaterial{} : m.cohesive[0],
          tier == SolverTier::fast};
}

}  // namespace

void accumulate_beam_forces(const Model& m, State& s, const FailureSpec& failure,
                            std::vector<BreakEvent>& broken, SolverTier tier) {
  broken.clear();
  const int nb = m.nb();
  const BeamArrays a = beam_arrays(m, failure, tier);
  BeamRun R;
  const int32_t *bi = m.b_i.data(), *bj = m.b_j.data();
  ScatterToEnds ends{s.fx.data(), s.fy.data(), s.tau.data()};
  for (int b0 = 0; b0 < nb; b0 += BeamRun::kSize) {
    const int n = std::min(BeamRun::kSize, nb - b0);
    if (!beam_run_law(m, s, a, failure, b0, n, R, broken)) continue;
    for (int k = 0; k < n; ++k) {
      if (!R.holds[k]) continue;
      ends.add_i(bi[b0 + k], R, k);
      ends.add_j(bj[b0 + k], R, k);
    }
  }
  ends.flush();
}

void BeamPass::partition(const Model& m, int team_size) {
  if (threads != team_size) shares.reset(team_size);
  threads = team_size;
  const int nb = m.nb(), np = m.np();
  shares.split(nb, threads, beam_first);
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
}

void BeamPass::balance(const Model& m) {
  if (shares.balance(beam_first)) partition(m, threads);
}

void accumulate_beam_forces_threaded(const Model& m, State& s, const FailureSpec& failure,
                                     std::vector<BreakEvent>& broken, BeamPass& pass, ThreadTeam& team,
                                     SolverTier tier) {
  if (pass.threads != team.size()) pass.partition(m, team.size());
  if (++pass.shares.since_balance > BeamPass::kBalanceEvery) pass.balance(m);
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
    const int slot_end = pass.slot_first[t + 1];
    const BeamArrays a = beam_arrays(m, failure, tier);
    BeamRun R;
    const int32_t *bi = m.b_i.data(), *bj = m.b_j.data();
    ScatterToEnds ends{s.fx.data(), s.fy.data(), s.tau.data()};
    for (int b0 = pass.beam_first[t]; b0 < pass.beam_first[t + 1]; b0 += BeamRun::kSize) {
      const int n = std::min(BeamRun::kSize, pass.beam_first[t + 1] - b0);
      if (!beam_run_law(m, s, a, failure, b0, n, R, mine)) {  // none intact: only the slots to clear
        for (; slot < slot_end && pass.slot_beam[slot] < b0 + n; ++slot) pass.slot_adds[slot] = false;
        continue;
      }
      for (int k = 0; k < n; ++k) {
        const int b = b0 + k, i = bi[b], j = bj[b];
        const bool adds = R.holds[k];
        bool own_i = true, own_j = true;  // a beam not in the slot list has both ends this thread's
        if (slot < slot_end && pass.slot_beam[slot] == b) {  // the beam's slot, next in beam order
          own_i = pass.owner[i] == me, own_j = pass.owner[j] == me;
          pass.slot_adds[slot] = adds;
          if (adds) pass.slot_forces[slot] = {R.fx[k], R.fy[k], R.tau_i[k], R.tau_j[k]};
          ++slot;
        }
        if (!adds) continue;
        if (own_i) ends.add_i(i, R, k);
        if (own_j) ends.add_j(j, R, k);
      }
    }
    ends.flush();
    pass.shares.add_busy(t, start);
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
    if (!s.beam_plastic_N.empty())
      e += damaged_beam_energy(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j],
                               s.beam_damage[b], {s.beam_plastic_N[b], s.beam_plastic_Mi[b], s.beam_plastic_Mj[b]});
    else if (!s.beam_damage.empty())
      e += damaged_beam_energy(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j],
                               s.beam_damage[b], s.beam_crush.empty() ? 0.0 : s.beam_crush[b]);
    else
      e += beam_energy(beam_constants(m, b), s.ux[j] - s.ux[i], s.uy[j] - s.uy[i], s.theta[i], s.theta[j]);
  }
  return e;
}

}  // namespace bp2d
