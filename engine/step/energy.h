// SPDX-License-Identifier: MIT
// The energy budget of a dynamic run (energy.csv, summary.json's energy_residual): where the
// work of the platens (and grips) went. Booked step by step:
//  - work: the load on the moving platen (or the top grip) times its travel over the step;
//  - damping: the local (or viscous) damping force times the particle's mid-step velocity, the
//    velocity that moves it (v at the half steps averaged), so that with the kinetic energy at
//    the half step it closes exactly;
//  - friction and dashpots: from the contact stage (ContactStats), per contact the slip
//    times the Coulomb force and the dashpot force times the normal approach;
//  - damage (failure.law "cohesive" only, its own column): what the beams' damage dissipated,
//    per beam the loading's damageable energy times each step's damage growth (cohesive_update);
//    the damaged beams' elastic energy is then their damaged one (damaged_beam_energy);
//  - released: a broken beam's stored energy at the step it broke; of it, into_contacts: the
//    energy a contact holds at its first touch (a broken beam's pair, compressed, touches at
//    once, with the overlap the beam had; a contact closing from a gap starts near zero).
// State functions at each row: the beams' elastic energy, the contacts' (normal and tangential
// springs), the kinetic energy of the free particles (translation and rotation; the grips'
// prescribed motion belongs to the platen). The residual is the work less all the rest.
#pragma once

#include <vector>

#include "engine/setup/case.h"
#include "engine/run/checkpoint.h"
#include "engine/step/failure.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

struct ContactStats;

struct EnergyRow {
  bool valid = false;  // the static solver books none
  double work = 0, beam_elastic = 0, contact_elastic = 0, kinetic = 0;
  double damping = 0, friction = 0, dashpot = 0, released = 0;
  double into_contacts = 0;  // of `released`, what went straight into contacts (their energy at first touch)
  bool has_damage = false;   // failure.law "cohesive": `damage` is booked (energy.csv's damage_J column)
  double damage = 0;         // dissipated by the beams' damage so far [J]
  double residual() const {
    const double dissipated = has_damage ? damage : 0.0;  // Eq. 7's runs: the sum as it always was
    return work - (beam_elastic + contact_elastic + kinetic + damping + friction + dashpot + released - into_contacts) -
           dissipated;
  }
};

class EnergyBudget {
 public:
  // The damping's work this step: its power at the mid-step velocities, summed over the
  // particles by the integration stage (engine/step/integrator.h), times dt.
  void on_damping(double power, double dt) { damping_ += power * dt; }
  // books the breaks' release; `energies` gets each one's (for the acoustic emission)
  void on_breaks(const Model& m, const State& s, const std::vector<BreakEvent>& events, double dt,
                 std::vector<double>& energies);
  void on_contacts(const ContactStats& c);
  // the moving platen's (or top grip's) load over its travel this step
  void on_platen(double load, double travel) { work_ += load * travel; }
  // The budget now; contact_elastic from the last contact pass. The beams' energy is taken
  // half a step back (see energy.cpp), with the kinetic energy at the half step.
  // `also_intact`: beams broken since the state's step, counted as the intact beams they were
  // then (Simulation::energy_before_forces).
  EnergyRow row(const Model& m, const State& s, double contact_elastic, double dt,
                const std::vector<BreakEvent>& also_intact = {}) const;
  void save(ByteWriter& w) const;
  void restore(ByteReader& r);

 private:
  double work_ = 0, damping_ = 0, friction_ = 0, dashpot_ = 0, released_ = 0, into_contacts_ = 0;
};

}  // namespace bp2d
