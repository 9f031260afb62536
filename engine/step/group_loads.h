// SPDX-License-Identifier: MIT
// The loads on boundary groups (loading.groups, engine/setup/groups.h), applied in the step where
// the tension test applies its grips: the forces before the force pass, the reactions after it
// (as measure_grip_loads), the prescribed motion after the integration (as move_grips). A
// prescribed velocity component moves every particle of the group by dt v(t + dt/2), the
// platen's own mid-step rule, so that groups with the tension test's grips and speed reproduce
// its run; that component's degree of freedom is held in Model::p_fixed, and its reaction is
// minus the lattice's net force on the group. A force is shared equally by the group's
// particles; its reaction is the force itself. A free component reacts nothing.
#pragma once

#include <vector>

#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/setup/case.h"
#include "engine/step/energy.h"

namespace bp2d {

class GroupLoads {
 public:
  GroupLoads(const Model& m, const CaseSpec& c);
  // the forces of the force-loaded groups at the state's time, into State::ext_fx / ext_fy
  void apply_forces(State& s) const;
  // after the force pass: each loaded group's reaction and mean displacement; s.load becomes the
  // control group's reaction along its axis, in its sense of motion
  void measure(State& s);
  // after the integration: the prescribed components moved on, and the loads' work booked
  void move(State& s, double dt, EnergyBudget& energy);
  // curve.csv's group columns: per loaded group fx, fy [N], ux, uy [m] of the last force pass
  const std::vector<double>& values() const { return values_; }
  std::vector<double>& values() { return values_; }
  // the prescribed components' travel so far, 2 per loaded group [m] (the platen's own
  // displacement, for the groups: the particles are set to it, as move_grips sets the grips)
  std::vector<double>& travel() { return travel_; }

 private:
  const CaseSpec& c_;
  std::vector<const GroupLoadSpec*> loads_;
  std::vector<std::vector<int>> members_;  // of each load's group
  std::vector<double> values_;             // 4 per load
  std::vector<double> travel_;             // 2 per load
  int control_ = 0, control_axis_ = 1;
  double control_sense_ = 1;
};

// The control group of loading.groups: loading.control, else the first (by name) whose prescribed
// velocity is not zero throughout, else the first; its axis (y unless only x moves) and sense.
void group_control(const CaseSpec& c, int& load, int& axis, double& sense);

}  // namespace bp2d
