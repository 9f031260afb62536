// SPDX-License-Identifier: MIT
#include "engine/step/loading.h"

#include <cmath>

namespace bp2d {

double platen_velocity(const LoadingSpec& l, double t) {
  if (l.ramp_time > 0 && t < l.ramp_time) return l.velocity * t / l.ramp_time;
  return l.velocity;
}

void advance_platen(const LoadingSpec& l, State& s, double dt) {
  // mid-step velocity, as for the particles
  const double speed = platen_velocity(l, s.time + 0.5 * dt);
  if (l.history.empty()) {
    s.platen_velocity = speed;
    s.platen_displacement += dt * speed;
    s.platen_travel += dt * speed;
    return;
  }
  if (history_done(l, s)) {
    s.platen_velocity = 0;
    return;
  }
  const double target = l.history[s.history_leg];
  const double sense = target >= s.platen_displacement ? 1.0 : -1.0;
  double next = s.platen_displacement + dt * sense * speed;
  // land on the target exactly (the step's velocity shortened to reach it), then turn
  if ((next - target) * sense >= 0) next = target, ++s.history_leg;
  s.platen_velocity = (next - s.platen_displacement) / dt;
  s.platen_travel += std::abs(next - s.platen_displacement);
  s.platen_displacement = next;
}

double loading_travel(const LoadingSpec& l) {
  if (l.history.empty()) return l.max_displacement;
  double travel = 0, at = 0;
  for (double target : l.history) travel += std::abs(target - at), at = target;
  return travel;
}

double loading_progress(const LoadingSpec& l, const State& s) {
  if (l.history.empty()) return s.platen_displacement;
  return s.platen_travel / loading_travel(l) * l.max_displacement;
}

bool history_done(const LoadingSpec& l, const State& s) {
  return !l.history.empty() && s.history_leg >= static_cast<int32_t>(l.history.size());
}

}  // namespace bp2d
