// SPDX-License-Identifier: MIT
// The contact stage's walls: the platens (the top one moves with the loading, the bottom one is
// fixed) and the side walls of a lateral restraint (a biaxial test's follow their servo). Each is
// a plane the particles touch on one side (Eq. 8-9 with the wall's friction and stiffness) and a
// box beyond it, a diameter thick, for the broadphase and the images (engine/io/vtk_output.cpp).
#pragma once

#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/step/contact.h"
#include "engine/step/contact_pair.h"

namespace bp2d {

enum Wall { kTop = 0, kBottom = 1, kLeft = 2, kRight = 3, kWalls = 4 };
inline constexpr const char* kWallName[kWalls] = {"top platen", "bottom platen", "left wall", "right wall"};

struct Plane {
  double x0, y0;   // a point of the plane at rest [m]
  double nx, ny;   // unit normal pointing to the particles' side
  bool moves;      // moves: the top platen with the platen, the side walls with their servo
  double mu;
  double stiffness;  // fraction of the particle law's kn, kt
  double lo = 0, hi = 0;  // extent of the wall's face along the plane (x for platens, y for side walls) [m]
};

struct Walls {
  bool present[kWalls] = {};
  Plane plane[kWalls];
  double cx[kWalls] = {}, cy[kWalls] = {}, hx[kWalls] = {}, hy[kWalls] = {};  // boxes at rest [m]

  // how far wall w has advanced along its normal (towards the particles) [m], and how fast [m/s]
  static double advance(int w, const State& s) {
    return w == kTop ? s.platen_displacement : w >= kLeft ? s.side_advance[w - kLeft] : 0.0;
  }
  static double advance_velocity(int w, const State& s) {
    return w == kTop ? s.platen_velocity : w >= kLeft ? s.side_velocity[w - kLeft] : 0.0;
  }
  // signed distance of particle p's centre from the plane of wall w, for the contact force
  double distance(const Model& m, int p, int w, const State& s) const {
    const Plane& pl = plane[w];
    const double a = pl.moves ? advance(w, s) : 0.0;
    return (m.p_x0[p] - pl.x0 - pl.nx * a) * pl.nx + (m.p_y0[p] - pl.y0 - pl.ny * a) * pl.ny + s.ux[p] * pl.nx +
           s.uy[p] * pl.ny;
  }
  // the law of a particle against wall w: its friction, its stiffness
  ContactLaw law(int w, const ContactLaw& particle) const {
    const Plane& pl = plane[w];
    ContactLaw l = particle;
    l.mu = pl.mu;
    l.kn *= pl.stiffness;
    l.kt *= pl.stiffness;
    return l;
  }
};

// The walls of a specimen: the platens where setup.platens, the side walls where
// setup.lateral_restraint.
Walls make_walls(const Model& m, const ContactSetup& setup);

}  // namespace bp2d
