// SPDX-License-Identifier: MIT
// Box-counting fractal dimension of a crack pattern (section 4.3, Fig. 9).
//
// The rules that change D, fixed here:
// - the set: line segments (for cracks, one per broken beam: across the beam at its midpoint
//   when it broke, perpendicular to its rest direction, one rest length long — the way the
//   renderer draws a crack);
// - a box counts if a segment passes through it (grid traversal; a segment through a corner
//   counts the two cells beside the corner too);
// - the grid is anchored at a fixed origin (for cracks: the specimen's lower-left corner), never
//   shifted to minimise the count;
// - the ladder is geometric, eps_k = eps_min * ratio^k up to eps_max; for cracks eps_min is the
//   particle diameter, eps_max half the specimen's smaller side (larger boxes no longer tile
//   it: a fully cracked cube would read D = 1.47 with boxes up to its size, 2.0 up to half),
//   ratio sqrt(2);
// - D is minus the least-squares slope of log N against log eps over the whole ladder.
#pragma once

#include <vector>

namespace bp2d {

struct Segment {
  double x0, y0, x1, y1;
};

struct BoxCount {
  double eps;   // box side
  long boxes;   // boxes touched
};

struct FractalDimension {
  double D = 0;       // -slope
  double r2 = 0;      // coefficient of determination of the fit
  long n_boxes_min = 0, n_boxes_max = 0;
  double eps_min = 0, eps_max = 0;
  std::vector<BoxCount> counts;
};

std::vector<double> geometric_ladder(double eps_min, double eps_max, double ratio);
long count_boxes(const std::vector<Segment>& segments, double origin_x, double origin_y, double eps);
FractalDimension box_counting(const std::vector<Segment>& segments, double origin_x, double origin_y,
                              const std::vector<double>& ladder);

// For crack patterns (the rules above): the crack of broken beam b in state s (specimen frame),
// the ladder of a model, and D of a set of cracks with the grid at the specimen's corner.
struct Model;
struct State;
Segment crack_segment(const Model& m, const State& s, int b);
std::vector<double> crack_ladder(const Model& m);
FractalDimension crack_dimension(const Model& m, const std::vector<Segment>& cracks);
}  // namespace bp2d
