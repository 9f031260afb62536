// SPDX-License-Identifier: MIT
#include "engine/setup/lab_tests.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace bp2d {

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

namespace {

// the particle of `row` nearest to x
int nearest_in(const Model& m, const std::vector<int>& row, double x) {
  int best = -1;
  for (int p : row)
    if (best < 0 || std::abs(m.p_x0[p] - x) < std::abs(m.p_x0[best] - x)) best = p;
  return best;
}

// Whether no other particle lies beyond p (above it for sense +1, below for -1) within its
// column: one whose centre is nearer p's in x than half their diameters' sum (by more than a
// millionth of a radius: a hexagonal row's neighbours half a diameter off are not beneath).
bool outermost_in_column(const Model& m, int p, int sense) {
  for (int q = 0; q < m.np(); ++q)
    if (q != p && (m.p_y0[q] - m.p_y0[p]) * sense > 0 &&
        std::abs(m.p_x0[q] - m.p_x0[p]) < 0.5 * (m.p_radius[p] + m.p_radius[q]) * (1 - 1e-6))
      return false;
  return true;
}

// Bearing strips: the particles under each strip (centre within half_width of the loaded
// diameter, the outermost of their column) held to their platen in y, free to slide and turn (a
// compliant plywood strip: it spreads the platen's load over its width and carries no shear), as
// the grips of bending's loading point; the top strip moves with the platen.
void bearing_strips(Model& m, double cx, double half_width) {
  m.grip_bottom.clear();
  m.grip_top.clear();
  for (int p = 0; p < m.np(); ++p) {
    if (std::abs(m.p_x0[p] - cx) > half_width + 1e-9 * m.p_radius[p]) continue;
    if (outermost_in_column(m, p, 1)) m.grip_top.push_back(p), m.p_fixed[p] |= kFixY;
    else if (outermost_in_column(m, p, -1)) m.grip_bottom.push_back(p), m.p_fixed[p] |= kFixY;
  }
  m.grip_sense = -1;
}

// A support plate's centre: its particles' rest mean x (the lever arms are taken about it).
double plate_centre(const Model& m, const std::vector<int32_t>& plate) {
  double xc = 0;
  for (int p : plate) xc += m.p_x0[p];
  return xc / double(plate.size());
}

}  // namespace

double bending_span(const CaseSpec& c) {
  return c.loading.span > 0 ? c.loading.span : c.specimen.width - 2 * c.specimen.particle_diameter;
}

