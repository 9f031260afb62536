// SPDX-License-Identifier: MIT
#include "engine/integrator.h"

#include <cmath>

namespace bp2d {
namespace {

inline double sign(double v) { return (v > 0) - (v < 0); }

}  // namespace

double damp_and_integrate(const Model& m, State& s, DampingKind kind, double damping, double dt, int first, int last) {
  const double h = 0.5 * dt;
  double d = 0;
  for (int p = first; p < last; ++p) {
    const double fx = s.fx[p], fy = s.fy[p], tau = s.tau[p];  // undamped
    double dfx = fx, dfy = fy, dtau = tau;                    // damped
    if (kind == DampingKind::local) {
      const double im = 1.0 / m.p_mass[p], ii = 1.0 / m.p_inertia[p];
      dfx -= damping * std::abs(fx) * sign(s.vx[p] + h * fx * im);
      dfy -= damping * std::abs(fy) * sign(s.vy[p] + h * fy * im);
      dtau -= damping * std::abs(tau) * sign(s.omega[p] + h * tau * ii);
    } else if (kind == DampingKind::viscous) {
      dfx -= damping * m.p_mass[p] * s.vx[p];
      dfy -= damping * m.p_mass[p] * s.vy[p];
      dtau -= damping * m.p_inertia[p] * s.omega[p];
    }
    s.fx[p] = dfx, s.fy[p] = dfy, s.tau[p] = dtau;
    const uint8_t fixed = m.p_fixed[p];
    if (!(fixed & kFixX)) s.vx[p] += dt * dfx / m.p_mass[p];
    if (!(fixed & kFixY)) s.vy[p] += dt * dfy / m.p_mass[p];
    if (!(fixed & kFixTheta)) s.omega[p] += dt * dtau / m.p_inertia[p];
    s.ux[p] += dt * s.vx[p];
    s.uy[p] += dt * s.vy[p];
    s.theta[p] += dt * s.omega[p];
    const double im = h / m.p_mass[p], ii = h / m.p_inertia[p];
    if (!(fixed & kFixX)) d -= (dfx - fx) * (s.vx[p] - im * dfx);
    if (!(fixed & kFixY)) d -= (dfy - fy) * (s.vy[p] - im * dfy);
    if (!(fixed & kFixTheta)) d -= (dtau - tau) * (s.omega[p] - ii * dtau);
  }
  return d;
}

}  // namespace bp2d
