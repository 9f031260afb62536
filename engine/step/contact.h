// SPDX-License-Identifier: MIT
// Contact stage: every listed pair's force (Eq. 8-9) into the particles, the walls' loads, the
// energy sums. Its parts, one file each: Box2D's AABB tree as the broadphase (broad_phase.h, the
// only file that includes Box2D), the Verlet neighbour list it is built from (neighbour_list.h),
// the walls (walls.h), the pure pair kernel (contact_pair.h), the audit that does not trust Box2D
// (contact_audit.h). Each step the listed pairs are evaluated in double on bp2d's own state;
// there is no b2World. docs/model.md "Box2D coupling" says why and when the list is rebuilt.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/setup/case.h"
#include "engine/run/checkpoint.h"
#include "engine/step/contact_faults.h"
#include "engine/step/contact_pair.h"
#include "engine/step/failure.h"
#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/core/thread_team.h"

namespace bp2d {

struct ContactSetup {
  ContactLaw particle;          // particle-particle law
  double platen_mu = 0.2;       // platen Coulomb coefficient [-]
  double restraint_mu = 0.0;    // side wall Coulomb coefficient [-]
  double restraint_stiffness = 1.0;  // side wall stiffness, fraction of the particle law's [-]
  double skin = 0.5;            // the neighbour list's margin, fraction of the radius [-]
  bool platens = true;          // top (moving) and bottom (fixed) platens
  bool lateral_restraint = false;
  bool side_walls_move = false; // biaxial: the side walls follow State::side_advance (their servo)
  bool lazy_bodies = true;      // only particles that can touch something are Box2D bodies
  // a shorter list is evaluated on one thread (the threads' start would cost more than they save)
  int threaded_min_pairs = 256;
  // and a list of fewer bodies is built on one thread
  int threaded_min_bodies = 4096;
  // particles per block of the force pass's energy sums, by the pair's lower particle (as the
  // integration stage's damping sums, engine/step/integrator.h): other values, other last bits
  int tally_block = 1024;
  // The audit, which does not trust Box2D: every step each particle against each wall, every
  // audit_every steps every pair that can touch, in double. An overlap above audit_tolerance (a
  // fraction of the smaller radius) that Box2D did not report touching is a missed contact.
  double audit_tolerance = 1e-3;
  int audit_every = 100;        // steps between pair audits; 0: no audit at all (walls included)
};

ContactSetup contact_setup(const CaseSpec& c);

struct ContactStats {
  int bodies = 0;               // live Box2D bodies (particles)
  int candidate_pairs = 0;      // pairs in the neighbour list (skin circles overlapping), last step
  int64_t list_builds = 0;      // neighbour list builds so far
  int active_contacts = 0;      // with a positive overlap in double, last step
  double max_overlap = 0;       // largest overlap, fraction of the smaller radius, last step
  int max_overlap_a = -1, max_overlap_b = -1;  // its pair (-1: a wall)
  // the audit (ContactSetup::audit_*): the largest missed contact of the last step, if any
  bool missed = false;
  int missed_a = -1, missed_b = -1;  // particles; missed_b = -1: the wall missed_wall
  const char* missed_wall = "";      // "top platen", "bottom platen", "left wall", "right wall"
  double missed_overlap = 0;         // fraction of the smaller radius
  int64_t pair_audits = 0;           // pair audits so far
  int64_t full_audits = 0;           // of them over the whole cell grid (the rest: broken pairs only)
  double audit_s = 0;                // wall time of the audit, within the contact stage [s]
  // the energy budget's (engine/step/energy.h), last step: the springs' stored energy, what Coulomb
  // slip and the dashpots dissipated in it, and what the contacts that began in it started
  // with (a broken beam's pair, compressed, touches at once) [J]
  double elastic_energy = 0, friction_dissipated = 0, dashpot_dissipated = 0, onset_energy = 0;
};

class ContactWorld {
 public:
  // faults: tests only (contact_faults.h), none in a run
  ContactWorld(const Model& m, const State& s, const ContactSetup& setup, const ContactFaults& faults = {});
  ~ContactWorld();
  ContactWorld(const ContactWorld&) = delete;
  ContactWorld& operator=(const ContactWorld&) = delete;

  // Broken beams make their particles and those particles' neighbours contact-capable, and the
  // pair itself collide from now on.
  void on_beams_broken(const State& s, const std::vector<BreakEvent>& events);
  // Rebuilds the neighbour list if a particle or the platen moved too far since its build, adds
  // contact forces into s.f*, s.tau and sets s.load (top platen) and s.load_bottom. With a team
  // (solver.threads > 1) the force pass runs on its threads, the same bytes.
  void accumulate_contact_forces(State& s, double dt, ThreadTeam* team = nullptr);
  const ContactStats& stats() const { return stats_; }
  double units_per_metre() const;

  // Checkpoints: what this stage carries from step to step: which particles are contact-capable,
  // the tangential springs of the pairs that touched at the last step, the audit's wall lists.
  // The neighbour list is not saved: restore() builds it anew at the next step, and which pairs it
  // holds beyond the overlapping ones changes no number (checkpoint_test checks the resume).
  void save(ByteWriter& w) const;
  void restore(ByteReader& r, const State& s);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ContactStats stats_;
};

}  // namespace bp2d
