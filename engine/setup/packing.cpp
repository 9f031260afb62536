// SPDX-License-Identifier: MIT
#include "engine/setup/packing.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <numeric>
#include <unordered_set>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Regular_triangulation_2.h>
#include <CGAL/Regular_triangulation_vertex_base_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include "engine/core/rng.h"

namespace bp2d {
namespace {

// Gauss-Seidel over-relaxation of the push: reached a small residual overlap fastest of 1, 1.3
// and 1.6 (measured on 14 to 60 discs across)
constexpr double kPush = 1.3;

// Discs sorted into square cells of at least one largest diameter, rebuilt every sweep
// (counting sort: no allocation after the first).
class SweepGrid {
 public:
  SweepGrid(double width, double height, double cell)
      : cell_(cell),
        nx_(std::max(1, static_cast<int>(std::ceil(width / cell)))),
        ny_(std::max(1, static_cast<int>(std::ceil(height / cell)))) {}

  void rebuild(const std::vector<double>& x, const std::vector<double>& y) {
    const int n = static_cast<int>(x.size());
    cell_of_.resize(n);
    start_.assign(static_cast<size_t>(nx_) * ny_ + 1, 0);
    for (int p = 0; p < n; ++p) ++start_[(cell_of_[p] = cell(x[p], y[p])) + 1];
    for (size_t k = 1; k < start_.size(); ++k) start_[k] += start_[k - 1];
    members_.resize(n);
    fill_.assign(start_.begin(), start_.end() - 1);
    for (int p = 0; p < n; ++p) members_[fill_[cell_of_[p]]++] = p;
  }
  // the discs in cell order (after rebuild): sweeping them so keeps the neighbours in cache
  const std::vector<int>& cell_order() const { return members_; }
  // calls f(q) for every disc in the 3 x 3 block of cells round disc p's cell
  template <class F>
  void near(int p, F f) const {
    const int cx = cell_of_[p] % nx_, cy = cell_of_[p] / nx_;
    for (int gy = std::max(0, cy - 1); gy <= std::min(ny_ - 1, cy + 1); ++gy)
      for (int gx = std::max(0, cx - 1); gx <= std::min(nx_ - 1, cx + 1); ++gx) {
        const int c = gy * nx_ + gx;
        for (int k = start_[c]; k < start_[c + 1]; ++k) f(members_[k]);
      }
  }

