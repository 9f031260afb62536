// SPDX-License-Identifier: MIT
// The time left of a run from its recent rate: steps/s weighted exponentially over the last few
// seconds of wall time. A run slows once it fractures (contacts, loose particles: a 0.3 m cube
// took 127 s where its first 100 steps said 45 s), so the rate of the first steps is not the
// rate of the rest.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>

namespace bp2d {

class RateEstimate {
 public:
  // the weight of a sample decays by 1/e over `time_constant_s` of wall time [s]
  explicit RateEstimate(double time_constant_s = 5) : tau_(time_constant_s) {}

  // the counter (steps) at wall time `wall_s` [s], both cumulative; the first sample only starts
  // the clock
  void sample(double wall_s, int64_t steps) {
    if (samples_++ == 0) {
      last_wall_ = wall_s, last_steps_ = steps;
      return;
    }
    const double dt = wall_s - last_wall_;
    if (!(dt > 0)) return;
    const double now = static_cast<double>(steps - last_steps_) / dt;
    // an interval as long as the time constant counts 1 - 1/e of the whole
    const double a = 1 - std::exp(-dt / tau_);
    rate_ = rate_ > 0 ? rate_ + a * (now - rate_) : now;
    last_wall_ = wall_s, last_steps_ = steps;
  }

  // steps/s; 0 before a second sample
  double rate() const { return rate_; }
  // wall time left for `steps_left` more steps at the recent rate [s]; -1 before a rate
  double seconds_left(double steps_left) const { return rate_ > 0 ? std::max(0.0, steps_left) / rate_ : -1; }

 private:
  double tau_;
  int samples_ = 0;
  double last_wall_ = 0;
  int64_t last_steps_ = 0;
  double rate_ = 0;
};

}  // namespace bp2d
