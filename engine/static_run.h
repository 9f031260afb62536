// SPDX-License-Identifier: MIT
// solver.type = "static": the classic lattice way of the paper's introduction (Schlangen & van
// Mier), on the same specimen. The intact lattice is solved linearly (engine/static_solver.h)
// between platens tied to the boundary particles by the contact springs (normal kn; tangential kt
// at the contact point when the platen has friction), for a unit platen displacement. Every Eq. 7
// stress is then linear in the displacement, so the displacement at which each beam fails is
// known: the most critical beam is removed there, and the lattice solved again, until
// max_displacement or a mechanism. No dynamics, no contact between broken pairs.
#pragma once

// The solver itself is make_static_solver (engine/run_loop.h); the run around it is run_case's.
