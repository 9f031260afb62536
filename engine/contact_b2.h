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
  const ContactStats& stats() const { return stats_; }
  double units_per_metre() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  ContactStats stats_;
};

}  // namespace bp2d
