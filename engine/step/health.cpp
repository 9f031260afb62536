// SPDX-License-Identifier: MIT
#include "engine/step/health.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <utility>
#include <vector>

namespace bp2d {

HealthLimits health_limits(const Model& m, double loading_velocity) {
  HealthLimits h;
  // a chain of the stiffest beam and the lightest particle: c = l sqrt(k / m)
  double c2 = 0;
  for (int b = 0; b < m.nb(); ++b) {
    const double mass = std::min(m.p_mass[m.b_i[b]], m.p_mass[m.b_j[b]]);
    c2 = std::max(c2, m.beam_alpha(b) * m.beam_length(b) * m.beam_length(b) / mass);
  }
  h.max_speed = c2 > 0 ? std::sqrt(c2) : INFINITY;
  double mass = 0;
  for (double p : m.p_mass) mass += p;
  h.energy_floor = 0.5 * mass * loading_velocity * loading_velocity + 1e-12;
  return h;
}

std::string check_health(const Model& m, const State& s, const std::vector<MotionScan>& scan, int block,
                         const ContactStats& contacts, const HealthLimits& limits, double work_in) {
  char why[640];
  const long long step = static_cast<long long>(s.step);
  const double v2max = limits.max_speed * limits.max_speed;
  // the particles to look at one by one, in particle order: the scan's suspect blocks, the grips
  std::vector<std::pair<int, int>> ranges;
  double ke = 0;
  for (size_t k = 0; k < scan.size(); ++k) {
    ke += scan[k].kinetic;
    if (scan[k].suspect) ranges.push_back({static_cast<int>(k) * block, std::min(m.np(), static_cast<int>(k + 1) * block)});
  }
  for (int p : m.grip_top) ranges.push_back({p, p + 1});
  std::sort(ranges.begin(), ranges.end());
  for (const auto& [first, last] : ranges)
    for (int p = first; p < last; ++p) {
      const double v2 = s.vx[p] * s.vx[p] + s.vy[p] * s.vy[p];
      if (!std::isfinite(s.ux[p] + s.uy[p] + s.theta[p] + v2 + s.omega[p])) {
        std::snprintf(why, sizeof why, "failed: non-finite state at step %lld (particle %d); lower solver.dt", step, p);
        return why;
      }
      if (v2 > v2max) {
        std::snprintf(why, sizeof why,
                      "failed: particle %d moves at %.3g m/s at step %lld, faster than the lattice's wave speed "
                      "%.3g m/s (blow-up); lower solver.dt",
                      p, std::sqrt(v2), step, limits.max_speed);
        return why;
      }
    }
  if (contacts.missed) {
    // the audit's brute-force search in double found an overlap Box2D did not report: its force is
    // missing from this step, so nothing after it can be trusted
    const char* what_to_do =
        "a missed contact, found by the audit in double. It is a bp2d bug (report it with this case.json), or for "
        "a specimen over some 2e5 particles across Box2D's float32 precision (raise contact.skin); lowering "
        "solver.dt will not help";
    if (contacts.missed_b < 0)
      std::snprintf(why, sizeof why,
                    "failed: particle %d overlaps the %s by %.3g%% of its radius at step %lld, but the contact "
                    "list (built from Box2D's tree) held no such contact: %s",
                    contacts.missed_a, contacts.missed_wall, 100 * contacts.missed_overlap, step, what_to_do);
    else
      std::snprintf(why, sizeof why,
                    "failed: particles %d and %d overlap by %.3g%% of a radius at step %lld, but the contact "
                    "list (built from Box2D's tree) held no such contact: %s",
                    contacts.missed_a, contacts.missed_b, 100 * contacts.missed_overlap, step, what_to_do);
    return why;
  }
  if (contacts.max_overlap > limits.max_overlap) {
    std::snprintf(why, sizeof why,
                  "failed: particles %d and %d overlap by %.0f%% of a radius at step %lld (blow-up or a far too soft "
                  "contact); lower solver.dt or raise contact.normal_stiffness",
                  contacts.max_overlap_a, contacts.max_overlap_b, 100 * contacts.max_overlap, step);
    return why;
  }
  if (ke > limits.energy_factor * (work_in + limits.energy_floor)) {
    std::snprintf(why, sizeof why,
                  "failed: kinetic energy %.3g J at step %lld exceeds the work put in by the platens (%.3g J): "
                  "energy is being created (blow-up); lower solver.dt",
                  ke, step, work_in);
    return why;
  }
  return {};
}

std::string check_energy_balance(const EnergyRow& e, const HealthLimits& limits, int64_t step, double dt,
                                 double dt_limit, double dt_granular) {
  if (!e.valid) return {};
  const double residual = e.residual();
  if (std::abs(residual) <= limits.energy_balance * (std::abs(e.work) + limits.energy_floor)) return {};
  char fix[256];
  if (dt > dt_limit)
    std::snprintf(fix, sizeof fix, "lower solver.dt: %.3g s is over the stability limit %.3g s", dt, dt_limit);
  else
    std::snprintf(fix, sizeof fix,
                  "most likely the contacts of a crushed packing held together; lower solver.dt below the "
                  "all-contacts bound %.3g s",
                  dt_granular);
  char why[640];
  std::snprintf(why, sizeof why,
                "failed: the energy budget does not close at step %lld: work put in %.3g J, residual %.3g J "
                "(dashpots %.3g J, damping %.3g J, friction %.3g J): the explicit scheme is unstable (blow-up); %s",
                static_cast<long long>(step), e.work, residual, e.dashpot, e.damping, e.friction, fix);
  return why;
}

}  // namespace bp2d
