// SPDX-License-Identifier: MIT
#include "engine/lab_tests.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace bp2d {

const char* to_string(TestType t) {
  switch (t) {
    case TestType::compression: return "compression";
    case TestType::tension: return "tension";
    case TestType::brazilian: return "brazilian";
  }
  return "?";
}

Disc brazilian_disc(const CaseSpec& c) {
  const SpecimenSpec& s = c.specimen;
  const double side = std::min(s.width, s.height);
  if (s.packing != PackingType::hexagonal) return {0.5 * s.width, 0.5 * s.height, side};
  // Hexagonal rows: poles on one particle each, so that each platen first bears on one disc
  // (the closed form's line load) and not on a flat row a third of the diameter wide, which
  // lowers the centre stress by a third. Poles on rows of the same parity (the same column),
  // an even number of row pitches apart, the largest such disc that fits, centred.
  const double d = s.particle_diameter, r = 0.5 * d, pitch = 0.5 * std::sqrt(3.0) * d;
  const int rows = static_cast<int>(std::floor((s.height - d + 1e-9 * d) / pitch)) + 1;
  int n = static_cast<int>(std::floor((side - d + 1e-9 * d) / pitch));
  n -= n % 2;
  n = std::min(n, (rows - 1) - (rows - 1) % 2);
  if (n < 2) return {0.5 * s.width, 0.5 * s.height, side};
  const int k_bottom = (rows - 1 - n) / 2;
  // even rows hold discs at r + j d, odd rows at d + j d: the column nearest the middle
  const double first = k_bottom % 2 ? d : r;
  const double cx = first + std::round((0.5 * s.width - first) / d) * d;
  return {cx, r + (k_bottom + 0.5 * n) * pitch, n * pitch + d};
}

bool in_test_shape(const CaseSpec& c, double x, double y, double r) {
  if (c.loading.test != TestType::brazilian) return true;
  const Disc d = brazilian_disc(c);
  // a particle wholly inside, to a millionth of its radius (the poles' discs touch the circle)
  return std::hypot(x - d.cx, y - d.cy) + r <= 0.5 * d.diameter + 1e-6 * r;
}

void finish_test_specimen(Model& m, const CaseSpec& c) {
  if (c.loading.test == TestType::brazilian) {
    m.nominal_width = 0.5 * std::numbers::pi * brazilian_disc(c).diameter;
    return;
  }
  if (c.loading.test != TestType::tension) return;
  // the end rows: centres within a quarter radius of the lowest and highest centre
  double y_low = INFINITY, y_high = -INFINITY, r_min = INFINITY;
  for (int p = 0; p < m.np(); ++p)
    y_low = std::min(y_low, m.p_y0[p]), y_high = std::max(y_high, m.p_y0[p]), r_min = std::min(r_min, m.p_radius[p]);
  m.grip_bottom.clear();
  m.grip_top.clear();
  for (int p = 0; p < m.np(); ++p) {
    if (m.p_y0[p] <= y_low + 0.25 * r_min) m.grip_bottom.push_back(p);
    else if (m.p_y0[p] >= y_high - 0.25 * r_min) m.grip_top.push_back(p);
    else continue;
    m.p_fixed[p] = kFixX | kFixY | kFixTheta;
  }
  // the strain's gauge: the glued rows' centres
  m.nominal_height = y_high - y_low;
}

void move_grips(const Model& m, State& s) {
  for (int p : m.grip_top) {
    s.ux[p] = 0, s.uy[p] = s.platen_displacement, s.theta[p] = 0;
    s.vx[p] = 0, s.vy[p] = s.platen_velocity, s.omega[p] = 0;
  }
}

void measure_grip_loads(const Model& m, State& s) {
  if (m.grip_top.empty()) return;
  // the grip holds the row against the lattice's pull: minus the row's net force
  double top = 0, bottom = 0;
  for (int p : m.grip_top) top -= s.fy[p];
  for (int p : m.grip_bottom) bottom += s.fy[p];
  s.load = top;
  s.load_bottom = bottom;
}

}  // namespace bp2d
