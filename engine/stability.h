// SPDX-License-Identifier: MIT
// Critical time step of the explicit scheme, 2 / omega_max.
//
// Beams: omega_max^2 is bounded by the largest Gershgorin row sum of the mass-normalised lattice
// stiffness M^-1/2 K M^-1/2 (axial, shear and rotational terms of every beam, each particle's
// own mass and inertia). This is an upper bound, so the step it gives is safe.
// Contacts: the pair mode of the stiffest contact on the lightest particle,
// omega^2 = (2 kn + 4 kt) / m, with the dashpot's reduction of the central-difference limit,
// 2 (sqrt(1 + zeta^2) - zeta) / omega.
#pragma once

#include <string>

#include "engine/contact_law.h"
#include "engine/model.h"

namespace bp2d {

struct StabilityEstimate {
  double dt_crit = 0;        // min of the two [s]
  double dt_beams = 0;       // [s]
  double dt_contacts = 0;    // [s]
  int limiting_particle = -1;
  std::string limiting_mode; // "translation (axial/shear)", "rotation (bending)", "contact"
};

StabilityEstimate estimate_critical_step(const Model& m, const ContactLaw& contact);

}  // namespace bp2d
