// SPDX-License-Identifier: MIT
#include "engine/setup/groups.h"

#include <algorithm>
#include <cmath>

#include "engine/setup/case.h"

namespace bp2d {

double TimeSeries::at(double time) const {
  if (t.size() == 1 || time <= t.front()) return v.front();
  if (time >= t.back()) return v.back();
  const size_t k = static_cast<size_t>(std::upper_bound(t.begin(), t.end(), time) - t.begin());  // t[k-1] <= time < t[k]
  // written as the platen's ramp is (velocity x t / ramp_time for [[0, 0], [ramp_time, velocity]])
  return v[k - 1] + (v[k] - v[k - 1]) * (time - t[k - 1]) / (t[k] - t[k - 1]);
}


std::vector<std::vector<int>> resolve_groups(const Model& m, const CaseSpec& c) {
  std::vector<std::vector<int>> out;
  double r_min = INFINITY;
  for (double r : m.p_radius) r_min = std::min(r_min, r);
  for (const GroupSpec& g : c.groups) {
    std::vector<int> members;
    const double within = g.within >= 0 ? g.within : 0.25 * r_min;
    for (int p = 0; p < m.np(); ++p) {
      const double x = m.p_x0[p], y = m.p_y0[p], r = m.p_radius[p];
      bool in = false;
      switch (g.select) {
        case GroupSelect::box: in = x >= g.x0 && x <= g.x1 && y >= g.y0 && y <= g.y1; break;
        case GroupSelect::circle: in = std::hypot(x - g.cx, y - g.cy) <= g.r; break;
        case GroupSelect::polygon: in = polygon_contains(g.polygon, x, y); break;
        case GroupSelect::tag: in = !m.p_tag.empty() && m.p_tag[p] == g.tag; break;
        case GroupSelect::edge:
          switch (g.edge) {
            case GroupEdge::bottom: in = y - r <= m.bottom + within; break;
            case GroupEdge::top: in = y + r >= m.top - within; break;
            case GroupEdge::left: in = x - r <= m.left + within; break;
            case GroupEdge::right: in = x + r >= m.right - within; break;
          }
          break;
      }
      if (in) members.push_back(p);
    }
    if (members.empty())
      throw CaseError("groups." + g.name + ": selects no particle; widen its region (particles are picked by their centre) or its within");
    out.push_back(std::move(members));
  }
  // a particle prescribed by two loaded groups: which one holds it would be the order of the code
  std::vector<int> owner(m.np(), -1);
  for (const GroupLoadSpec& l : c.loading.groups) {
    const int g = static_cast<int>(std::find_if(c.groups.begin(), c.groups.end(), [&](const GroupSpec& s) { return s.name == l.group; }) -
                                   c.groups.begin());
    for (int p : out[g]) {
      if (owner[p] >= 0 && owner[p] != g)
        throw CaseError("loading.groups." + l.group + ": particle " + std::to_string(p) + " (at " + std::to_string(m.p_x0[p]) + ", " +
                        std::to_string(m.p_y0[p]) + " m) is also loaded by group " + c.groups[owner[p]].name +
                        "; make the groups' regions disjoint");
      owner[p] = g;
    }
  }
  return out;
}

void finish_group_specimen(Model& m, const CaseSpec& c) {
  if (c.groups.empty()) return;
  const std::vector<std::vector<int>> members = resolve_groups(m, c);
  for (const GroupLoadSpec& l : c.loading.groups) m.curve_groups.push_back(l.group);
  for (const GroupLoadSpec& l : c.loading.groups) {
    const size_t g = static_cast<size_t>(
        std::find_if(c.groups.begin(), c.groups.end(), [&](const GroupSpec& s) { return s.name == l.group; }) - c.groups.begin());
    const uint8_t bits = (l.velocity_given[0] ? kFixX : 0) | (l.velocity_given[1] ? kFixY : 0) | (l.hold_rotation ? kFixTheta : 0);
    for (int p : members[g]) m.p_fixed[p] |= bits;
  }
}

}  // namespace bp2d
