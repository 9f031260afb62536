// SPDX-License-Identifier: MIT
// Timoshenko beam between two rigid discs: Eq. 1-6 of the paper (after Long et al. 1979),
// written co-rotationally so that it holds for any orientation and any rigid motion.
//
// In the frame of the current chord, the axial stretch is L - l and the end rotations are taken
// relative to the chord's rotation psi, so a rigid translation or rotation of the pair gives no
// force. Linearised about rest this is exactly Eq. 3-6 (beta plays the role of Timoshenko's
// shear parameter 12EI/(kGAl^2) with k = 5/6). The shear force is Q = (M_ij + M_ji) / L, which is
// Eq. 4 at L = l and keeps the element conservative and in exact moment balance when stretched.
#pragma once

#include <cmath>
#include <numbers>

namespace bp2d {

struct BeamConstants {
  double alpha;      // EA/l [N/m]
  double s;          // EI/l [N m]
  double beta;       // 14.4 EI / (G A l^2) [-]
  double l;          // rest length [m]
  double dx0, dy0;   // rest vector x_j - x_i [m]
};

struct BeamForces {
  double fx, fy;       // force on particle i [N]; particle j gets the opposite
  double tau_i, tau_j; // torques on particles i and j [N m]
  double N;            // axial force, tension positive (Eq. 3) [N]
  double Q;            // shear force (Eq. 4) [N]
  double M_i, M_j;     // end moments (Eq. 5, 6) [N m]
};

inline double wrap_angle(double a) {
  constexpr double pi = std::numbers::pi, two_pi = 2 * std::numbers::pi;
  if (a > pi || a < -pi) a -= two_pi * std::floor((a + pi) / two_pi);
  return a;
}

// du = u_j - u_i (relative displacement from rest), theta_* rotations from rest.
inline BeamForces beam_forces(const BeamConstants& b, double dux, double duy, double theta_i,
                              double theta_j) {
  const double dx = b.dx0 + dux, dy = b.dy0 + duy;
  const double L = std::sqrt(dx * dx + dy * dy);
  // L - l without cancellation: (L^2 - l^2) / (L + l)
  const double stretch = (2.0 * (b.dx0 * dux + b.dy0 * duy) + dux * dux + duy * duy) / (L + b.l);
  const double psi = std::atan2(b.dx0 * dy - b.dy0 * dx, b.dx0 * dx + b.dy0 * dy);  // chord rotation
  const double ti = wrap_angle(theta_i - psi), tj = wrap_angle(theta_j - psi);
  const double c = b.s / (1.0 + b.beta);
  BeamForces f;
  f.N = b.alpha * stretch;                                   // Eq. 3
  f.M_i = c * ((4.0 + b.beta) * ti + (2.0 - b.beta) * tj);   // Eq. 5
  f.M_j = c * ((2.0 - b.beta) * ti + (4.0 + b.beta) * tj);   // Eq. 6
  f.Q = (f.M_i + f.M_j) / L;                                 // Eq. 4
  const double ex = dx / L, ey = dy / L;
  // on i: N along the chord towards j, -Q along the chord normal (-ey, ex)
  f.fx = f.N * ex + f.Q * ey;
  f.fy = f.N * ey - f.Q * ex;
  f.tau_i = -f.M_i;
  f.tau_j = -f.M_j;
  return f;
}

// Elastic energy stored in the beam [J] (its derivative is the force above).
inline double beam_energy(const BeamConstants& b, double dux, double duy, double theta_i, double theta_j) {
  const double dx = b.dx0 + dux, dy = b.dy0 + duy;
  const double L = std::sqrt(dx * dx + dy * dy);
  const double stretch = (2.0 * (b.dx0 * dux + b.dy0 * duy) + dux * dux + duy * duy) / (L + b.l);
  const double psi = std::atan2(b.dx0 * dy - b.dy0 * dx, b.dx0 * dx + b.dy0 * dy);
  const double ti = wrap_angle(theta_i - psi), tj = wrap_angle(theta_j - psi);
  const double c = b.s / (1.0 + b.beta);
  return 0.5 * b.alpha * stretch * stretch +
         0.5 * c * ((4.0 + b.beta) * (ti * ti + tj * tj) + 2.0 * (2.0 - b.beta) * ti * tj);
}

}  // namespace bp2d
