// SPDX-License-Identifier: MIT
// Acoustic emission (events.csv, summary.json's b_value): beam breaks clustered into events in
// space and time, as in the Hazzard-Young / Hazzard-Damjanac approach YADE's JCFpm uses. A break
// joins the open event whose centroid is within kJoinDiameters particle diameters, if that
// event's last break is at most kJoinSteps steps old; else it opens a new event. An event closes
// once kJoinSteps steps pass without a break joining it. Its energy is its breaks' released
// energy (engine/energy.h); its magnitude the Gutenberg-Richter energy magnitude
// M = (log10 E[J] - 4.8) / 1.5. The b-value is Aki's maximum-likelihood estimate over the
// events' magnitudes, b = log10(e) / (mean M - M_min).
#pragma once

#include <cstdint>
#include <vector>

#include "engine/checkpoint.h"

namespace bp2d {

// 3 diameters: the breaks of one crack front, not of two cracks a ligament apart; 10 steps at
// the cube's 1 us: a shear wave (~1.7 km/s in the lattice) crosses 3 diameters in about 9 us
inline constexpr double kJoinDiameters = 3;
inline constexpr int64_t kJoinSteps = 10;
// fewer events and the b-value is not estimated (its standard error b / sqrt(n) would be 30 %)
inline constexpr int kMinEventsForB = 10;

struct Break {
  int64_t step;
  double x, y;       // midpoint, world frame [m]
  double energy;     // released [J]
  bool tension;      // the mode
};

struct AeEvent {
  int64_t id = 0, first_step = 0, last_step = 0;
  double time_s = 0;         // of the first break [s]
  double sx = 0, sy = 0;     // sums of the breaks' positions [m]
  int breaks = 0, tension_breaks = 0;
  double energy = 0;         // [J]
  double x() const { return sx / breaks; }
  double y() const { return sy / breaks; }
  double magnitude() const;
  const char* mode() const { return 2 * tension_breaks >= breaks ? "tension" : "compression"; }
};

double energy_magnitude(double energy_J);
// Aki's estimate; 0 when fewer than kMinEventsForB magnitudes or all equal
double b_value(const std::vector<double>& magnitudes);

class EventClusterer {
 public:
  explicit EventClusterer(double diameter) : join_radius_(kJoinDiameters * diameter) {}
  // The breaks of one step (in break order), then the events this step closes, in id order.
  void add(const std::vector<Break>& breaks, double time_s);
  std::vector<AeEvent> close_before(int64_t step);  // events whose last break is older than step - kJoinSteps
  std::vector<AeEvent> close_all();
  const std::vector<double>& magnitudes() const { return magnitudes_; }  // of the closed events
  int64_t events_closed() const { return static_cast<int64_t>(magnitudes_.size()); }
  void save(ByteWriter& w) const;
  void restore(ByteReader& r);

 private:
  double join_radius_;
  int64_t next_id_ = 0;
  std::vector<AeEvent> open_;
  std::vector<double> magnitudes_;
};

}  // namespace bp2d
