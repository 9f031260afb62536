// SPDX-License-Identifier: MIT
#include "engine/step/loading.h"

#include <cmath>

#include "engine/core/text.h"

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

void check_platen_travel(const CaseSpec& c, double dt) {
  // 1 % of a diameter per step already pushes the platen deeper than a contact's elastic overlap
  // at the specimen's strength in one step (0.6 % of a diameter for Table 1); 100 steps is the
  // least that can show a load ramp
  constexpr double kMaxTravelPerStep = 0.01;
  constexpr double kMinSteps = 100;
  // the smallest disc's diameter (a random packing's spread below the mean)
  const double spread = c.specimen.packing == PackingType::random ? c.specimen.diameter_spread : 0.0;
  const double d = c.specimen.particle_diameter * (1 - spread), per_step = c.loading.velocity * dt;
  if (per_step > kMaxTravelPerStep * d)
    throw CaseError("loading.velocity: " + fmt(c.loading.velocity) + " m/s moves the platen " + fmt(per_step / d) +
                    " of a particle diameter per step (dt = " + fmt(dt) + " s); make it at most " +
                    fmt(kMaxTravelPerStep * d / dt) + " m/s (0.01 of a diameter per step)");
  const double steps = c.loading.max_displacement / per_step + c.loading.ramp_time / dt;
  if (steps < kMinSteps)
    throw CaseError("loading.velocity: the platen reaches loading.max_displacement in " + fmt(std::ceil(steps)) +
                    " steps (dt = " + fmt(dt) + " s); lower the velocity or raise loading.max_displacement so that it "
                    "takes at least 100");
}

}  // namespace bp2d
