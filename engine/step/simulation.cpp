// SPDX-License-Identifier: MIT
#include "engine/step/simulation.h"

#include <algorithm>
#include <chrono>

#include "engine/step/beams.h"
#include "engine/core/float_mode.h"
#include "engine/step/integrator.h"
#include "engine/setup/lab_tests.h"
#include "engine/step/loading.h"

namespace bp2d {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

}  // namespace

Simulation::Simulation(Model model, const CaseSpec& spec, const SimulationOptions& options)
    : model_(std::move(model)), spec_(spec) {
  state_.reset(model_);
  ContactSetup setup = contact_setup(spec_);
  // tension: the end rows are glued to the platens, which touch nothing; bending: no platens
  setup.platens = options.platens && spec_.loading.test != TestType::tension && spec_.loading.test != TestType::bending &&
                  spec_.loading.test != TestType::groups;
  setup.lazy_bodies = options.lazy_bodies;
  setup.audit_every = options.audit_every;
  setup.threaded_min_pairs = options.threaded_min_pairs;
  setup.threaded_min_bodies = options.threaded_min_bodies;
  particle_block_ = std::max(1, options.particle_block);
  setup.tally_block = particle_block_;
  stability_ = estimate_critical_step(model_, setup.particle);
  // side walls hold a crushed packing together: where beams can break, the all-contacts limit
  // applies too
  limit_ = enforced_step_limit(stability_, spec_.loading.lateral_restraint && spec_.failure.enabled);
  dt_ = choose_time_step(spec_.solver.dt, spec_.solver.dt_fraction, limit_, options.force_dt);
  contacts_ = std::make_unique<ContactWorld>(model_, state_, setup, options.contact_faults);
  servo_speed_ = kServoSpeedCap * spec_.loading.velocity;
  {
    // a wall contact's response to a wall move within one step: its spring and its dashpot
    // (c / dt; with the default critical dashpot ten times the spring), of the heaviest particle
    ContactLaw wall = setup.particle;
    wall.kn *= spec_.loading.restraint_stiffness;
    double heaviest = 0;
    for (double mass : model_.p_mass) heaviest = std::max(heaviest, mass);
    servo_stiffness_ = wall.kn + contact_damping(wall, heaviest) / dt_;
  }
  if (spec_.solver.lock_rotation)
    for (uint8_t& f : model_.p_fixed) f |= kFixTheta;
  if (!spec_.loading.groups.empty()) groups_ = std::make_unique<GroupLoads>(model_, spec_);
  if (spec_.solver.threads > 1) team_ = std::make_unique<ThreadTeam>(spec_.solver.threads);
}

Simulation::~Simulation() = default;

void Simulation::save(ByteWriter& w) const {
  save_state(w, state_);
  contacts_->save(w);
  for (double t : {times_.beams, times_.failure, times_.contact, times_.integration}) w.put(t);
  energy_.save(w);
  if (spec_.loading.test == TestType::biaxial)  // the servo's walls (other tests write as they always have)
    for (int k = 0; k < 2; ++k) w.put(state_.side_advance[k]), w.put(state_.side_velocity[k]), w.put(state_.side_load[k]),
        w.put(state_.side_contacts[k]);
  if (groups_) w.put_vector(groups_->values()), w.put_vector(groups_->travel());
}

void Simulation::restore(ByteReader& r) {
  load_state(r, model_, state_);
  contacts_->restore(r, state_);
  for (double* t : {&times_.beams, &times_.failure, &times_.contact, &times_.integration}) *t = r.get<double>();
  energy_.restore(r);
  if (spec_.loading.test == TestType::biaxial)
    for (int k = 0; k < 2; ++k) {
      state_.side_advance[k] = r.get<double>();
      state_.side_velocity[k] = r.get<double>();
      state_.side_load[k] = r.get<double>();
      state_.side_contacts[k] = r.get<int>();
    }
  if (groups_) {
    groups_->values() = r.get_vector<double>(static_cast<int64_t>(groups_->values().size()));
    groups_->travel() = r.get_vector<double>(static_cast<int64_t>(groups_->travel().size()));
  }
}

