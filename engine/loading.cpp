// SPDX-License-Identifier: MIT
#include "engine/loading.h"

namespace bp2d {

double platen_velocity(const LoadingSpec& l, double t) {
  if (l.ramp_time > 0 && t < l.ramp_time) return l.velocity * t / l.ramp_time;
  return l.velocity;
}

void advance_platen(const LoadingSpec& l, State& s, double dt) {
  // mid-step velocity, as for the particles
  s.platen_velocity = platen_velocity(l, s.time + 0.5 * dt);
  s.platen_displacement += dt * s.platen_velocity;
}

}  // namespace bp2d
