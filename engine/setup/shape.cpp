// SPDX-License-Identifier: MIT
#include "engine/setup/shape.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "engine/setup/case.h"

namespace bp2d {
namespace {

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

double signed_area(const ShapePolygon& p) {
  double a = 0;
  for (size_t k = 0, n = p.size(); k < n; ++k) {
    const ShapePoint &u = p[k], &v = p[(k + 1) % n];
    a += u.x * v.y - v.x * u.y;
  }
  return 0.5 * a;
}

int orient(const ShapePoint& a, const ShapePoint& b, const ShapePoint& c) {
  const double v = (b.x - a.x) * (c.y - a.y) - (b.y - a.y) * (c.x - a.x);
  return (v > 0) - (v < 0);
}

bool on_box(const ShapePoint& a, const ShapePoint& b, const ShapePoint& c) {
  return std::min(a.x, b.x) <= c.x && c.x <= std::max(a.x, b.x) && std::min(a.y, b.y) <= c.y && c.y <= std::max(a.y, b.y);
}

// Do segments p0-p1 and q0-q1 meet (ends and collinear overlaps included)?
bool meet(const ShapePoint& p0, const ShapePoint& p1, const ShapePoint& q0, const ShapePoint& q1) {
  const int o1 = orient(p0, p1, q0), o2 = orient(p0, p1, q1), o3 = orient(q0, q1, p0), o4 = orient(q0, q1, p1);
  if (o1 * o2 < 0 && o3 * o4 < 0) return true;
  return (o1 == 0 && on_box(p0, p1, q0)) || (o2 == 0 && on_box(p0, p1, q1)) || (o3 == 0 && on_box(q0, q1, p0)) ||
         (o4 == 0 && on_box(q0, q1, p1));
}


// nearest point of segment a-b to (x, y): its distance, and that point
double segment_distance(const ShapePoint& a, const ShapePoint& b, double x, double y, double& px, double& py) {
  const double dx = b.x - a.x, dy = b.y - a.y, len2 = dx * dx + dy * dy;
  const double t = len2 > 0 ? std::clamp(((x - a.x) * dx + (y - a.y) * dy) / len2, 0.0, 1.0) : 0.0;
  px = a.x + t * dx, py = a.y + t * dy;
  return std::hypot(x - px, y - py);
}

// a polygon's edges, none crossing another but its neighbours at their shared end
void check_simple(const ShapePolygon& p, const std::string& key) {
  const size_t n = p.size();
  for (size_t i = 0; i < n; ++i)
    for (size_t j = i + 1; j < n; ++j) {
      const bool adjacent = j == i + 1 || (i == 0 && j == n - 1);
      const ShapePoint &a0 = p[i], &a1 = p[(i + 1) % n], &b0 = p[j], &b1 = p[(j + 1) % n];
      if (adjacent) {
        // neighbours share one end; they may not fold back onto each other
        const ShapePoint& shared = j == i + 1 ? a1 : a0;
        const ShapePoint& other_a = j == i + 1 ? a0 : a1;
        const ShapePoint& other_b = j == i + 1 ? b1 : b0;
        if (orient(other_a, shared, other_b) == 0 &&
            (other_b.x - shared.x) * (other_a.x - shared.x) + (other_b.y - shared.y) * (other_a.y - shared.y) > 0)
          throw CaseError(key + ": edges " + std::to_string(i) + " and " + std::to_string(j) +
                          " fold back onto each other; remove the spike");
        continue;
      }
      if (meet(a0, a1, b0, b1))
        throw CaseError(key + ": edges " + std::to_string(i) + " (from point " + std::to_string(i) + ") and " +
                        std::to_string(j) + " (from point " + std::to_string(j) +
                        ") cross or touch: the polygon intersects itself; give its points in order round the outline");
    }
}

void check_points(const ShapePolygon& p, const std::string& key) {
  if (p.size() < 3) throw CaseError(key + ": has " + std::to_string(p.size()) + " points; a polygon needs at least 3 [[x, y], ...]");
  if (p.size() > kMaxShapePoints)
    throw CaseError(key + ": has " + std::to_string(p.size()) + " points, at most " + std::to_string(kMaxShapePoints) +
                    " are taken; simplify it (or a larger svg_tolerance)");
  for (size_t k = 0; k < p.size(); ++k) {
    if (!std::isfinite(p[k].x) || !std::isfinite(p[k].y))
      throw CaseError(key + "[" + std::to_string(k) + "]: must be finite numbers [m]");
    if (p[k].x < 0 || p[k].y < 0)
      throw CaseError(key + "[" + std::to_string(k) + "]: (" + fmt(p[k].x) + ", " + fmt(p[k].y) +
                      ") is below 0: the specimen frame has its origin at the shape's lower-left; shift the points so "
                      "that the smallest x and y are 0");
    if (std::abs(p[k].x) > kMaxOrigin || std::abs(p[k].y) > kMaxOrigin)
      throw CaseError(key + "[" + std::to_string(k) + "]: must be within 1e6 m");
  }
  if (!(std::abs(signed_area(p)) > 0)) throw CaseError(key + ": encloses no area (its points are on one line)");
}

bool circle_inside_polygon(const ShapeHole& c, const ShapePolygon& p) {
  if (!polygon_contains(p, c.cx, c.cy)) return false;
  for (size_t k = 0, n = p.size(); k < n; ++k) {
    double px, py;
    if (segment_distance(p[k], p[(k + 1) % n], c.cx, c.cy, px, py) <= c.r) return false;
  }
  return true;
}

bool circle_meets_polygon(const ShapeHole& c, const ShapePolygon& p) {
  if (polygon_contains(p, c.cx, c.cy)) return true;
  for (size_t k = 0, n = p.size(); k < n; ++k) {
    double px, py;
    if (segment_distance(p[k], p[(k + 1) % n], c.cx, c.cy, px, py) <= c.r) return true;
  }
  return false;
}

bool polygons_meet(const ShapePolygon& a, const ShapePolygon& b) {
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j)
      if (meet(a[i], a[(i + 1) % a.size()], b[j], b[(j + 1) % b.size()])) return true;
  return polygon_contains(a, b[0].x, b[0].y) || polygon_contains(b, a[0].x, a[0].y);
}

}  // namespace

