// SPDX-License-Identifier: MIT
// Specimen generation: hexagonal close packing of discs in a rectangle, seeded voids, and the
// beam lattice between nearest neighbours (Fig. 1).
#pragma once

#include "engine/case.h"
#include "engine/model.h"

namespace bp2d {

// Builds the model of a case. Throws CaseError for impossible geometry.
Model build_specimen(const CaseSpec& c);

// Links every pair of particles whose centres are one rest spacing apart (within 1e-6 of it)
// by a beam; beam type from the particle types. Used by build_specimen and by tests.
void link_nearest_neighbours(Model& m, const CaseSpec& c, double spacing);

}  // namespace bp2d
