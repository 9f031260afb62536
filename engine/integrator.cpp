// SPDX-License-Identifier: MIT
#include "engine/integrator.h"

#include <cmath>

namespace bp2d {
namespace {

inline double sign(double v) { return (v > 0) - (v < 0); }

}  // namespace

void apply_damping(const Model& m, State& s, DampingKind kind, double damping, double dt) {
  apply_damping(m, s, kind, damping, dt, 0, m.np());
}

void integrate(const Model& m, State& s, double dt) { integrate(m, s, dt, 0, m.np()); }

void apply_damping(const Model& m, State& s, DampingKind kind, double damping, double dt, int first, int last) {
  if (kind == DampingKind::local) {
    const double h = 0.5 * dt;
    for (int p = first; p < last; ++p) {
      const double im = 1.0 / m.p_mass[p], ii = 1.0 / m.p_inertia[p];
      s.fx[p] -= damping * std::abs(s.fx[p]) * sign(s.vx[p] + h * s.fx[p] * im);
      s.fy[p] -= damping * std::abs(s.fy[p]) * sign(s.vy[p] + h * s.fy[p] * im);
      s.tau[p] -= damping * std::abs(s.tau[p]) * sign(s.omega[p] + h * s.tau[p] * ii);
    }
  } else if (kind == DampingKind::viscous) {
    for (int p = first; p < last; ++p) {
      s.fx[p] -= damping * m.p_mass[p] * s.vx[p];
      s.fy[p] -= damping * m.p_mass[p] * s.vy[p];
      s.tau[p] -= damping * m.p_inertia[p] * s.omega[p];
    }
  }
}

void integrate(const Model& m, State& s, double dt, int first, int last) {
  for (int p = first; p < last; ++p) {
    const uint8_t fixed = m.p_fixed[p];
    if (!(fixed & kFixX)) s.vx[p] += dt * s.fx[p] / m.p_mass[p];
    if (!(fixed & kFixY)) s.vy[p] += dt * s.fy[p] / m.p_mass[p];
    if (!(fixed & kFixTheta)) s.omega[p] += dt * s.tau[p] / m.p_inertia[p];
    s.ux[p] += dt * s.vx[p];
    s.uy[p] += dt * s.vy[p];
    s.theta[p] += dt * s.omega[p];
  }
}

}  // namespace bp2d
