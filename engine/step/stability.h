// SPDX-License-Identifier: MIT
// Critical time step of the explicit scheme, 2 / omega_max, bounded from below (safe).
//
// omega_max^2 is bounded by the largest Gershgorin row sum of the mass-normalised stiffness
// M^-1/2 K M^-1/2: every beam's axial, shear and rotational terms with each particle's own mass
// and inertia, plus, for each of a particle's missing neighbours (up to the six of a hexagonal
// packing), one contact spring, since a contact can only take the place of a missing or broken
// beam. The contact dashpot's reduction of the central-difference limit is included. dt_crit is
// enforced; dt_contacts, the same bound for a particle that has lost all six beams to contacts,
// is enforced too where side walls confine the specimen (a crushed packing held together keeps
// all its contacts, and its dashpots go unstable just above this bound: docs/stability.md), and
// reported only elsewhere (an unconfined crushed zone falls apart: measured stable above it).
#pragma once

#include <string>

#include "engine/step/contact_pair.h"
#include "engine/core/model.h"

namespace bp2d {

struct StabilityEstimate {
  double dt_crit = 0;        // the lattice with its boundary contacts: enforced [s]
  double dt_beams = 0;       // the beams alone [s]
  double dt_contacts = 0;    // six contacts, no beam (granular): reported [s]
  int limiting_particle = -1;
  std::string limiting_mode; // "translation (axial/shear)", "rotation (bending)", "contact"
};

StabilityEstimate estimate_critical_step(const Model& m, const ContactLaw& contact);

// The limit a run is held to: dt_crit, and for a confined specimen dt_contacts as well.
struct StepLimit {
  double dt = 0;
  std::string mode;  // what sets it, for the messages
};
StepLimit enforced_step_limit(const StabilityEstimate& e, bool confined);

// solver.dt, or solver.dt_fraction x the limit; over the limit throws CaseError naming the key
// and the fix, unless forced.
double choose_time_step(double solver_dt, double dt_fraction, const StepLimit& limit, bool force);

}  // namespace bp2d