void finish_test_specimen(Model& m, const CaseSpec& c) {
  m.lateral_columns = c.loading.test == TestType::biaxial;
  if (c.loading.test == TestType::brazilian) {
    const Disc disc = brazilian_disc(c);
    m.nominal_width = 0.5 * std::numbers::pi * disc.diameter;
    if (c.loading.bearing_strip_width > 0) bearing_strips(m, disc.cx, 0.5 * c.loading.bearing_strip_width);
    return;
  }
  if (c.loading.test != TestType::tension && c.loading.test != TestType::bending) return;
  // the end rows: particles whose edge is within a quarter radius of the lowest and highest
  // edge (by the edge, not the centre: a random packing's discs of several sizes all touch the
  // specimen's edge, and by the centre only the smallest few were glued); the gauge runs between
  // the lowest and highest centre
  double y_low = INFINITY, y_high = -INFINITY, r_min = INFINITY, edge_low = INFINITY, edge_high = -INFINITY;
  for (int p = 0; p < m.np(); ++p) {
    y_low = std::min(y_low, m.p_y0[p]), y_high = std::max(y_high, m.p_y0[p]), r_min = std::min(r_min, m.p_radius[p]);
    edge_low = std::min(edge_low, m.p_y0[p] - m.p_radius[p]), edge_high = std::max(edge_high, m.p_y0[p] + m.p_radius[p]);
  }
  std::vector<int> bottom, top;
  for (int p = 0; p < m.np(); ++p) {
    if (m.p_y0[p] - m.p_radius[p] <= edge_low + 0.25 * r_min) bottom.push_back(p);
    else if (m.p_y0[p] + m.p_radius[p] >= edge_high - 0.25 * r_min) top.push_back(p);
  }
  m.grip_bottom.clear();
  m.grip_top.clear();
  if (c.loading.test == TestType::tension) {
    m.grip_bottom.assign(bottom.begin(), bottom.end());
    m.grip_top.assign(top.begin(), top.end());
    for (int p : bottom) m.p_fixed[p] = kFixX | kFixY | kFixTheta;
    for (int p : top) m.p_fixed[p] = kFixX | kFixY | kFixTheta;
    m.grip_sense = 1;
    // the strain's gauge: the glued rows' centres
    m.nominal_height = y_high - y_low;
    return;
  }
  // bending: a pin and a roller under the bottom row, the loading point on the top row's middle
  // particle pushed down (free to slide and turn, as a frictionless knife edge: held in x with
  // the pin it made the beam an arch, deflecting 24 % less than Timoshenko)
  const double mid = 0.5 * c.specimen.width, half_span = 0.5 * bending_span(c);
  const int pin = nearest_in(m, bottom, mid - half_span), roller = nearest_in(m, bottom, mid + half_span);
  const int load = nearest_in(m, top, mid);
  m.p_fixed[pin] = kFixX | kFixY;
  m.p_fixed[roller] = kFixY;
  m.p_fixed[load] = kFixY;
  m.grip_bottom = {pin, roller};
  m.grip_top = {load};
  m.grip_sense = -1;
  // bearing plates (loading.bearing_strip_width), so that no single disc (on a random packing
  // perhaps a small one with few beams) carries a whole reaction: the loading point the top row's
  // particles within half the width of the mid-span, pushed down together; each support the
  // bottom row's within half the width of its place, a rigid plate that turns about its centre
  // (rock_support_plates; plates held flat clamp the beam's ends: the mid-span deflection 14 %
  // under Timoshenko's on 15 mm plates), the pin's particles held in x too (all at one height:
  // the plate still turns, and no arch)
  if (c.loading.bearing_strip_width > 0) {
    const double hw = 0.5 * c.loading.bearing_strip_width;
    // the row's particles within hw of x, and at least the two nearest (a plate on one disc, on a
    // random packing perhaps a small one of two beams, was a knife edge that broke loose)
    auto gather = [&](const std::vector<int>& row, double x, int one, std::vector<int32_t>& out) {
      std::vector<int> near(row);
      std::stable_sort(near.begin(), near.end(),
                       [&](int a, int b) { return std::abs(m.p_x0[a] - x) < std::abs(m.p_x0[b] - x); });
      for (size_t k = 0; k < near.size(); ++k)
        if (near[k] != one && (std::abs(m.p_x0[near[k]] - x) <= hw || out.size() < 2))
          m.p_fixed[near[k]] |= kFixY, out.push_back(near[k]);
    };
    gather(top, mid, load, m.grip_top);
    std::vector<int32_t> pins{pin}, rollers{roller};
    gather(bottom, mid - half_span, pin, pins);
    gather(bottom, mid + half_span, roller, rollers);
    for (int p : pins) m.p_fixed[p] |= kFixX;  // the whole pin: its one disc alone (perhaps on one beam) let the beam slide off
    m.support_plates = {pins, rollers};
    m.grip_bottom = pins;
    m.grip_bottom.insert(m.grip_bottom.end(), rollers.begin(), rollers.end());
  }
  // CMOD: the bottom particles a diameter either side of the mid-span (across a notch there)
  m.cmod_left = nearest_in(m, bottom, mid - c.specimen.particle_diameter);
  m.cmod_right = nearest_in(m, bottom, mid + c.specimen.particle_diameter);
  // the stress is the flexural one 3 P L / (2 t h^2) over the full depth h
  auto centre = [&](int one, size_t k) { return m.support_plates.empty() ? m.p_x0[one] : plate_centre(m, m.support_plates[k]); };
  const double L = centre(roller, 1) - centre(pin, 0), h = m.top - m.bottom;
  m.span_used = L;
  m.nominal_width = 2 * h * h / (3 * L);
}

void move_grips(const Model& m, State& s) {
  const double sense = m.grip_sense;
  for (int p : m.grip_top) {
    s.uy[p] = sense * s.platen_displacement, s.vy[p] = sense * s.platen_velocity;
    if (m.p_fixed[p] & kFixX) s.ux[p] = 0, s.vx[p] = 0;
    if (m.p_fixed[p] & kFixTheta) s.theta[p] = 0, s.omega[p] = 0;
  }
}

void support_plate_moments(const Model& m, const State& s, std::vector<double>& moments) {
  moments.assign(m.support_plates.size(), 0.0);
  for (size_t k = 0; k < m.support_plates.size(); ++k) {
    const double xc = plate_centre(m, m.support_plates[k]);
    for (int p : m.support_plates[k]) moments[k] += s.fy[p] * (m.p_x0[p] - xc);
  }
}

