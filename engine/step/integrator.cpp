// SPDX-License-Identifier: MIT
#include "engine/step/integrator.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>

#include "engine/core/lanes.h"

namespace bp2d {
namespace {

inline double sign(double v) { return (v > 0) - (v < 0); }

// A free degree of freedom's new value, a fixed one's old, by bits: the optimiser keeps a
// conditional multiply or divide as a branch (it could trap), which stops the lanes; a mask
// does not. `fixed_mask` is all ones where the degree of freedom is fixed.
inline double unless_fixed(uint64_t fixed_mask, double free_value, double fixed_value) {
  return std::bit_cast<double>((std::bit_cast<uint64_t>(fixed_value) & fixed_mask) |
                               (std::bit_cast<uint64_t>(free_value) & ~fixed_mask));
}

// A run of particles side by side: the update runs in vector lanes (its seven divisions a
// particle bound the stage alone), operation for operation the serial stage's (IEEE division
// rounds the same in a lane; -ffp-contract=off), and each free degree of freedom's damping work
// is kept so that the sum is taken after it in particle order, as before. A fixed degree of
// freedom's term is +0, and subtracting +0 leaves any sum as it was (-0 included).
struct ParticleRun {
  static constexpr int kSize = 64;
  double work_x[kSize], work_y[kSize], work_theta[kSize];
  double kinetic[kSize];  // each particle's kinetic energy after the update (MotionScan)
  uint64_t suspect;       // non-zero if one is non-finite or over the speed (MotionScan)
  uint64_t fixed[kSize];  // Model::p_fixed widened: a byte in the lanes' loop makes GCC take 32 a vector iteration (spills)
};

// solver.tier "fast" (`fast`): each particle's 1/m and 1/I once, its seven divisions products of
// them (a few ulps each).
template <DampingKind kind, bool fast = false>
[[gnu::always_inline]] inline void integrate_run(const Model& m, State& s, double damping, double dt, int first, int n,
                                                 double max_speed2, ParticleRun& R) {
  const double h = 0.5 * dt;
  uint64_t suspect = 0;
  const double *__restrict mass = m.p_mass.data() + first, *__restrict inertia = m.p_inertia.data() + first;
  const uint8_t* __restrict fixed_dof = m.p_fixed.data() + first;
  double *__restrict fx_ = s.fx.data() + first, *__restrict fy_ = s.fy.data() + first, *__restrict tau_ = s.tau.data() + first;
  double *__restrict vx = s.vx.data() + first, *__restrict vy = s.vy.data() + first, *__restrict omega = s.omega.data() + first;
  double *__restrict ux = s.ux.data() + first, *__restrict uy = s.uy.data() + first, *__restrict theta = s.theta.data() + first;
  for (int p = 0; p < n; ++p) R.fixed[p] = fixed_dof[p];
#pragma GCC ivdep  // the state's arrays are distinct
  for (int p = 0; p < n; ++p) {
    const double fx = fx_[p], fy = fy_[p], tau = tau_[p];  // undamped
    double dfx = fx, dfy = fy, dtau = tau;                 // damped
    const double inv_m = 1.0 / mass[p], inv_i = 1.0 / inertia[p];  // unused (dropped) by the exact tier without local damping
    if constexpr (kind == DampingKind::local) {
      const double im = inv_m, ii = inv_i;
      dfx -= damping * std::abs(fx) * sign(vx[p] + h * fx * im);
      dfy -= damping * std::abs(fy) * sign(vy[p] + h * fy * im);
      dtau -= damping * std::abs(tau) * sign(omega[p] + h * tau * ii);
    } else if constexpr (kind == DampingKind::viscous) {
      dfx -= damping * mass[p] * vx[p];
      dfy -= damping * mass[p] * vy[p];
      dtau -= damping * inertia[p] * omega[p];
    }
    fx_[p] = dfx, fy_[p] = dfy, tau_[p] = dtau;
    const uint64_t fixed = R.fixed[p];
    const uint64_t fixed_x = 0 - uint64_t((fixed & kFixX) != 0), fixed_y = 0 - uint64_t((fixed & kFixY) != 0);
    const uint64_t fixed_theta = 0 - uint64_t((fixed & kFixTheta) != 0);
    // every value computed, then selected: no branch in the lanes
    double vx1, vy1, omega1;
    if constexpr (fast) {
      const double dtm = dt * inv_m, dti = dt * inv_i;
      vx1 = vx[p] + dfx * dtm, vy1 = vy[p] + dfy * dtm, omega1 = omega[p] + dtau * dti;
    } else {
      vx1 = vx[p] + dt * dfx / mass[p], vy1 = vy[p] + dt * dfy / mass[p];
      omega1 = omega[p] + dt * dtau / inertia[p];
    }
    vx[p] = unless_fixed(fixed_x, vx1, vx[p]), vy[p] = unless_fixed(fixed_y, vy1, vy[p]);
    omega[p] = unless_fixed(fixed_theta, omega1, omega[p]);
    ux[p] += dt * vx[p];
    uy[p] += dt * vy[p];
    theta[p] += dt * omega[p];
    const double im = fast ? h * inv_m : h / mass[p], ii = fast ? h * inv_i : h / inertia[p];
    const double wx = (dfx - fx) * (vx[p] - im * dfx), wy = (dfy - fy) * (vy[p] - im * dfy);
    const double wtheta = (dtau - tau) * (omega[p] - ii * dtau);
    R.work_x[p] = unless_fixed(fixed_x, wx, 0.0), R.work_y[p] = unless_fixed(fixed_y, wy, 0.0);
    R.work_theta[p] = unless_fixed(fixed_theta, wtheta, 0.0);
    // the health check's tests, as engine/step/health.cpp words them
    const double v2 = vx[p] * vx[p] + vy[p] * vy[p];
    const double all = ux[p] + uy[p] + theta[p] + v2 + omega[p];
    suspect |= static_cast<uint64_t>(!(std::abs(all) <= std::numeric_limits<double>::max())) |
               static_cast<uint64_t>(v2 > max_speed2);
    R.kinetic[p] = 0.5 * (mass[p] * v2 + inertia[p] * omega[p] * omega[p]);
  }
  R.suspect = suspect;
}

// Built for AVX2 and for the baseline (engine/core/lanes.h: the same bits).
[[gnu::always_inline]] inline void integrate_run_any(const Model& m, State& s, DampingKind kind, double damping, double dt,
                                                     int first, int n, double max_speed2, bool fast, ParticleRun& R) {
  if (fast) {
    if (kind == DampingKind::local) integrate_run<DampingKind::local, true>(m, s, damping, dt, first, n, max_speed2, R);
    else if (kind == DampingKind::viscous) integrate_run<DampingKind::viscous, true>(m, s, damping, dt, first, n, max_speed2, R);
    else integrate_run<DampingKind::none, true>(m, s, damping, dt, first, n, max_speed2, R);
    return;
  }
  if (kind == DampingKind::local) integrate_run<DampingKind::local>(m, s, damping, dt, first, n, max_speed2, R);
  else if (kind == DampingKind::viscous) integrate_run<DampingKind::viscous>(m, s, damping, dt, first, n, max_speed2, R);
  else integrate_run<DampingKind::none>(m, s, damping, dt, first, n, max_speed2, R);
}
[[gnu::target("avx2")]] void integrate_run_avx2(const Model& m, State& s, DampingKind kind, double damping, double dt,
                                                 int first, int n, double max_speed2, bool fast, ParticleRun& R) {
  integrate_run_any(m, s, kind, damping, dt, first, n, max_speed2, fast, R);
}
void integrate_run_baseline(const Model& m, State& s, DampingKind kind, double damping, double dt, int first, int n,
                            double max_speed2, bool fast, ParticleRun& R) {
  integrate_run_any(m, s, kind, damping, dt, first, n, max_speed2, fast, R);
}

}  // namespace

double damp_and_integrate(const Model& m, State& s, DampingKind kind, double damping, double dt, int first, int last,
                          MotionScan* scan, double max_speed2, SolverTier tier) {
  double d = 0, kinetic = 0;
  uint64_t suspect = 0;
  ParticleRun R;
  const bool avx2 = lanes_use_avx2(), fast = tier == SolverTier::fast;
  for (int p0 = first; p0 < last; p0 += ParticleRun::kSize) {
    const int n = std::min(ParticleRun::kSize, last - p0);
    if (avx2) integrate_run_avx2(m, s, kind, damping, dt, p0, n, max_speed2, fast, R);
    else integrate_run_baseline(m, s, kind, damping, dt, p0, n, max_speed2, fast, R);
    suspect |= R.suspect;
    if (fast) {  // four partial sums of each, in lane order within the run (the same for any thread count)
      double dp[4] = {0, 0, 0, 0}, kp[4] = {0, 0, 0, 0};
      for (int p = 0; p < n; ++p) {
        dp[p & 3] += (R.work_x[p] + R.work_y[p]) + R.work_theta[p];
        kp[p & 3] += R.kinetic[p];
      }
      d -= (dp[0] + dp[1]) + (dp[2] + dp[3]);
      kinetic += (kp[0] + kp[1]) + (kp[2] + kp[3]);
      continue;
    }
    // the kinetic energy's sum runs beside the damping's, which is longer
    for (int p = 0; p < n; ++p) {
      d -= R.work_x[p];
      d -= R.work_y[p];
      d -= R.work_theta[p];
      kinetic += R.kinetic[p];
    }
  }
  if (scan) scan->suspect = suspect != 0, scan->kinetic = kinetic;
  return d;
}

}  // namespace bp2d
