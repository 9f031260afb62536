// SPDX-License-Identifier: MIT
// Specimen generation: hexagonal close packing of discs in a rectangle, seeded voids, and the
// beam lattice between nearest neighbours (Fig. 1).
#pragma once

#include "engine/setup/case.h"
#include "engine/core/model.h"
#include "engine/setup/packing.h"

namespace bp2d {

// What a specimen costs, from its geometry alone (nothing is built): the hexagonal packing's
// particle count before voids are carved, its beams and the run's memory.
struct SpecimenEstimate {
  double particles = 0;
  double beams = 0;      // three per particle less the edges'
  double bytes = 0;      // at run time: bytes_per_particle x particles
  double bytes_per_particle = 0;
};
// Measured with /usr/bin/time -v (max RSS) on 1 and 2 m squares of 5 mm discs: 1.1 KB per
// particle with every particle a Box2D body (--eager-bodies), 0.6 KB lazily; the static solver's
// sparse factorisation 6.5 KB from 11k to 100k particles.
inline constexpr double kDynamicBytesPerParticle = 1200;
inline constexpr double kStaticBytesPerParticle = 8000;
// Particles the 32-bit indices and any sane run can take, whatever the memory.
inline constexpr double kMaxParticles = 5e7;
SpecimenEstimate estimate_specimen(const CaseSpec& c);
// Physical memory of this machine [bytes] (sysconf), 0 if unknown.
double physical_memory_bytes();
// What this process may allocate [bytes]: the physical memory, or the address-space limit
// (RLIMIT_AS, `ulimit -v`) when that is lower (*by_limit then true); 0 if unknown.
double usable_memory_bytes(bool* by_limit = nullptr);

// Refuses (CaseError), at once and before anything is allocated, a specimen that cannot be built
// or would not fit: no two rows, more particles than kMaxParticles or memory than this machine
// has, voids that do not fit. parse_case and build_specimen call it.
void check_specimen(const CaseSpec& c);

// Builds the model of a case. Throws CaseError for impossible geometry.
Model build_specimen(const CaseSpec& c);

// Links every pair of particles whose centres are one rest spacing apart (within 1e-6 of it)
// by a beam; beam type from the particle types. Used by build_specimen and by tests.
void link_nearest_neighbours(Model& m, const CaseSpec& c, double spacing);

// Links the pairs of the regular triangulation of the particles whose gap is within
// specimen.bond_gap (engine/setup/packing.h), and marks which particles it encloses.
void link_triangulation(Model& m, const CaseSpec& c);

// The random packing a case asks for.
RandomPackingSpec random_packing_spec(const CaseSpec& c);

// Does beam b's rest segment (centre to centre) meet the notch? Ends touching count.
bool beam_crosses(const Model& m, int b, const NotchSpec& n);

// Marks the beams broken before the run (Model::b_prebroken): with a nonempty in_void (one flag
// per particle, voids in mode "break") every beam with an end in a void; the beams crossing
// defects.notches; defects.prebroken_bond_fraction of the remaining bond beams at random.
void mark_prebroken(Model& m, const CaseSpec& c, const std::vector<uint8_t>& in_void);

}  // namespace bp2d