void check_shape(ShapeSpec& s, const std::string& key) {
  check_points(s.outline, key + ".outline");
  check_simple(s.outline, key + ".outline");
  if (signed_area(s.outline) < 0) std::reverse(s.outline.begin(), s.outline.end());
  if (s.holes.size() > kMaxShapeHoles)
    throw CaseError(key + ".holes: has " + std::to_string(s.holes.size()) + " holes, at most " + std::to_string(kMaxShapeHoles));
  for (size_t h = 0; h < s.holes.size(); ++h) {
    ShapeHole& hole = s.holes[h];
    const std::string at = key + ".holes[" + std::to_string(h) + "]";
    if (hole.circle) {
      if (!(std::isfinite(hole.cx) && std::isfinite(hole.cy) && std::isfinite(hole.r) && hole.r > 0))
        throw CaseError(at + ".circle: must be [x, y, r] with finite numbers and r > 0 [m]");
      if (!circle_inside_polygon(hole, s.outline))
        throw CaseError(at + ": the circle (" + fmt(hole.cx) + ", " + fmt(hole.cy) + ", r " + fmt(hole.r) +
                        ") is not wholly inside the outline; move it or make it smaller (a notch reaching the edge is "
                        "part of the outline)");
    } else {
      check_points(hole.polygon, at);
      check_simple(hole.polygon, at);
      if (signed_area(hole.polygon) > 0) std::reverse(hole.polygon.begin(), hole.polygon.end());
      for (size_t i = 0; i < hole.polygon.size(); ++i)
        for (size_t j = 0; j < s.outline.size(); ++j)
          if (meet(hole.polygon[i], hole.polygon[(i + 1) % hole.polygon.size()], s.outline[j],
                   s.outline[(j + 1) % s.outline.size()]))
            throw CaseError(at + ": crosses or touches the outline (edge " + std::to_string(i) +
                            "); a hole lies wholly inside it (a cut reaching the edge is part of the outline)");
      if (!polygon_contains(s.outline, hole.polygon[0].x, hole.polygon[0].y))
        throw CaseError(at + ": lies outside the outline; holes are inside it");
    }
    for (size_t g = 0; g < h; ++g) {
      const ShapeHole& other = s.holes[g];
      bool overlap;
      if (hole.circle && other.circle) overlap = std::hypot(hole.cx - other.cx, hole.cy - other.cy) <= hole.r + other.r;
      else if (hole.circle) overlap = circle_meets_polygon(hole, other.polygon);
      else if (other.circle) overlap = circle_meets_polygon(other, hole.polygon);
      else overlap = polygons_meet(hole.polygon, other.polygon);
      if (overlap)
        throw CaseError(at + ": overlaps or touches holes[" + std::to_string(g) + "]; merge them into one hole or move them apart");
    }
  }
}

