// SPDX-License-Identifier: MIT
// Box-counting fractal dimension of a crack pattern (section 4.3, Fig. 9).
//
// The rules that change D, fixed here:
// - the set: line segments (for cracks, one per broken beam: across the beam at its midpoint
//   when it broke, perpendicular to its rest direction, one rest length long — the way the
//   renderer draws a crack);
// - a box counts if a segment passes through it (grid traversal; a segment through a corner
//   counts the two cells beside the corner too);
// - every grid tiles the set's frame (for cracks: the specimen's bounding box, anchored at its
//   lower-left corner, never shifted): nx x ny cells of W/nx by H/ny. Why tiling: a box that
//   hangs over the frame's edge holds only part of the frame, so on sizes that do not divide
//   the frame a fully cracked specimen covers ceil(W/eps)^2 boxes, not (W/eps)^2, and the slope
//   flattens (the old sqrt(2) ladder 5-28 mm read a fully cracked 60 mm cube as 1.68, a filled
//   square as 1.72); a set that leaves the frame (a dilated specimen's edge) counts in the edge
//   cells, so no box lies outside the tiling either;
// - the cells are as square as tiling allows: k cells across the frame's smaller side S and
//   round(k L / S) along its larger side L, so W/nx and H/ny differ by under 1 / (2k) of a side
//   (the 60 x 150 mm prism: squares but for k = 3, 20 x 21 mm). eps is the cell's geometric mean
//   side sqrt(W H / (nx ny)): a filled frame then gives N = W H / eps^2 and D = 2 exactly.
//   Measured on exact sets in the cube's and the prism's frames on the cracks' ladder
//   (tests/fractal_test.cpp): axis-aligned lines 0.98-1.02, 200 lines at every angle and place
//   0.87-1.19 (mean 1.02, 1.01: one line over 0.8 decade of boxes reads where it crosses the
//   cells), a filled frame 2.000, every beam of the shipped lattices cracked 1.997-2.000.
//   Cells W/k by H/k (the same k on both sides) tile too, but on the prism are 2.5 times taller
//   than wide: a 30 degree line read 0.91 there, and eps would reach 47 mm;
// - the ladder: k = 2, 3, 4, 6, 8, 12, 16, 24, ... (2^a and 3 2^a, ratios 1.5 and 4/3 in turn,
//   sqrt(2) on average, so the sizes are evenly spread in log eps), from k = 2 (eps about half
//   the smaller side) while eps >= 0.9 eps_min; for cracks eps_min is the particle diameter
//   (0.9: a packing's rows do not divide the specimen, the hexagonal 60 mm cube is 57 mm high),
//   so 6 sizes 4.7-29 mm on the 5 mm cube and prism, 8 sizes 2.5-30 mm on the meso ones;
// - D is minus the least-squares slope of log N against log eps over the whole ladder, R^2 its
//   coefficient of determination.
#pragma once

#include <vector>

namespace bp2d {

struct Segment {
  double x0, y0, x1, y1;
};

// nx x ny cells of ax by ay [m] from the frame's corner; a cell index past the tiling is
// clamped to its edge cell (nx, ny <= 0: an unbounded grid, for the rasteriser's tests)
struct Grid {
  double ax, ay;
  int nx = 0, ny = 0;
};

struct BoxCount {
  double eps;   // box size: the cell's geometric mean side [m]
  long boxes;   // boxes touched
};

struct FractalDimension {
  double D = 0;       // -slope
  double r2 = 0;      // coefficient of determination of the fit
  long n_boxes_min = 0, n_boxes_max = 0;
  double eps_min = 0, eps_max = 0;  // the fit range [m]
  int sizes = 0;                    // box sizes in the fit
  std::vector<BoxCount> counts;
};

// the tiling grids of a width x height frame (rules above), smallest boxes first
std::vector<Grid> tiling_ladder(double width, double height, double eps_min);
long count_boxes(const std::vector<Segment>& segments, double origin_x, double origin_y, const Grid& g);
FractalDimension box_counting(const std::vector<Segment>& segments, double origin_x, double origin_y,
                              const std::vector<Grid>& ladder);
// D of a set in the frame [left, left + width] x [bottom, bottom + height]
FractalDimension box_dimension(const std::vector<Segment>& segments, double left, double bottom, double width,
                               double height, double eps_min);

// For crack patterns (the rules above): the crack of broken beam b in state s (specimen frame),
// the ladder of a model, and D of a set of cracks in the specimen's bounding box.
struct Model;
struct State;
Segment crack_segment(const Model& m, const State& s, int b);
std::vector<Grid> crack_ladder(const Model& m);
FractalDimension crack_dimension(const Model& m, const std::vector<Segment>& cracks);
}  // namespace bp2d