 private:
  int cell(double x, double y) const {
    const int cx = std::clamp(static_cast<int>(x / cell_), 0, nx_ - 1);
    const int cy = std::clamp(static_cast<int>(y / cell_), 0, ny_ - 1);
    return cy * nx_ + cx;
  }
  double cell_;
  int nx_, ny_;
  std::vector<int> cell_of_, start_, fill_, members_;
};

double mean_square_radius(const RandomPackingSpec& s) {
  // diameters uniform in [a, b]: E[d^2] = (a^2 + ab + b^2) / 3
  const double a = s.mean_diameter * (1 - s.spread), b = s.mean_diameter * (1 + s.spread);
  return (a * a + a * b + b * b) / 12.0;
}

}  // namespace

// the area the discs fill: the rectangle's, or the shape's
double packed_area(const RandomPackingSpec& s) { return s.shape ? shape_area(*s.shape) : s.width * s.height; }

double estimate_packing_count(const RandomPackingSpec& s) {
  return std::ceil(s.fraction * packed_area(s) / (std::numbers::pi * mean_square_radius(s)));
}

DiscPacking random_packing(const RandomPackingSpec& s) {
  DiscPacking out;
  Rng rng(s.seed ^ 0x9ac4ed15c0ffee11ull);  // its own stream: voids and aggregates do not move
  const double d_lo = s.mean_diameter * (1 - s.spread), d_hi = s.mean_diameter * (1 + s.spread);
  const double target_area = s.fraction * packed_area(s);
  // diameters first, until their area reaches the target; then the centres
  double area = 0;
  std::vector<double>& r = out.r;
  while (area < target_area) {
    const double d = rng.uniform(d_lo, d_hi);
    r.push_back(0.5 * d);
    area += std::numbers::pi * 0.25 * d * d;
  }
  const int n = static_cast<int>(r.size());
  std::vector<double>& x = out.x;
  std::vector<double>& y = out.y;
  x.resize(n);
  y.resize(n);
  for (int p = 0; p < n; ++p) {
    x[p] = rng.uniform(r[p], s.width - r[p]);
    y[p] = rng.uniform(r[p], s.height - r[p]);
    // a shape: drawn again until the centre falls inside it (its area is a fair share of the box's)
    for (int tries = 0; s.shape && !shape_contains(*s.shape, x[p], y[p]) && tries < 100000; ++tries) {
      x[p] = rng.uniform(r[p], s.width - r[p]);
      y[p] = rng.uniform(r[p], s.height - r[p]);
    }
  }
  // a shape's walls: a disc whose centre is outside, or nearer a wall than its radius, moves
  // along the normal of the nearest wall point until it lies inside at its radius (twice, for
  // the corners)
  auto shape_walls = [&](int p, double rp) {
    for (int pass = 0; pass < 2; ++pass) {
      double tx, ty;
      const double dist = shape_boundary_distance(*s.shape, x[p], y[p], &tx, &ty);
      const bool inside = shape_contains(*s.shape, x[p], y[p]);
      if (inside && dist >= rp) return;
      const double move = inside ? dist - rp : dist + rp;  // along t: toward the wall (< 0: away)
      x[p] += move * tx, y[p] += move * ty;
    }
  };

  // radius expansion: Gauss-Seidel sweeps push every overlapping pair apart, each disc by its
  // share (the larger disc moves less), then back inside the walls
  SweepGrid grid(s.width, s.height, 1.05 * d_hi);
  auto sweep = [&](double scale) {
    grid.rebuild(x, y);
    double worst = 0;
    for (int p = 0; p < n; ++p) {
      grid.near(p, [&](int q) {
        if (q <= p) return;
        const double dx = x[q] - x[p], dy = y[q] - y[p];
        const double reach = scale * (r[p] + r[q]), dist2 = dx * dx + dy * dy;
        if (dist2 >= reach * reach) return;
        const double dist = std::sqrt(dist2);
        const double overlap = reach - dist;
        worst = std::max(worst, overlap);
        // coincident centres: separate along a fixed direction (deterministic)
        const double nx = dist > 0 ? dx / dist : 1.0, ny = dist > 0 ? dy / dist : 0.0;
        const double wp = r[q] * r[q] / (r[p] * r[p] + r[q] * r[q]), wq = 1 - wp;
        const double push = kPush * overlap;
        x[p] -= push * wp * nx, y[p] -= push * wp * ny;
        x[q] += push * wq * nx, y[q] += push * wq * ny;
      });
    }
    for (int p = 0; p < n; ++p) {
      const double rp = scale * r[p];
      x[p] = std::clamp(x[p], rp, s.width - rp);
      y[p] = std::clamp(y[p], rp, s.height - rp);
      if (s.shape) shape_walls(p, rp);
    }
    ++out.sweeps;
    return worst;
  };
  // stages: relax each one for at most 10 sweeps, fewer once the worst overlap is under 1e-3 of
  // a mean diameter; the last, at full size, to 1e-4 or until a jammed packing stops improving
  // (1 % in 100 sweeps): the shrink below takes the rest
  constexpr int kStages = 20, kSweepsPerStage = 10, kFinalSweeps = 1000;
  auto reorder = [&] {  // into cell order, for the cache: 88855 discs packed in 22 s instead of 50
    grid.rebuild(x, y);
    std::vector<double> nx(n), ny(n), nr(n);
    const std::vector<int>& o = grid.cell_order();
    for (int k = 0; k < n; ++k) nx[k] = x[o[k]], ny[k] = y[o[k]], nr[k] = r[o[k]];
    x.swap(nx), y.swap(ny), r.swap(nr);
  };
  for (int k = 0; k < kStages; ++k) {
    reorder();
    const double scale = 0.7 + 0.3 * double(k) / kStages;
    for (int it = 0; it < kSweepsPerStage; ++it)
      if (sweep(scale) < 1e-3 * s.mean_diameter) break;
  }
  double worst = INFINITY, checkpoint = INFINITY;
  reorder();
  for (int it = 0; it < kFinalSweeps; ++it) {
    worst = sweep(1.0);
    if (worst < 1e-4 * s.mean_diameter) break;
    if (it % 100 == 99) {
      if (worst > 0.99 * checkpoint) break;
      checkpoint = worst;
    }
  }
  out.residual_overlap = worst / s.mean_diameter;

  // no overlap at rest: every disc shrinks to its share of its closest pair's distance
  grid.rebuild(x, y);
  std::vector<double> shrunk(r);
  for (int p = 0; p < n; ++p)
    grid.near(p, [&](int q) {
      if (q == p) return;
      const double dist = std::hypot(x[q] - x[p], y[q] - y[p]);
      if (dist < r[p] + r[q]) shrunk[p] = std::min(shrunk[p], dist * r[p] / (r[p] + r[q]));
    });
  r.swap(shrunk);

  // discs near a wall (within half their radius) move onto it, as far as no neighbour is met:
  // moving disc p by t along the wall's inward normal n meets disc q where |c_q - c_p - t n| =
  // r_p + r_q, i.e. at t = a - sqrt(R^2 - b^2) with a, b the components of c_q - c_p along and
  // across n
  auto snap = [&](int p, double nx, double ny, double gap) {
    if (!(gap > 0 && gap < 0.5 * r[p])) return;
    double t = gap;
    grid.near(p, [&](int q) {
      if (q == p) return;
      const double dx = x[q] - x[p], dy = y[q] - y[p];
      const double a = dx * nx + dy * ny, b = dx * ny - dy * nx, R = r[p] + r[q];
      if (a <= 0 || std::abs(b) >= R) return;
      t = std::min(t, std::max(0.0, a - std::sqrt(R * R - b * b)));
    });
    x[p] += t * nx, y[p] += t * ny;
  };
  for (int p = 0; p < n; ++p) {
    if (s.shape) {  // onto the nearest wall of the shape
      double tx, ty;
      const double dist = shape_boundary_distance(*s.shape, x[p], y[p], &tx, &ty);
      snap(p, tx, ty, dist - r[p]);
      continue;
    }
    snap(p, 0, -1, y[p] - r[p]);
    snap(p, 0, 1, s.height - (y[p] + r[p]));
    snap(p, -1, 0, x[p] - r[p]);
    snap(p, 1, 0, s.width - (x[p] + r[p]));
  }
  // on the wall exactly, so that "touches the platen" is an equality test
  for (int p = 0; p < n; ++p) {
    if (std::abs(y[p] - r[p]) < 1e-12 * s.height) y[p] = r[p];
    if (std::abs(s.height - r[p] - y[p]) < 1e-12 * s.height) y[p] = s.height - r[p];
  }

  // rows of one mean diameter, left to right: neighbours sit near in memory
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::vector<int64_t> row(n);
  for (int p = 0; p < n; ++p) row[p] = static_cast<int64_t>(std::floor(y[p] / s.mean_diameter));
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return row[a] != row[b] ? row[a] < row[b] : x[a] < x[b]; });
  DiscPacking sorted;
  for (int p : order) {
    sorted.x.push_back(x[p]);
    sorted.y.push_back(y[p]);
    sorted.r.push_back(r[p]);
  }
  double disc_area = 0;
  for (double rp : sorted.r) disc_area += std::numbers::pi * rp * rp;
  sorted.fraction = disc_area / packed_area(s);
  sorted.residual_overlap = out.residual_overlap;
  sorted.sweeps = out.sweeps;
  return sorted;
}

