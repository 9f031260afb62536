// SPDX-License-Identifier: MIT
#include "engine/run/step_estimate.h"

#include <cmath>

#include "engine/step/loading.h"

namespace bp2d {

int64_t expected_steps(const CaseSpec& c, double dt) {
  const LoadingSpec& l = c.loading;
  const double travel = loading_travel(l);  // a history's legs, reversals included
  // the ramp covers v t_r / 2; past it the platen moves at v
  double t;
  const double ramp_travel = 0.5 * l.velocity * l.ramp_time;
  if (l.ramp_time > 0 && travel <= ramp_travel)
    t = std::sqrt(2 * travel * l.ramp_time / l.velocity);
  else
    t = l.ramp_time + (travel - ramp_travel) / l.velocity;
  const double steps = std::ceil(t / dt);
  if (!(steps < static_cast<double>(c.solver.max_steps))) return c.solver.max_steps;
  return static_cast<int64_t>(steps);
}

}  // namespace bp2d
