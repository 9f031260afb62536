// SPDX-License-Identifier: MIT
// Boundary groups (issue 28): named particle sets (`groups`), picked by region (a box, a
// polygon, a circle: the particles whose centre lies inside) or by a side of the specimen
// ("top", "bottom", "left", "right": the particles whose edge lies within `within` of that side
// of the lattice; by default a quarter of the smallest radius, the tension grips' own rule), and
// the loads on them (`loading.groups`, loading.test "groups"): per group, a prescribed velocity
// per component (or free), a force shared equally by its particles, the rotation held or free,
// each constant or a piecewise-linear time history (engine/step/group_loads.h).
#pragma once

#include <string>
#include <vector>

#include "engine/core/model.h"
#include "engine/setup/shape.h"

namespace bp2d {

struct CaseSpec;

enum class GroupSelect { box, polygon, circle, edge, tag };
enum class GroupEdge { top, bottom, left, right };

struct GroupSpec {
  std::string name;
  GroupSelect select = GroupSelect::box;
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // box [m]
  double cx = 0, cy = 0, r = 0;           // circle [m]
  ShapePolygon polygon;                   // [m]
  GroupEdge edge = GroupEdge::top;
  int32_t tag = 0;                        // tag: an imported packing's tag column
  double within = -1;                     // edge: distance from the side [m]; < 0: a quarter of the smallest radius
  bool operator==(const GroupSpec&) const = default;
};

// A value constant or piecewise linear in time: [[t, v], ...], held at its ends [s, unit].
struct TimeSeries {
  std::vector<double> t, v;  // one point: a constant
  double at(double time) const;
  double last() const { return v.back(); }
  bool operator==(const TimeSeries&) const = default;
};

struct GroupLoadSpec {
  std::string group;          // a name of `groups`
  bool velocity_given[2] = {false, false};  // per component: prescribed (else free)
  TimeSeries velocity[2];     // [m/s]
  bool force_given[2] = {false, false};
  TimeSeries force[2];        // on the group, shared equally by its particles [N]
  bool hold_rotation = false; // "rotation": "held" / "free"
  bool operator==(const GroupLoadSpec&) const = default;
};

// The particles of each group of c.groups, in ascending order; refuses (CaseError) a group
// that selects none, and a particle that two loaded groups prescribe.
std::vector<std::vector<int>> resolve_groups(const Model& m, const CaseSpec& c);
// After the lattice is built (build_specimen): the loaded groups' held degrees of freedom
// (prescribed velocity components, held rotations) in Model::p_fixed, and their checks.
void finish_group_specimen(Model& m, const CaseSpec& c);

}  // namespace bp2d
