// SPDX-License-Identifier: MIT
// Contact stage on Box2D 2.4.1: the only file that includes Box2D.
//
// Box2D finds the contacts (broadphase, narrowphase, and a contact filter that keeps bonded
// pairs apart); bp2d computes the contact forces from its own double-precision state with the
// compliant law of contact_law.h. Box2D never integrates: its world is stepped with dt = 0,
// which updates pairs and manifolds only. README "Box2D coupling" says why.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/case.h"
#include "engine/checkpoint.h"
#include "engine/contact_law.h"
#include "engine/failure.h"
#include "engine/model.h"
#include "engine/state.h"

namespace bp2d {

struct ContactSetup {
  ContactLaw particle;          // particle-particle law
  double platen_mu = 0.2;       // platen Coulomb coefficient [-]
  double restraint_mu = 0.0;    // side wall Coulomb coefficient [-]
  double restraint_stiffness = 1.0;  // side wall stiffness, fraction of the particle law's [-]
  double skin = 0.05;           // detection margin, fraction of the radius [-]
  bool platens = true;          // top (moving) and bottom (fixed) platens
  bool lateral_restraint = false;
  bool lazy_bodies = true;      // only particles that can touch something are Box2D bodies
  // The audit, which does not trust Box2D: every step each particle against each wall, every
  // audit_every steps every pair that can touch, in double. An overlap above audit_tolerance (a
  // fraction of the smaller radius) that Box2D did not report touching is a missed contact.
  double audit_tolerance = 1e-3;
  int audit_every = 100;        // steps between pair audits; 0: no audit at all (walls included)
  // tests only: 1 drops every wall pair Box2D reports, 2 every particle pair (a broken pair finder)
  int test_drop_pairs = 0;
  // tests only: shift Box2D's frame by this much [m] (as when it was given world coordinates),
  // to show that the audit catches what float32 then misses
  double test_b2_shift_x = 0, test_b2_shift_y = 0;
};

ContactSetup contact_setup(const CaseSpec& c);

struct ContactStats {
  int bodies = 0;               // live Box2D bodies (particles)
  int candidate_pairs = 0;      // Box2D contacts touching with the skin, last step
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
  // the energy budget's (engine/energy.h), last step: the springs' stored energy, what Coulomb
  // slip and the dashpots dissipated in it, and what the contacts that began in it started
  // with (a broken beam's pair, compressed, touches at once) [J]
  double elastic_energy = 0, friction_dissipated = 0, dashpot_dissipated = 0, onset_energy = 0;
};

class ContactWorld {
 public:
  ContactWorld(const Model& m, const State& s, const ContactSetup& setup);
  ~ContactWorld();
  ContactWorld(const ContactWorld&) = delete;
  ContactWorld& operator=(const ContactWorld&) = delete;

  // Broken beams make their particles and those particles' neighbours contact-capable, and the
  // pair itself collide from now on.
  void on_beams_broken(const State& s, const std::vector<BreakEvent>& events);
  // Syncs Box2D to the double state, updates contacts, adds contact forces into s.f*, s.tau and
  // sets s.load (top platen) and s.load_bottom.
  void accumulate_contact_forces(State& s, double dt);
  // Audits this step's pairs against a brute-force search in double (cell grid over every
  // particle, or only the broken beams' pairs while no other pair can have closed its rest gap)
  // and records a missed contact in stats(). Called by accumulate_contact_forces every
  // audit_every steps; needs this step's pairs.
  void audit_pairs(const State& s);
  const ContactStats& stats() const { return stats_; }
  double units_per_metre() const;

  // Checkpoints: what this stage carries from step to step: which particles are Box2D bodies and
  // the poses Box2D last saw them at, the platen's, every tangential spring (with the step it
  // was last stretched), the audit's wall lists. Box2D's own pair set is not saved: restore()
  // builds a new world with the same bodies at the same float poses, and the pairs Box2D then
  // reports touching are the same: a touching pair's fattened boxes overlap, so the new world
  // finds it too, and bp2d sorts the pairs before it uses them (checkpoint_test checks it).
  void save(ByteWriter& w) const;
  void restore(ByteReader& r, const State& s);

 private:
  void audit_walls(const State& s, bool all);
  void note_miss(double fraction, int a, int b, const char* wall);
  void make_walls();

  struct Impl;
  std::unique_ptr<Impl> impl_;
  ContactStats stats_;
};

}  // namespace bp2d
