// SPDX-License-Identifier: MIT
// Blow-up detection, every step (cf. mj_checkPos / mj_checkVel): a non-finite state, a particle
// faster than the lattice's wave speed, a contact Box2D missed (the contact stage's audit, which
// searches in double without Box2D: ContactStats::missed), contacts overlapping by more than a
// bound, or kinetic energy above what the platens have put in. The run stops at that step and
// says why.
#pragma once

#include <string>

#include "engine/contact_b2.h"
#include "engine/model.h"
#include "engine/state.h"

namespace bp2d {

struct HealthLimits {
  double max_speed = 0;              // [m/s]; nothing in the solid outruns its elastic waves
  double max_overlap = 0.5;          // contact overlap, fraction of the smaller radius [-]
  double energy_factor = 2.0;        // kinetic energy may not exceed this x (work in + floor) [-]
  double energy_floor = 0;           // kinetic energy of the specimen moving at the platen speed [J]
};

// Limits for a model: wave speed sqrt(E_lattice / rho) from the stiffest beam, energy floor
// from the loading velocity.
HealthLimits health_limits(const Model& m, double loading_velocity);

// Empty if healthy, else one line naming the cause, the step and the particle.
std::string check_health(const Model& m, const State& s, const ContactStats& contacts, const HealthLimits& limits,
                         double work_in);

}  // namespace bp2d
