// SPDX-License-Identifier: MIT
#include "engine/io/fractal.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <unordered_set>

#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

std::vector<Grid> tiling_ladder(double width, double height, double eps_min) {
  std::vector<Grid> l;
  const double small = std::min(width, height), large = std::max(width, height);
  if (!(small > 0) || !(eps_min > 0)) return l;
  bool done = false;
  for (int a = 1; !done && a <= (1 << 20); a *= 2) {  // the cap: a few million cells a side
    for (int k : {2 * a, 3 * a}) {
      const int along = std::max(1, static_cast<int>(std::lround(k * large / small)));
      const int nx = width <= height ? k : along, ny = width <= height ? along : k;
      const Grid g{width / nx, height / ny, nx, ny};
      if ((done = std::sqrt(g.ax * g.ay) < 0.9 * eps_min)) break;
      l.push_back(g);
    }
  }
  std::reverse(l.begin(), l.end());
  return l;
}

long count_boxes(const std::vector<Segment>& segments, double ox, double oy, const Grid& g) {
  std::unordered_set<uint64_t> cells;
  auto mark = [&](int64_t cx, int64_t cy) {
    // past the tiling: the edge cell (a crack outside the rest frame)
    if (g.nx > 0) cx = std::clamp<int64_t>(cx, 0, g.nx - 1);
    if (g.ny > 0) cy = std::clamp<int64_t>(cy, 0, g.ny - 1);
    cells.insert((static_cast<uint64_t>(cx) << 32) ^ static_cast<uint32_t>(cy));
  };
  constexpr double inf = INFINITY;
  for (const Segment& s : segments) {
    // grid traversal (Amanatides & Woo) in grid units: every cell the segment passes through
    const double ax = (s.x0 - ox) / g.ax, ay = (s.y0 - oy) / g.ay, bx = (s.x1 - ox) / g.ax, by = (s.y1 - oy) / g.ay;
    const double dx = bx - ax, dy = by - ay;
    int64_t cx = static_cast<int64_t>(std::floor(ax)), cy = static_cast<int64_t>(std::floor(ay));
    const int step_x = dx > 0 ? 1 : -1, step_y = dy > 0 ? 1 : -1;
    double t_max_x = dx != 0 ? ((step_x > 0 ? cx + 1 : cx) - ax) / dx : inf;
    double t_max_y = dy != 0 ? ((step_y > 0 ? cy + 1 : cy) - ay) / dy : inf;
    const double t_dx = dx != 0 ? 1.0 / std::abs(dx) : inf, t_dy = dy != 0 ? 1.0 / std::abs(dy) : inf;
    mark(cx, cy);
    while (std::min(t_max_x, t_max_y) <= 1.0) {
      if (t_max_x < t_max_y) {
        cx += step_x, t_max_x += t_dx;
      } else if (t_max_y < t_max_x) {
        cy += step_y, t_max_y += t_dy;
      } else {  // through a corner: the two side cells touch it too
        mark(cx + step_x, cy);
        mark(cx, cy + step_y);
        cx += step_x, cy += step_y, t_max_x += t_dx, t_max_y += t_dy;
      }
      mark(cx, cy);
    }
  }
  return static_cast<long>(cells.size());
}

FractalDimension box_counting(const std::vector<Segment>& segments, double ox, double oy,
                              const std::vector<Grid>& ladder) {
  FractalDimension f;
  if (segments.empty() || ladder.size() < 2) return f;
  double sx = 0, sy = 0, sxx = 0, sxy = 0, syy = 0;
  for (const Grid& g : ladder) {
    const double eps = std::sqrt(g.ax * g.ay);
    const long n = count_boxes(segments, ox, oy, g);
    f.counts.push_back({eps, n});
    const double x = std::log(eps), y = std::log(static_cast<double>(n));
    sx += x, sy += y, sxx += x * x, sxy += x * y, syy += y * y;
  }
  const double n = static_cast<double>(ladder.size());
  const double cov = sxy - sx * sy / n, vx = sxx - sx * sx / n, vy = syy - sy * sy / n;
  f.D = -cov / vx;
  f.r2 = vy > 0 ? cov * cov / (vx * vy) : 1.0;
  f.n_boxes_max = f.counts.front().boxes;
  f.n_boxes_min = f.counts.back().boxes;
  f.eps_min = f.counts.front().eps;
  f.eps_max = f.counts.back().eps;
  f.sizes = static_cast<int>(ladder.size());
  return f;
}

FractalDimension box_dimension(const std::vector<Segment>& segments, double left, double bottom, double width,
                               double height, double eps_min) {
  return box_counting(segments, left, bottom, tiling_ladder(width, height, eps_min));
}

Segment crack_segment(const Model& m, const State& s, int b) {
  const int i = m.b_i[b], j = m.b_j[b];
  const double x = 0.5 * (m.p_x0[i] + s.ux[i] + m.p_x0[j] + s.ux[j]);
  const double y = 0.5 * (m.p_y0[i] + s.uy[i] + m.p_y0[j] + s.uy[j]);
  const double hx = -0.5 * m.beam_dy0(b), hy = 0.5 * m.beam_dx0(b);  // half the beam turned by 90 degrees
  return {x - hx, y - hy, x + hx, y + hy};
}

std::vector<Grid> crack_ladder(const Model& m) {
  return tiling_ladder(m.right - m.left, m.top - m.bottom, m.diameter());
}

FractalDimension crack_dimension(const Model& m, const std::vector<Segment>& cracks) {
  return box_counting(cracks, m.left, m.bottom, crack_ladder(m));
}

}  // namespace bp2d
