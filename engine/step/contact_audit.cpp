// SPDX-License-Identifier: MIT
#include "engine/step/contact_audit.h"

#include <algorithm>
#include <chrono>
#include <cmath>

namespace bp2d {
namespace {

// Calls f(i, j) once for every pair of points closer than `reach` (and some farther): a cell grid
// of cells `reach` wide, sorted by (row, column), each point against the rest of its cell, the
// next cell of its row and three cells of the next row. In double, independent of Box2D.
template <class F>
void for_each_close_pair(const std::vector<double>& x, const std::vector<double>& y, double reach,
                         std::vector<std::pair<uint64_t, int>>& cells, F&& f) {
  const int n = static_cast<int>(x.size());
  if (n < 2 || !(reach > 0)) return;
  double xmin = x[0], ymin = y[0];
  for (int p = 1; p < n; ++p) xmin = std::min(xmin, x[p]), ymin = std::min(ymin, y[p]);
  auto cell = [&](double v, double vmin) {
    const double c = std::floor((v - vmin) / reach);
    return c > 0 ? static_cast<uint64_t>(std::min(c, 2147483646.0)) : uint64_t(0);  // NaN: 0 (health's to catch)
  };
  cells.resize(n);
  for (int p = 0; p < n; ++p) cells[p] = {cell(y[p], ymin) << 32 | cell(x[p], xmin), p};
  std::sort(cells.begin(), cells.end());
  auto row_from = [&](uint64_t key) {
    return std::lower_bound(cells.begin(), cells.end(), std::pair<uint64_t, int>{key, -1}) - cells.begin();
  };
  for (int k = 0; k < n; ++k) {
    const uint64_t key = cells[k].first, row = key >> 32, col = key & 0xffffffffu;
    const int i = cells[k].second;
    for (int l = k + 1; l < n && cells[l].first <= key + 1; ++l) f(i, cells[l].second);  // own cell, next one
    const uint64_t up = (row + 1) << 32, c0 = col > 0 ? col - 1 : 0;
    for (auto l = row_from(up | c0); l < n && cells[l].first <= (up | (col + 1)); ++l) f(i, cells[l].second);
  }
}

// the largest missed contact of the step so far into stats
void note_miss(ContactStats& stats, double fraction, int a, int b, const char* wall) {
  if (fraction <= stats.missed_overlap) return;
  stats.missed = true;
  stats.missed_overlap = fraction;
  stats.missed_a = a;
  stats.missed_b = b;
  stats.missed_wall = wall;
}

}  // namespace

ContactAudit::ContactAudit(const Model& m, const ContactSetup& setup, const Walls& walls)
    : m_(m), walls_(walls), tolerance_(setup.audit_tolerance), every_(setup.audit_every) {
  for (double r : m.p_radius) r_max_ = std::max(r_max_, r);
  // rest gaps of pairs no beam links (second neighbours: (sqrt 3 - 1) d), looked for up to
  // 2 r_max; farther ones are at least that
  min_rest_gap_ = 2 * r_max_;
  for_each_close_pair(m.p_x0, m.p_y0, 4 * r_max_, cells_, [&](int i, int j) {
    for (int k = m.adj_start[i]; k < m.adj_start[i + 1]; ++k)
      if (m.other_end(k, i) == j) return;
    const double gap = std::hypot(m.p_x0[j] - m.p_x0[i], m.p_y0[j] - m.p_y0[i]) - m.p_radius[i] - m.p_radius[j];
    min_rest_gap_ = std::min(min_rest_gap_, gap);
  });
  std::vector<std::pair<uint64_t, int>>().swap(cells_);  // 16 B a particle, until a full audit needs it
}

void ContactAudit::run(const State& s, const NeighbourList& list, ContactStats& stats) {
  if (every_ <= 0) return;
  const auto t0 = std::chrono::steady_clock::now();
  stats.missed = false;
  stats.missed_overlap = 0;
  const bool full = s.step % every_ == 0;
  audit_walls(s, full, list, stats);
  if (full) audit_pairs(s, list, stats);
  stats.audit_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Every wall against the particles, in double, whether or not they are Box2D bodies: the overlap
// with the wall's plane, over the wall's face. `all`: every particle, which also lists those
// within a radius of a wall; otherwise only those listed (a particle farther away would have to
// cover a radius between two full passes to touch unseen, 25 m/s at the cube's 1 us step and
// 100 steps apart, and the next full pass would still see the overlap).
void ContactAudit::audit_walls(const State& s, bool all, const NeighbourList& list, ContactStats& stats) {
  const Model& m = m_;
  const double tol = tolerance_, keep = 1.0 - tol;
  const double* r = m.p_radius.data();
  const uint8_t* seen = list.wall_listed().data();
  for (int axis = 0; axis < 2; ++axis) {
    const int wa = axis == 0 ? kBottom : kLeft, wb = axis == 0 ? kTop : kRight;  // facing each other
    if (!walls_.present[wa]) continue;
    const Plane &pa = walls_.plane[wa], &pb = walls_.plane[wb];
    const bool horizontal = axis == 0;
    const double* q0 = horizontal ? m.p_y0.data() : m.p_x0.data();  // across the planes
    const double* uq = horizontal ? s.uy.data() : s.ux.data();
    const double* a0 = horizontal ? m.p_x0.data() : m.p_y0.data();  // along them
    const double* ua = horizontal ? s.ux.data() : s.uy.data();
    const double sa = horizontal ? pa.ny : pa.nx, sb = horizontal ? pb.ny : pb.nx;
    // the planes where they are now (the top platen moved down, the side walls in)
    const double adv_a = pa.moves ? Walls::advance(wa, s) : 0.0, adv_b = pb.moves ? Walls::advance(wb, s) : 0.0;
    const double at_a = horizontal ? pa.y0 + pa.ny * adv_a : pa.x0 + pa.nx * adv_a;
    const double at_b = horizontal ? pb.y0 + pb.ny * adv_b : pb.x0 + pb.nx * adv_b;
    // overlap past the tolerance [m] of particle p with each wall
    auto over_a = [&](int p) { return keep * r[p] - sa * ((q0[p] + uq[p]) - at_a); };
    auto over_b = [&](int p) { return keep * r[p] - sb * ((q0[p] + uq[p]) - at_b); };
    auto check = [&](int p, int wi, double over) {
      const double along = a0[p] + ua[p];
      if (over > 0 && !(seen[p] >> wi & 1u) && along >= walls_.plane[wi].lo && along <= walls_.plane[wi].hi)
        note_miss(stats, over / r[p] + tol, p, -1, kWallName[wi]);
    };
    std::vector<int>& near = near_wall[axis];
    if (all) {
      near.clear();
      for (int p = 0; p < m.np(); ++p) {
        const double oa = over_a(p), ob = over_b(p);
        if (std::max(oa, ob) > -r[p]) near.push_back(p);
        check(p, wa, oa);
        check(p, wb, ob);
      }
    } else {
      for (int p : near) {
        check(p, wa, over_a(p));
        check(p, wb, over_b(p));
      }
    }
  }
}

// This step's pairs against a brute-force search in double: a cell grid over every particle, or
// only the broken beams' pairs while no other pair can have closed its rest gap.
void ContactAudit::audit_pairs(const State& s, const NeighbourList& list, ContactStats& stats) {
  const Model& m = m_;
  const double tol = tolerance_;
  ++stats.pair_audits;
  auto check = [&](int a, int b) {
    if (a > b) std::swap(a, b);
    const double dx = (m.p_x0[b] - m.p_x0[a]) + (s.ux[b] - s.ux[a]);
    const double dy = (m.p_y0[b] - m.p_y0[a]) + (s.uy[b] - s.uy[a]);
    const double rmin = std::min(m.p_radius[a], m.p_radius[b]);
    const double reach = m.p_radius[a] + m.p_radius[b] - tol * rmin;
    if (dx * dx + dy * dy >= reach * reach) return;
    if (bonded(m, s, a, b) || list.listed(a, b)) return;
    note_miss(stats, (m.p_radius[a] + m.p_radius[b] - std::sqrt(dx * dx + dy * dy)) / rmin, a, b, "");
  };
  // A pair no beam ever linked is min_rest_gap apart at rest; it can only touch once the spread
  // of the displacements has closed that gap. Until then only the broken beams' pairs can.
  double uxmin = INFINITY, uxmax = -INFINITY, uymin = INFINITY, uymax = -INFINITY;
  for (int p = 0; p < m.np(); ++p) {
    uxmin = std::min(uxmin, s.ux[p]), uxmax = std::max(uxmax, s.ux[p]);
    uymin = std::min(uymin, s.uy[p]), uymax = std::max(uymax, s.uy[p]);
  }
  if (m.np() > 0 && std::hypot(uxmax - uxmin, uymax - uymin) < min_rest_gap_) {
    for (int b = 0; b < m.nb(); ++b)
      if (s.beam_status[b] != BeamStatus::intact) check(m.b_i[b], m.b_j[b]);
    return;
  }
  ++stats.full_audits;
  ax_.resize(m.np());
  ay_.resize(m.np());
  for (int p = 0; p < m.np(); ++p) ax_[p] = m.p_x0[p] + s.ux[p], ay_[p] = m.p_y0[p] + s.uy[p];
  for_each_close_pair(ax_, ay_, 2 * r_max_, cells_, check);
}

}  // namespace bp2d
