// SPDX-License-Identifier: MIT
// One time step of the beam-particle model, as a list of stages (cf. mj_step, b2World_Step).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "engine/step/beams.h"
#include "engine/setup/case.h"
#include "engine/step/contact.h"
#include "engine/step/energy.h"
#include "engine/step/failure.h"
#include "engine/step/group_loads.h"
#include "engine/step/integrator.h"
#include "engine/core/model.h"
#include "engine/step/stability.h"
#include "engine/core/state.h"

namespace bp2d {

struct SimulationOptions {
  bool platens = true;       // false: a free specimen (tests)
  bool lazy_bodies = true;   // false: every particle a Box2D body from the start
  bool force_dt = false;     // accept a step over the stability limit
  int audit_every = ContactSetup{}.audit_every;  // steps between the contact audit's pair searches; 0: no audit
  int threaded_min_pairs = ContactSetup{}.threaded_min_pairs;  // ContactSetup::threaded_min_pairs
  int threaded_min_bodies = ContactSetup{}.threaded_min_bodies;  // ContactSetup::threaded_min_bodies
  // particles per block of the contact and integration stages' energy sums (engine/step/integrator.h,
  // ContactSetup::tally_block); tests make it small so that small specimens split between
  // threads (other values, other last bits)
  int particle_block = kIntegrationBlock;
  ContactFaults contact_faults;  // tests only: defects planted in the pair finder (engine/step/contact_faults.h)
};

// Accumulated wall time per stage [s].
struct StageTimes {
  double beams = 0, failure = 0, contact = 0, integration = 0;
};

class Simulation {
 public:
  // Throws CaseError if the step is over the stability limit (unless options.force_dt).
  Simulation(Model model, const CaseSpec& spec, const SimulationOptions& options = {});
  ~Simulation();

  void step() { step_forces(), step_motion(); }
  // A step in its two halves, for a caller that looks at the forces before the motion (a run's
  // pending peak row, engine/run/dynamic_run.cpp): step_forces runs the beam, failure and contact
  // stages on the positions of the last step (the load is then this step's), step_motion the
  // damping, the update and the platens.
  void step_forces();
  void step_motion();
  // Stops the top platen where it is (tests, relaxation studies).
  void hold_platen() { spec_.loading.velocity = 0; }
  // The top platen's speed for the steps to come, in the loading sense (bp2d's Python module,
  // between steps) [m/s]; loading.ramp_time still scales it at the start.
  void set_platen_speed(double v) { spec_.loading.velocity = v; }
  // loading.groups' load on the group `name` for the steps to come (bp2d's Python module changes
  // its values between steps; which components are prescribed is the model's, Model::p_fixed);
  // nullptr when the case loads no such group. Its index among the loads: group_values()'s.
  GroupLoadSpec* group_load(const std::string& name, int* index = nullptr) {
    for (size_t k = 0; k < spec_.loading.groups.size(); ++k)
      if (spec_.loading.groups[k].group == name) {
        if (index) *index = static_cast<int>(k);
        return &spec_.loading.groups[k];
      }
    return nullptr;
  }

  const Model& model() const { return model_; }
  const CaseSpec& spec() const { return spec_; }
  State& state() { return state_; }
  const State& state() const { return state_; }
  double dt() const { return dt_; }
  const StabilityEstimate& stability() const { return stability_; }
  const StepLimit& step_limit() const { return limit_; }  // what dt is held to
  const std::vector<BreakEvent>& breaks() const { return broken_; }  // of the last step
  const std::vector<double>& break_energies() const { return break_energy_; }  // released by each of them [J]
  const ContactStats& contact_stats() const { return contacts_->stats(); }
  // loading.groups: per loaded group fx, fy [N], ux, uy [m] of the last force pass (empty without)
  const std::vector<double>& group_values() const { static const std::vector<double> none; return groups_ ? groups_->values() : none; }
  const StageTimes& times() const { return times_; }
  // The integration stage's look at the particles it moved, per block of particle_block()
  // particles (engine/step/integrator.h): what check_health reads instead of another pass over them.
  const std::vector<MotionScan>& motion_scan() const { return block_scan_; }
  int particle_block() const { return particle_block_; }
  // the speed over which the scan flags a particle (HealthLimits::max_speed) [m/s]
  void watch_speed(double max_speed) { max_speed2_ = max_speed * max_speed; }
  ThreadTeam* team() { return team_.get(); }  // solver.threads > 1; tools/bench profiles it
  double units_per_metre() const { return contacts_->units_per_metre(); }
  // the energy budget so far (engine/step/energy.h), at the state after the last step
  EnergyRow energy() const { return energy_.row(model_, state_, contacts_->stats().elastic_energy, dt_); }
  // energy() after some step, taken later: the budget's sums then (energy_mark() after the step),
  // and between the next step_forces() and step_motion() energy_before_forces(mark), which is
  // energy() of that step to the bit: the positions and velocities are still that step's, and
  // the beams this force pass broke are counted as intact.
  struct EnergyMark {
    EnergyBudget budget;
    double contact_elastic = 0;
  };
  EnergyMark energy_mark() const { return {energy_, contacts_->stats().elastic_energy}; }
  EnergyRow energy_before_forces(const EnergyMark& mark) const {
    return mark.budget.row(model_, state_, mark.contact_elastic, dt_, broken_);
  }
  // checkpoints (engine/run/checkpoint.h): the state, the contact stage's (ContactWorld::save), the
  // stage times; restore throws CheckpointError on a payload that does not fit this model
  void save(ByteWriter& w) const;
  void restore(ByteReader& r);

 private:
  Model model_;
  CaseSpec spec_;
  State state_;
  double dt_ = 0;
  double servo_speed_ = 0;
  double servo_stiffness_ = 0;  // biaxial: a wall contact's stiffness within a step, spring + dashpot / dt [N/m]  // biaxial: the side walls' speed cap, from the case's platen speed (held or not) [m/s]
  StabilityEstimate stability_;
  StepLimit limit_;
  std::unique_ptr<ContactWorld> contacts_;
  std::unique_ptr<GroupLoads> groups_;  // loading.groups (engine/step/group_loads.h)
  std::vector<double> plate_moments_;    // bending's support plates: the lattice's moment on each, this step [N m]
  std::vector<BreakEvent> broken_;
  std::vector<double> break_energy_;
  EnergyBudget energy_;
  StageTimes times_;
  std::unique_ptr<ThreadTeam> team_;  // solver.threads > 1: the beam, contact and integration stages' threads
  BeamPass beam_pass_;                // the threaded beam stage's scratch
  int particle_block_ = kIntegrationBlock;
  std::vector<double> block_damping_; // the integration stage's damping power, per block of particles
  std::vector<MotionScan> block_scan_;  // and its look at them
  double max_speed2_ = INFINITY;
};

}  // namespace bp2d
