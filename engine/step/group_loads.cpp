// SPDX-License-Identifier: MIT
#include "engine/step/group_loads.h"

#include <algorithm>

#include "engine/setup/groups.h"

namespace bp2d {

void group_control(const CaseSpec& c, int& load, int& axis, double& sense) {
  const auto& loads = c.loading.groups;
  load = 0, axis = 1, sense = 1;
  auto moving = [](const GroupLoadSpec& l, int k) {
    return l.velocity_given[k] && std::any_of(l.velocity[k].v.begin(), l.velocity[k].v.end(), [](double v) { return v != 0; });
  };
  int pick = -1;
  for (size_t k = 0; k < loads.size() && pick < 0; ++k)
    if (!c.loading.control.empty() ? loads[k].group == c.loading.control : moving(loads[k], 0) || moving(loads[k], 1))
      pick = static_cast<int>(k);
  if (pick < 0) return;
  load = pick;
  const GroupLoadSpec& l = loads[pick];
  axis = moving(l, 1) || !moving(l, 0) ? 1 : 0;
  // the sense of motion: the sign of the velocity's largest value (or the force's)
  const TimeSeries& series = l.velocity_given[axis] ? l.velocity[axis] : l.force[axis];
  if (!series.v.empty()) {
    const double big = *std::max_element(series.v.begin(), series.v.end(), [](double a, double b) { return std::abs(a) < std::abs(b); });
    sense = big < 0 ? -1.0 : 1.0;
  }
}

GroupLoads::GroupLoads(const Model& m, const CaseSpec& c) : c_(c) {
  const std::vector<std::vector<int>> all = resolve_groups(m, c);
  for (const GroupLoadSpec& l : c.loading.groups) {
    const size_t g = static_cast<size_t>(
        std::find_if(c.groups.begin(), c.groups.end(), [&](const GroupSpec& s) { return s.name == l.group; }) - c.groups.begin());
    loads_.push_back(&l);
    members_.push_back(all[g]);
  }
  values_.assign(4 * loads_.size(), 0.0);
  travel_.assign(2 * loads_.size(), 0.0);
  group_control(c, control_, control_axis_, control_sense_);
}

void GroupLoads::apply_forces(State& s) const {
  for (size_t k = 0; k < loads_.size(); ++k) {
    const GroupLoadSpec& l = *loads_[k];
    const double share = 1.0 / static_cast<double>(members_[k].size());
    for (int a = 0; a < 2; ++a) {
      if (!l.force_given[a]) continue;
      const double f = l.force[a].at(s.time) * share;
      std::vector<double>& ext = a == 0 ? s.ext_fx : s.ext_fy;
      for (int p : members_[k]) ext[p] = f;
    }
  }
}

void GroupLoads::measure(State& s) {
  for (size_t k = 0; k < loads_.size(); ++k) {
    const GroupLoadSpec& l = *loads_[k];
    double* v = &values_[4 * k];
    for (int a = 0; a < 2; ++a) {
      const std::vector<double>& f = a == 0 ? s.fx : s.fy;
      const std::vector<double>& u = a == 0 ? s.ux : s.uy;
      double reaction = 0, mean = 0;
      // the grip holds its particles against the lattice: minus their net force (measure_grip_loads)
      if (l.velocity_given[a])
        for (int p : members_[k]) reaction -= f[p];
      else if (l.force_given[a])
        reaction = l.force[a].at(s.time);
      for (int p : members_[k]) mean += u[p];
      v[a] = reaction;
      v[2 + a] = mean / static_cast<double>(members_[k].size());
    }
  }
  if (!loads_.empty()) s.load = control_sense_ * values_[4 * control_ + control_axis_];
}

void GroupLoads::move(State& s, double dt, EnergyBudget& energy) {
  const double t_mid = s.time + 0.5 * dt;  // mid-step velocity, as for the platen
  for (size_t k = 0; k < loads_.size(); ++k) {
    const GroupLoadSpec& l = *loads_[k];
    const double* v = &values_[4 * k];
    for (int a = 0; a < 2; ++a) {
      std::vector<double>& u = a == 0 ? s.ux : s.uy;
      std::vector<double>& vel = a == 0 ? s.vx : s.vy;
      if (l.velocity_given[a]) {
        const double speed = l.velocity[a].at(t_mid);
        double& travel = travel_[2 * k + a];
        const double before = travel;
        travel += dt * speed;  // advance_platen's sum
        for (int p : members_[k]) u[p] = travel, vel[p] = speed;
        // every particle of the group moves alike: the work is the reaction times the travel
        energy.on_platen(v[a], travel - before);
      } else if (l.force_given[a]) {
        double mean = 0;
        for (int p : members_[k]) mean += u[p];
        mean /= static_cast<double>(members_[k].size());
        energy.on_platen(v[a], mean - v[2 + a]);
      }
    }
    if (l.hold_rotation)
      for (int p : members_[k]) s.theta[p] = 0, s.omega[p] = 0;
  }
}

}  // namespace bp2d
