// SPDX-License-Identifier: MIT
#include "engine/specimen.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "engine/rng.h"

namespace bp2d {
namespace {

BeamType beam_type(ParticleType a, ParticleType b) {
  if (a != b) return BeamType::bond;
  return a == ParticleType::matrix ? BeamType::matrix : BeamType::reinforcing;
}

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

void link_nearest_neighbours(Model& m, const CaseSpec& c, double spacing) {
  // uniform grid of cells a little larger than the spacing, so that neighbours always lie in
  // the 3x3 block of cells however the coordinates round
  const double tol = 1e-6 * spacing, cell = 1.25 * spacing;
  std::unordered_map<int64_t, std::vector<int>> cells;
  auto cell_of = [&](int p) {
    const int64_t cx = static_cast<int64_t>(std::floor((m.p_x0[p] - m.p_x0[0]) / cell));
    const int64_t cy = static_cast<int64_t>(std::floor((m.p_y0[p] - m.p_y0[0]) / cell));
    return std::pair{cx, cy};
  };
  auto key = [](int64_t cx, int64_t cy) { return (cx << 32) ^ (cy & 0xffffffff); };
  for (int p = 0; p < m.np(); ++p) {
    auto [cx, cy] = cell_of(p);
    cells[key(cx, cy)].push_back(p);
  }
  Rng rng(c.seed ^ 0x5eedbea3ull);
  for (int i = 0; i < m.np(); ++i) {
    auto [cx, cy] = cell_of(i);
    std::vector<int> near;
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = cells.find(key(cx + dx, cy + dy));
        if (it == cells.end()) continue;
        for (int j : it->second)
          if (j > i) near.push_back(j);
      }
    std::sort(near.begin(), near.end());  // canonical build order: i ascending, then j ascending
    for (int j : near) {
      const double d = std::hypot(m.p_x0[j] - m.p_x0[i], m.p_y0[j] - m.p_y0[i]);
      if (std::abs(d - spacing) > tol) continue;
      const BeamType t = beam_type(m.p_type[i], m.p_type[j]);
      const Material& mat = c.materials[static_cast<int>(t)];
      const int b = m.add_beam(i, j, t, mat);
      if (mat.strength_scatter > 0) {
        // one uniform factor per beam scales both strengths: weak beams are weak in both modes
        const double f = 1.0 + mat.strength_scatter * rng.uniform(-1.0, 1.0);
        m.b_tensile[b] *= f;
        m.b_compressive[b] *= f;
      }
    }
  }
  m.finish();
}

Model build_specimen(const CaseSpec& c) {
  const SpecimenSpec& s = c.specimen;
  const double d = s.particle_diameter, r = 0.5 * d;
  const double row_pitch = 0.5 * std::sqrt(3.0) * d;
  const double eps = 1e-9 * d;
  if (s.width < 1.5 * d - eps)
    throw CaseError("specimen.width: " + fmt(s.width) + " m holds no second row of a hexagonal packing of " +
                    fmt(d) + " m discs; make it at least 1.5 x specimen.particle_diameter");
  const int rows = static_cast<int>(std::floor((s.height - d + eps) / row_pitch)) + 1;
  if (rows < 2)
    throw CaseError("specimen.height: " + fmt(s.height) + " m holds only one row of " + fmt(d) +
                    " m discs; make it at least " + fmt(d + row_pitch) + " m");

  // candidate sites, row by row; odd rows are shifted by one radius and stay inside the width
  std::vector<std::pair<double, double>> sites;
  for (int k = 0; k < rows; ++k) {
    const double y = r + k * row_pitch;
    for (double x = (k % 2 ? 2 * r : r); x + r <= s.width + eps; x += d) sites.emplace_back(x, y);
  }

  // voids: seeded, wholly inside the specimen, one particle of ligament between two voids
  Model m;
  m.name = c.name;
  m.thickness = s.thickness;
  Rng rng(c.seed);
  const double R = c.voids.radius;
  if (c.voids.count > 0) {
    if (2 * R >= s.width || 2 * R >= s.height)
      throw CaseError("defects.voids.radius: " + fmt(R) + " m does not fit inside the specimen; make it smaller than half of its width and height");
    const int attempts = 10000 * c.voids.count;
    for (int a = 0; a < attempts && static_cast<int>(m.void_x.size()) < c.voids.count; ++a) {
      const double vx = rng.uniform(R, s.width - R), vy = rng.uniform(R, s.height - R);
      bool clear = true;
      for (size_t v = 0; v < m.void_x.size(); ++v)
        if (std::hypot(vx - m.void_x[v], vy - m.void_y[v]) < 2 * R + d) clear = false;
      if (clear) {
        m.void_x.push_back(vx);
        m.void_y.push_back(vy);
        m.void_r.push_back(R);
      }
    }
    if (static_cast<int>(m.void_x.size()) < c.voids.count)
      throw CaseError("defects.voids.count: only " + std::to_string(m.void_x.size()) + " of " +
                      std::to_string(c.voids.count) + " voids of radius " + fmt(R) +
                      " m fit without touching; lower the count or the radius");
  }
  for (auto [x, y] : sites) {
    bool carved = false;
    for (size_t v = 0; v < m.void_x.size(); ++v)
      if (std::hypot(x - m.void_x[v], y - m.void_y[v]) < R) carved = true;
    if (!carved) m.add_particle(x, y, r, s.density, ParticleType::matrix);
  }
  m.origin_x = s.origin_x;
  m.origin_y = s.origin_y;
  m.voids_placed = static_cast<int>(m.void_x.size());
  if (m.np() == 0)
    throw CaseError("defects.voids: the voids remove every particle; lower defects.voids.count or radius");

  link_nearest_neighbours(m, c, d);

  m.left = m.bottom = INFINITY;
  m.right = m.top = -INFINITY;
  for (int p = 0; p < m.np(); ++p) {
    m.left = std::min(m.left, m.p_x0[p] - m.p_radius[p]);
    m.right = std::max(m.right, m.p_x0[p] + m.p_radius[p]);
    m.bottom = std::min(m.bottom, m.p_y0[p] - m.p_radius[p]);
    m.top = std::max(m.top, m.p_y0[p] + m.p_radius[p]);
  }
  // a void on the top or bottom row could lower the contact line; the platens sit on the extremes
  m.nominal_width = s.width;
  m.nominal_height = m.top - m.bottom;
  m.lattice_neighbours = 6;
  return m;
}

}  // namespace bp2d