bool shape_contains(const ShapeSpec& s, double x, double y) {
  if (!polygon_contains(s.outline, x, y)) return false;
  for (const ShapeHole& h : s.holes) {
    if (h.circle ? std::hypot(x - h.cx, y - h.cy) < h.r : polygon_contains(h.polygon, x, y)) return false;
  }
  return true;
}

double shape_boundary_distance(const ShapeSpec& s, double x, double y, double* tx, double* ty) {
  double best = INFINITY, bx = x, by = y;
  auto polygon = [&](const ShapePolygon& p) {
    for (size_t k = 0, n = p.size(); k < n; ++k) {
      double px, py;
      const double d = segment_distance(p[k], p[(k + 1) % n], x, y, px, py);
      if (d < best) best = d, bx = px, by = py;
    }
  };
  polygon(s.outline);
  for (const ShapeHole& h : s.holes) {
    if (!h.circle) {
      polygon(h.polygon);
      continue;
    }
    const double dc = std::hypot(x - h.cx, y - h.cy), d = std::abs(dc - h.r);
    if (d < best) {
      best = d;
      const double ux = dc > 0 ? (x - h.cx) / dc : 1.0, uy = dc > 0 ? (y - h.cy) / dc : 0.0;
      bx = h.cx + h.r * ux, by = h.cy + h.r * uy;
    }
  }
  if (tx && ty) {
    const double dx = bx - x, dy = by - y, len = std::hypot(dx, dy);
    *tx = len > 0 ? dx / len : 0.0, *ty = len > 0 ? dy / len : 0.0;
  }
  return best;
}

bool shape_holds_segment(const ShapeSpec& s, double ax, double ay, double bx, double by) {
  const ShapePoint a{ax, ay}, b{bx, by};
  auto crosses = [&](const ShapePolygon& p) {
    for (size_t k = 0, n = p.size(); k < n; ++k) {
      const ShapePoint &u = p[k], &v = p[(k + 1) % n];
      // a proper crossing only: a disc centred on the boundary keeps its beams along it
      const int o1 = orient(a, b, u), o2 = orient(a, b, v), o3 = orient(u, v, a), o4 = orient(u, v, b);
      if (o1 * o2 < 0 && o3 * o4 < 0) return true;
    }
    return false;
  };
  if (crosses(s.outline)) return false;
  for (const ShapeHole& h : s.holes) {
    if (h.circle) {
      double px, py;
      if (segment_distance(a, b, h.cx, h.cy, px, py) < h.r) return false;
    } else if (crosses(h.polygon)) {
      return false;
    }
  }
  return shape_contains(s, 0.5 * (ax + bx), 0.5 * (ay + by));
}

double shape_area(const ShapeSpec& s) {
  double a = std::abs(signed_area(s.outline));
  for (const ShapeHole& h : s.holes) a -= h.circle ? std::numbers::pi * h.r * h.r : std::abs(signed_area(h.polygon));
  return a;
}

void shape_extent(const ShapeSpec& s, double& width, double& height) {
  width = height = 0;
  for (const ShapePoint& p : s.outline) width = std::max(width, p.x), height = std::max(height, p.y);
}

// even-odd ray cast
bool polygon_contains(const ShapePolygon& p, double x, double y) {
  bool in = false;
  for (size_t k = 0, n = p.size(), l = n - 1; k < n; l = k++) {
    const ShapePoint &a = p[k], &b = p[l];
    if ((a.y > y) != (b.y > y) && x < (b.x - a.x) * (y - a.y) / (b.y - a.y) + a.x) in = !in;
  }
  return in;
}

}  // namespace bp2d
