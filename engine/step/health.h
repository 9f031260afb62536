// SPDX-License-Identifier: MIT
// Blow-up detection, every step (cf. mj_checkPos / mj_checkVel): a non-finite state, a particle
// faster than the lattice's wave speed, a contact Box2D missed (the contact stage's audit, which
// searches in double without Box2D: ContactStats::missed), contacts overlapping by more than a
// bound, or kinetic energy above what the platens have put in; and at each curve row an energy
// budget that does not close. The run stops at that step and says why.
#pragma once

#include <string>

#include "engine/step/contact.h"
#include "engine/step/energy.h"
#include "engine/step/integrator.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

struct HealthLimits {
  double max_speed = 0;              // [m/s]; nothing in the solid outruns its elastic waves
  double max_overlap = 0.5;          // contact overlap, fraction of the smaller radius [-]
  double energy_factor = 2.0;        // kinetic energy may not exceed this x (work in + floor) [-]
  double energy_floor = 0;           // kinetic energy of the specimen moving at the platen speed [J]
  // |energy residual| may not exceed this x (work + floor): the shipped cases stay under 0.03
  // (their first rows, where the work is tiny, included) and under 0.01 at the end [-]
  double energy_balance = 0.1;
};

// Limits for a model: wave speed sqrt(E_lattice / rho) from the stiffest beam, energy floor
// from the loading velocity.
HealthLimits health_limits(const Model& m, double loading_velocity);

// Empty if healthy, else one line naming the cause, the step and the particle. `scan`: the
// integration stage's look at the particles, per block of `block` (Simulation::motion_scan,
// watching limits.max_speed); only its suspect blocks and the grips, which move after it, are
// looked at again one by one. The kinetic energy is the scan's (the grips' before they moved).
std::string check_health(const Model& m, const State& s, const std::vector<MotionScan>& scan, int block,
                         const ContactStats& contacts, const HealthLimits& limits, double work_in);

// At each curve row: the energy budget must close. An explicit-scheme instability that does not
// make kinetic energy (the contact dashpots of a confined crushed packing over its step limit
// book ever more "dissipation" while the particles barely move) shows here and nowhere else.
// dt_limit: the limit the run is held to, dt_granular the all-contacts bound, both named in the fix.
std::string check_energy_balance(const EnergyRow& e, const HealthLimits& limits, int64_t step, double dt,
                                 double dt_limit, double dt_granular);

}  // namespace bp2d