TriangulationNeighbours triangulation_neighbours(const std::vector<double>& x, const std::vector<double>& y,
                                                 const std::vector<double>& r, double bond_gap) {
  using K = CGAL::Exact_predicates_inexact_constructions_kernel;
  using Vb = CGAL::Triangulation_vertex_base_with_info_2<int, K, CGAL::Regular_triangulation_vertex_base_2<K>>;
  using Fb = CGAL::Regular_triangulation_face_base_2<K>;
  using Tds = CGAL::Triangulation_data_structure_2<Vb, Fb>;
  using Rt = CGAL::Regular_triangulation_2<K, Tds>;
  const int n = static_cast<int>(x.size());
  TriangulationNeighbours out;
  out.enclosed.assign(n, 0);
  if (n < 2) return out;
  std::vector<std::pair<Rt::Weighted_point, int>> points;
  points.reserve(n);
  for (int p = 0; p < n; ++p) points.emplace_back(Rt::Weighted_point(K::Point_2(x[p], y[p]), r[p] * r[p]), p);
  Rt rt;
  rt.insert(points.begin(), points.end());

  auto kept = [&](int i, int j) {
    return std::hypot(x[j] - x[i], y[j] - y[i]) <= (1 + bond_gap) * (r[i] + r[j]);
  };
  for (auto e = rt.finite_edges_begin(); e != rt.finite_edges_end(); ++e) {
    int i = e->first->vertex(Rt::cw(e->second))->info(), j = e->first->vertex(Rt::ccw(e->second))->info();
    if (i > j) std::swap(i, j);
    if (kept(i, j)) out.pairs.emplace_back(i, j);
  }
  std::sort(out.pairs.begin(), out.pairs.end());

  // enclosed: every incident face finite, every edge of it kept
  for (auto v = rt.finite_vertices_begin(); v != rt.finite_vertices_end(); ++v) {
    bool closed = true;
    auto f = rt.incident_faces(v), done = f;
    if (f != nullptr) {
      do {
        if (rt.is_infinite(f)) { closed = false; break; }
        for (int k = 0; k < 3 && closed; ++k)
          closed = kept(f->vertex(k)->info(), f->vertex((k + 1) % 3)->info());
      } while (closed && ++f != done);
    } else {
      closed = false;
    }
    out.enclosed[v->info()] = closed;
  }
  return out;
}

}  // namespace bp2d