double rock_support_plates(const Model& m, State& s, double dt, const std::vector<double>& moments, DampingKind kind,
                           double damping) {
  double power = 0;
  for (size_t k = 0; k < m.support_plates.size(); ++k) {
    // the plate's tilt and spin read back from its particles (their uy, vy are the plate's:
    // nothing else to checkpoint); the integration has already moved them by dt vy
    const std::vector<int32_t>& plate = m.support_plates[k];
    const double xc = plate_centre(m, plate);
    double I = 0, xx = 0, theta = 0, omega = 0;
    for (int p : plate) {
      const double r = m.p_x0[p] - xc;
      I += m.p_mass[p] * r * r, xx += r * r, theta += s.uy[p] * r, omega += s.vy[p] * r;
    }
    if (!(I > 0)) continue;  // one particle: a knife edge, nothing to turn
    omega /= xx, theta /= xx;
    // damped as the particles are (the integrator's rule on the moment): undamped, the plate
    // rang for the whole run and wore its beams down the slower the loading
    const double M = moments[k], h = 0.5 * dt;
    double Md = M;
    if (kind == DampingKind::local) Md -= damping * std::abs(M) * ((omega + h * M / I > 0) - (omega + h * M / I < 0));
    else if (kind == DampingKind::viscous) Md -= damping * I * omega;
    const double spin = dt * Md / I;  // the integrator's rule: the speed, then the position
    const double omega1 = omega + spin;
    power += (Md - M) * (omega1 - h * Md / I);  // as the integrator books its damping
    theta += dt * spin;
    for (int p : plate) {
      const double r = m.p_x0[p] - xc;
      s.uy[p] = theta * r, s.vy[p] = omega1 * r;
    }
  }
  return power;
}

void measure_grip_loads(const Model& m, State& s) {
  if (m.grip_top.empty()) return;
  // the grip holds its particles against the lattice: minus their net force, in the loading sense
  double top = 0, bottom = 0;
  for (int p : m.grip_top) top -= m.grip_sense * s.fy[p];
  for (int p : m.grip_bottom) bottom += m.grip_sense * s.fy[p];
  // the Brazilian strips' grips carry the load with the platens' contacts (which touch the disc
  // wherever it bulges past the strips); the other grips' tests have no platens (their loads 0)
  s.load = s.load == 0 ? top : s.load + top;
  s.load_bottom = s.load_bottom == 0 ? bottom : s.load_bottom + bottom;
}

double current_height(const Model& m, const State& s) { return (m.top - m.bottom) - s.platen_displacement; }

double lateral_target(const Model& m, const LoadingSpec& l, const State& s) {
  if (l.lateral_ratio >= 0) return l.lateral_ratio * std::max(0.0, s.load / (m.nominal_width * m.thickness));
  return l.lateral_pressure;
}

double lateral_stress(const Model& m, const State& s) {
  return 0.5 * (s.side_load[0] + s.side_load[1]) / (current_height(m, s) * m.thickness);
}

double lateral_strain(const Model& m, const State& s) {
  return (s.side_advance[0] + s.side_advance[1]) / (m.right - m.left);
}

// How far wall w (0 left, 1 right) may advance before it touches a particle [m]: where the wall
// exerts nothing. A wall that retreats past it only loses its contacts.
double free_advance(const Model& m, const State& s, int w) {
  double clear = INFINITY;
  for (int p = 0; p < m.np(); ++p) {
    const double x = m.p_x0[p] + s.ux[p];
    clear = std::min(clear, w == 0 ? x - m.p_radius[p] - m.left : m.right - x - m.p_radius[p]);
  }
  return clear;
}

void servo_side_walls(const Model& m, const LoadingSpec& l, double contact_stiffness, double cap, double dt, State& s) {
  const double stress = lateral_target(m, l, s);
  const double target = stress * current_height(m, s) * m.thickness;
  for (int w = 0; w < 2; ++w) {
    const double before = s.side_advance[w], free = free_advance(m, s, w);
    double advance;
    if (!(stress > 0)) {
      // nothing to hold: the wall follows the specimen's outermost particle, touching it without
      // pushing (a capped, lagging retreat confined a dilating broken specimen: issue 27); a
      // millionth of its radius clear, else a rounding-sized overlap let the dashpot push
      double r_min = INFINITY;
      for (double r : m.p_radius) r_min = std::min(r_min, r);
      advance = free - 1e-6 * r_min;
    } else {
      // the move that would close kServoFraction of the force error on the wall's contacts alone;
      // capped inwards only (the first touch), out as fast as the specimen dilates, but not past
      // where the wall would leave its last contact
      const double stiffness = contact_stiffness * std::max(1, s.side_contacts[w]);
      const double move = std::min(kServoFraction * (target - s.side_load[w]) / stiffness, cap);
      advance = before + move;
      if (move < 0) advance = std::max(advance, std::min(before, free));
    }
    s.side_advance[w] = advance;
    s.side_velocity[w] = (advance - before) / dt;
  }
}

double cmod(const Model& m, const State& s) {
  if (m.cmod_left < 0) return 0;
  return s.ux[m.cmod_right] - s.ux[m.cmod_left];
}

}  // namespace bp2d
