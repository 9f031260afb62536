// SPDX-License-Identifier: MIT
// solver.type = "static": the classic lattice way of the paper's introduction (Schlangen & van
// Mier), on the same specimen. The intact lattice is solved linearly (engine/run/static_solver.h)
// between platens tied to the boundary particles by the contact springs (normal kn; tangential kt
// at the contact point when the platen has friction), for a unit platen displacement. Every Eq. 7
// stress is then linear in the displacement, so the displacement at which each beam fails is
// known: the most critical beam is removed there, and the lattice solved again, until
// max_displacement or a mechanism. No dynamics, no contact between broken pairs.
#pragma once

#include <optional>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/core/model.h"

namespace bp2d {

// The intact lattice's moduli in uniaxial compression between the case's platens, from the
// static solver's first solve (the platen ties as above, a unit platen displacement):
//  - apparent: the platen reaction over the area against the platen strain (displacement over
//    the platen gap), what summary.json's young_modulus_Pa is; the platen contacts' springs
//    and the end rows are in series with the lattice, so it is lower than the lattice's own;
//  - interior: the same stress against the strain between two gauge lines a quarter of the
//    height in from each platen (the mean vertical displacement of the particles whose rest
//    centre is within half a diameter of each line, over the distance of their mean rest
//    heights): the lattice away from the platens' compliance and their frictional restraint.
// the largest specimen whose interior modulus summary.json gives (above: null)
inline constexpr int kInteriorModulusMaxParticles = 20000;

struct CompressionModuli {
  double apparent_Pa = 0, interior_Pa = 0;  // [Pa]
  double gauge_length_m = 0;                // between the gauge lines' particles at rest [m]
};
inline constexpr double kGaugeInset = 0.25;  // each gauge line's distance from its platen, of the height
// `inset`: kGaugeInset unless measuring it (0 < inset < 0.5)
CompressionModuli compression_moduli(const Model& m, const CaseSpec& c, double inset = kGaugeInset);

// summary.json's apparent_modulus_Pa (= young_modulus_Pa, the run's own) and interior_modulus_Pa
// (compression_moduli's, compression only, else null); `cache` keeps the solve for the next call.
void modulus_summary(const Model& m, const CaseSpec& c, double young_modulus_Pa, std::optional<CompressionModuli>& cache,
                     nlohmann::json& j);

}  // namespace bp2d

// The solver itself is make_static_solver (engine/run/run_loop.h); the run around it is run_case's.
