// SPDX-License-Identifier: MIT
// The laboratory tests other than compression (loading.test): what each does to the specimen
// and how its platens hold it.
//  - tension: the bottom row of particles is glued to the fixed platen and the top row to the
//    moving one (fixed particles: no contact with the platens, which do not exist as walls);
//    the load is the force the top row's grip carries, tension positive.
//  - brazilian: the packing cut to a disc of diameter up to min(width, height) at the
//    specimen's centre (hexagonal rows: the poles on one particle each, see brazilian_disc),
//    split between the usual flat platens; the stress reported is the splitting
//    stress 2P/(pi D t) (the specimen's nominal width is pi D / 2 so that load / (width t) is it).
//  - bending: three-point bending; a pin and a roller (bottom-row particles held in y, the pin in
//    x too) loading.span apart, the top row's middle particle pushed down (free to slide and
//    turn); no platens. The stress is the flexural 3PL/(2 t h^2) over the full depth h; CMOD
//    the opening of the bottom particles a diameter either side of mid-span (a notch there:
//    defects.notches).
//  - biaxial (alias confined): compression between the platens with the side walls held at a
//    lateral stress by a servo, a constant loading.lateral_pressure or sigma2 = k sigma1
//    (loading.lateral_ratio k, of the current axial stress). See servo_side_walls.
#pragma once

#include "engine/setup/case.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

// The disc of the Brazilian test, specimen frame [m]: for hexagonal rows the largest whose top
// and bottom are one particle each, else min(width, height) at the centre.
struct Disc {
  double cx = 0, cy = 0, diameter = 0;
};
Disc brazilian_disc(const CaseSpec& c);

// Whether a particle at (x, y) of radius r belongs to the specimen of the case's test (a
// brazilian test keeps those wholly inside the disc).
bool in_test_shape(const CaseSpec& c, double x, double y, double r);

// After the lattice is built and its extents known: the tension test's grips (Model::grip_*,
// fixed particles), its gauge length; the Brazilian disc's stress width.
void finish_test_specimen(Model& m, const CaseSpec& c);

// The distance between the bending supports asked for [m].
double bending_span(const CaseSpec& c);

// Moves the top grip with the platen (after the integration step).
void move_grips(const Model& m, State& s);
// Bending on bearing plates: each support plate (Model::support_plates) turns as a rigid body of
// its particles about its centre under the lattice's moment on it, its centre held. The moments
// are taken from the force pass (before damping touches the forces, as measure_grip_loads), the
// turn after the integration step.
void support_plate_moments(const Model& m, const State& s, std::vector<double>& moments);
// The plates are damped as the particles are (solver.damping_kind); returns the damping's power
// (negative: what it takes) [W].
double rock_support_plates(const Model& m, State& s, double dt, const std::vector<double>& moments, DampingKind kind,
                           double damping);
// The grips' loads from the force pass (before damping touches the forces): s.load on the top
// grip, s.load_bottom on the bottom one, positive in the loading sense.
void measure_grip_loads(const Model& m, State& s);
// Biaxial: the servo of the side walls, force control, after the integration step. Each wall
// moves in by kServoFraction of the move that would close its force error on its contacts
// alone, F_error / (k N_contacts) (the standard DEM servo, wall velocity = gain x (F_target -
// F_measured), gain = kServoFraction / (k N dt)). k is what one wall contact opposes to a move
// within a step: its spring and its dashpot, kn + c / dt (the default critical dashpot is ten
// times the spring at the cube's step; with the spring alone the walls chattered at the cap).
// Below 1 it cannot overshoot even with the particles behind held rigid, and the specimen behind
// only makes it softer, so it closes less. The inward move is capped at kServoSpeedCap x the
// case's platen speed (loading.velocity, also once the platen is held): at equal biaxial strains
// each wall needs half the platen's, so the cap lets it keep up and keeps the first touch (no
// contacts yet, N taken as 1) from hammering the specimen. Outwards it is not capped (a broken
// specimen dilates faster than the platen moves: capped, the walls lagged it and confined it,
// 90 MPa at k = 0 against the cube's 30, issue 27), but stops where the wall would leave its
// last contact. At a target of 0 (k = 0, a pressure of 0, or no axial load yet) the wall holds
// nothing: it follows the outermost particle, clear of it, and the test is the uniaxial one.
// The target force is the target stress over the current height times the thickness.
inline constexpr double kServoFraction = 0.5, kServoSpeedCap = 1.0;
// `cap`: the largest move per step [m]
void servo_side_walls(const Model& m, const LoadingSpec& l, double contact_stiffness, double cap, double dt, State& s);
// the target lateral stress now [Pa]: the pressure, or k x the axial stress (compression positive)
double lateral_target(const Model& m, const LoadingSpec& l, const State& s);
// the walls' mean reaction over the current height times the thickness [Pa], compression positive
double lateral_stress(const Model& m, const State& s);
// the walls' inward travel over the specimen's width, compression positive
double lateral_strain(const Model& m, const State& s);
// Bending: the crack mouth opening displacement [m] (0 for the other tests).
double cmod(const Model& m, const State& s);

}  // namespace bp2d
