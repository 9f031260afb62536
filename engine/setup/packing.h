// SPDX-License-Identifier: MIT
// Irregular lattices (the paper's "varying the particle sizes"): a seeded random packing of
// polydisperse discs in a rectangle, and its neighbours by the regular (weighted Delaunay)
// triangulation.
//
// The packing grows discs of diameters drawn uniformly in [d (1 - spread), d (1 + spread)],
// dropped at random, by radius expansion: the radii are scaled up in stages from 0.7 to 1 and,
// at every stage, overlaps are pushed apart (Gauss-Seidel sweeps, the walls hard) until they are
// negligible; what overlap is left at the end is removed by shrinking the two discs of every
// overlapping pair in proportion, so that no two discs overlap at rest. Discs near a wall are
// then moved onto it as far as their neighbours allow, so that the platens meet a flat face.
//
// Neighbours: the regular triangulation with weights r^2 (CGAL). For discs that do not overlap
// it holds every touching pair, and no disc is hidden. An edge becomes a beam if the pair's gap
// is at most bond_gap x (r_i + r_j): this drops the long edges across voids and along the hull.
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "engine/setup/shape.h"

namespace bp2d {

struct RandomPackingSpec {
  double width = 0, height = 0;  // [m]
  double mean_diameter = 0;      // [m]
  double spread = 0;             // relative half-width of the uniform diameter range [-]
  double fraction = 0.80;        // target area fraction of the discs [-]
  uint64_t seed = 1;
  // a specimen.shape: the discs are dropped inside it and pushed back inside its walls (outline
  // and holes) at every sweep, as the rectangle's walls are; the fraction is of its area
  const ShapeSpec* shape = nullptr;
};

struct DiscPacking {
  std::vector<double> x, y, r;   // centres and radii, ordered in rows of one mean diameter [m]
  double fraction = 0;           // area of the discs over width x height, as built [-]
  double residual_overlap = 0;   // largest overlap before the final shrink, over the mean diameter [-]
  int sweeps = 0;                // Gauss-Seidel sweeps used
};

// Largest target area fraction accepted: random discs jam near 0.84 in 2D (less against walls).
inline constexpr double kMaxPackingFraction = 0.85;

// Expected disc count of a packing (for the size checks, before anything is built).
double estimate_packing_count(const RandomPackingSpec& s);

DiscPacking random_packing(const RandomPackingSpec& s);

struct TriangulationNeighbours {
  std::vector<std::pair<int, int>> pairs;  // i < j, sorted
  // per disc: 1 if its ring of triangles is closed by kept edges (no hull, no dropped edge), so
  // that while all its beams hold it can touch no disc it is not bonded to
  std::vector<uint8_t> enclosed;
};

TriangulationNeighbours triangulation_neighbours(const std::vector<double>& x, const std::vector<double>& y,
                                                 const std::vector<double>& r, double bond_gap);

}  // namespace bp2d
