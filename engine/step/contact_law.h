// SPDX-License-Identifier: MIT
// Compliant frictional contact of Eq. 8-9: a linear normal spring with a dashpot, and an
// incremental tangential spring capped by Coulomb friction. Pure, in double precision.
#pragma once

#include <cmath>

namespace bp2d {

struct ContactLaw {
  double kn;     // normal stiffness [N/m]
  double kt;     // tangential stiffness [N/m]
  double mu;     // Coulomb coefficient [-]
  double zeta;   // normal damping, fraction of critical [-]
};

struct ContactForce {
  double fn;  // on body B along n, >= 0 (push apart) [N]
  double ft;  // on body B along t = (-n_y, n_x) [N]
};

// delta: overlap (> 0 in contact) [m]; vn, vt: velocity of B's contact point relative to A's,
// along n (A -> B) and t [m/s]; m_eff: effective mass [kg]; xi: tangential spring stretch [m],
// carried from step to step by the caller.
inline double contact_damping(const ContactLaw& law, double m_eff) {  // dashpot [N s/m]
  return 2.0 * law.zeta * std::sqrt(law.kn * m_eff);
}

// The same with the dashpot c = contact_damping(law, m_eff) given (a pair's constant, kept by the
// neighbour list): the same numbers to the bit.
inline ContactForce contact_force_damped(const ContactLaw& law, double delta, double vn, double vt,
                                         double c, double dt, double& xi) {
  double fn = law.kn * delta - c * vn;
  if (fn < 0) fn = 0;  // no adhesion: the dashpot may not pull
  xi += vt * dt;
  double ft = -law.kt * xi;
  const double cap = law.mu * fn;
  if (std::abs(ft) > cap) {  // sliding: the spring keeps only what friction allows
    ft = std::copysign(cap, ft);
    xi = law.kt > 0 ? -ft / law.kt : 0.0;
  }
  return {fn, ft};
}

inline ContactForce contact_force(const ContactLaw& law, double delta, double vn, double vt,
                                  double m_eff, double dt, double& xi) {
  return contact_force_damped(law, delta, vn, vt, contact_damping(law, m_eff), dt, xi);
}

// The energy of one contact in one force pass (engine/step/energy.h): its springs' stored energy, and
// what the dashpot and the Coulomb slip dissipated over the step. xi_trial: the tangential
// stretch before the cap (xi as passed in + vt dt); xi: as contact_force left it.
struct ContactEnergy {
  double elastic, friction, dashpot;  // [J]
};
inline ContactEnergy contact_energy(const ContactLaw& law, double delta, double vn, double dt, double xi_trial,
                                    double xi, const ContactForce& f) {
  // the dashpot's part of fn is what is not the spring's (the clamp at no adhesion included)
  const double dashpot = -(f.fn - law.kn * delta) * vn * dt;
  const double friction = -f.ft * (xi_trial - xi);  // zero while sticking
  return {0.5 * law.kn * delta * delta + 0.5 * law.kt * xi * xi, friction, dashpot};
}

}  // namespace bp2d
