// SPDX-License-Identifier: MIT
// Specimen shapes (specimen.shape): an outline polygon with holes (polygons or circles) in the
// specimen frame [m]. The packings fill the box [0, width] x [0, height] that holds the outline
// (width, height: the outline's largest x and y) and keep what lies inside the shape: the
// hexagonal rows the particles whose centre lies inside, the random packing its discs pushed
// inside the walls (engine/setup/packing.h). Beams whose rest segment leaves the shape (across a
// re-entrant corner or a hole) are not made.
#pragma once

#include <string>
#include <vector>

namespace bp2d {

struct ShapePoint {
  double x = 0, y = 0;
  bool operator==(const ShapePoint&) const = default;
};
using ShapePolygon = std::vector<ShapePoint>;

struct ShapeHole {
  bool circle = false;
  double cx = 0, cy = 0, r = 0;  // circle [m]
  ShapePolygon polygon;          // else [m]
  bool operator==(const ShapeHole&) const = default;
};

struct ShapeSpec {
  bool given = false;            // false: the rectangle width x height (the default, as always)
  ShapePolygon outline;          // counter-clockwise after check_shape [m]
  std::vector<ShapeHole> holes;
  // "svg": the file it was read from (as given) and its flattening; to_json writes the polygons
  // read, so that case.json stands alone
  std::string svg;
  double svg_scale = 1e-3;       // metres per SVG user unit (1e-3: the drawing in mm)
  double svg_tolerance = 0;      // chord deviation of the flattened curves [m]; 0: particle_diameter / 10
  bool operator==(const ShapeSpec&) const = default;
};

// Limits on what a shape may hold (a case file is a few KB; a flattened SVG a few thousand points).
inline constexpr size_t kMaxShapePoints = 20000;
inline constexpr size_t kMaxShapeHoles = 1000;

// Refuses (CaseError naming `key`) an outline with fewer than 3 points, a non-finite or negative
// coordinate, zero area or crossing edges; a hole outside the outline, crossing it or another
// hole. Orients the outline counter-clockwise and the polygon holes clockwise.
void check_shape(ShapeSpec& s, const std::string& key);

// Is (x, y) inside the outline and outside every hole? (Boundary points: either way.)
bool shape_contains(const ShapeSpec& s, double x, double y);
// (x, y) inside the polygon (even-odd)
bool polygon_contains(const ShapePolygon& p, double x, double y);
// Distance from (x, y) to the nearest boundary (outline or hole edge, or circle) and the unit
// vector from (x, y) toward that nearest boundary point [m].
double shape_boundary_distance(const ShapeSpec& s, double x, double y, double* tx = nullptr, double* ty = nullptr);
// Does the segment a-b stay inside the shape? (Crosses no boundary edge and its midpoint inside.)
bool shape_holds_segment(const ShapeSpec& s, double ax, double ay, double bx, double by);
// The outline's area less the holes' [m^2].
double shape_area(const ShapeSpec& s);
// The box the outline spans: its largest x and y (the smallest are >= 0) [m].
void shape_extent(const ShapeSpec& s, double& width, double& height);

}  // namespace bp2d
