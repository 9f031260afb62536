// SPDX-License-Identifier: MIT
// solver.type = "static": the classic lattice way of the paper's introduction (Schlangen & van
// Mier), on the same specimen. The intact lattice is solved linearly (engine/static_solver.h)
// between platens tied to the boundary particles by the contact springs (normal kn; tangential kt
// at the contact point when the platen has friction), for a unit platen displacement. Every Eq. 7
// stress is then linear in the displacement, so the displacement at which each beam fails is
// known: the most critical beam is removed there, and the lattice solved again, until
// max_displacement or a mechanism. No dynamics, no contact between broken pairs.
#pragma once

#include "engine/case.h"
#include "engine/run.h"

namespace bp2d {

RunResult run_static(const CaseSpec& c, const RunOptions& o);

}  // namespace bp2d