void Simulation::step_forces() {
  const FlushSubnormals flush;  // engine/core/float_mode.h
  const Model& m = model_;
  State& s = state_;
  const auto t0 = Clock::now();
  // what Eq. 7 sees, kept for the ParaView files' failure_ratio only (three arrays copied a step:
  // a run without output.vtk does not pay for them)
  if (spec_.failure.enabled && spec_.output.vtk) s.check_ux = s.ux, s.check_uy = s.uy, s.check_theta = s.theta;
  if (groups_) groups_->apply_forces(s);                        // loading.groups' forces, at this time
  if (team_) {
    accumulate_beam_forces_threaded(m, s, spec_.failure, broken_, beam_pass_, *team_, spec_.solver.tier);  // the same sums
  } else {
    s.fx = s.ext_fx;
    s.fy = s.ext_fy;
    s.tau = s.ext_tau;
    accumulate_beam_forces(m, s, spec_.failure, broken_, spec_.solver.tier);  // Eq. 3-6, Eq. 7 check
  }
  break_energy_.clear();
  const auto t1 = Clock::now();
  if (!broken_.empty()) {
    energy_.on_breaks(m, s, broken_, dt_, break_energy_);                           // their stored energy is released
    process_broken(m, s, broken_);                              // remove failed beams
    contacts_->on_beams_broken(s, broken_);                     // freed pairs may now touch
  }
  const auto t2 = Clock::now();
  contacts_->accumulate_contact_forces(s, dt_, team_.get());   // Eq. 8-9 on the neighbour list
  energy_.on_contacts(contacts_->stats());                      // friction and dashpots
  measure_grip_loads(m, s);                                     // tension: the load the grips carry
  if (!m.support_plates.empty()) support_plate_moments(m, s, plate_moments_);
  if (groups_) groups_->measure(s);                             // loading.groups: their reactions
  s.load_displacement = s.platen_displacement;                  // the load belongs to this position
  const auto t3 = Clock::now();
  times_.beams += seconds(t0, t1);
  times_.failure += seconds(t1, t2);
  times_.contact += seconds(t2, t3);
}

void Simulation::step_motion() {
  const FlushSubnormals flush;
  const Model& m = model_;
  State& s = state_;
  const auto t3 = Clock::now();
  // damping and the update, per particle in fixed blocks; the blocks' damping powers are summed
  // in block order, so any number of threads books the same energy
  const int np = m.np(), block = particle_block_, blocks = (np + block - 1) / block;
  block_damping_.resize(blocks);
  block_scan_.resize(blocks);
  const DampingKind kind = spec_.solver.damping_kind;
  const double damping = spec_.solver.damping;
  auto run_blocks = [&](int first, int last) {
    for (int k = first; k < last; ++k)
      block_damping_[k] = damp_and_integrate(m, s, kind, damping, dt_, k * block, std::min(np, (k + 1) * block),
                                             &block_scan_[k], max_speed2_, spec_.solver.tier);
  };
  if (team_) {
    team_->run([&](int t, int T) {
      int first, last;
      ThreadTeam::range(blocks, t, T, first, last);
      run_blocks(first, last);
    });
  } else {
    run_blocks(0, blocks);
  }
  double power = 0;
  for (double d : block_damping_) power += d;
  energy_.on_damping(power, dt_);                               // what the damping took
  const double platen_before = s.platen_displacement;
  advance_platen(spec_.loading, s, dt_);                        // displacement control
  if (groups_) groups_->move(s, dt_, energy_);                  // loading.groups: the prescribed motion, its work
  else energy_.on_platen(s.load, s.platen_displacement - platen_before);
  move_grips(m, s);                                             // tension: the top row with its platen
  if (!m.support_plates.empty())                                // bending on bearing plates
    energy_.on_damping(rock_support_plates(m, s, dt_, plate_moments_, kind, damping), dt_);
  if (spec_.loading.test == TestType::biaxial) {                // the side walls' servo, and their work
    const double before[2] = {s.side_advance[0], s.side_advance[1]};
    servo_side_walls(m, spec_.loading, servo_stiffness_, servo_speed_ * dt_, dt_, s);
    for (int k = 0; k < 2; ++k) energy_.on_platen(s.side_load[k], s.side_advance[k] - before[k]);
  }
  ++s.step;
  s.time += dt_;
  times_.integration += seconds(t3, Clock::now());
}

}  // namespace bp2d
