// SPDX-License-Identifier: MIT
#include "engine/stability.h"

#include <cmath>
#include <vector>

#include "engine/static_solver.h"

namespace bp2d {

StabilityEstimate estimate_critical_step(const Model& m, const ContactLaw& contact) {
  StabilityEstimate e;
  std::vector<double> row(3 * static_cast<size_t>(m.np()), 0.0);
  auto dof_mass = [&](int dof) { return dof % 3 == 2 ? m.p_inertia[dof / 3] : m.p_mass[dof / 3]; };
  for (int b = 0; b < m.nb(); ++b) {
    const auto K = beam_element_stiffness(m, b);
    const int dofs[6] = {3 * m.b_i[b], 3 * m.b_i[b] + 1, 3 * m.b_i[b] + 2,
                         3 * m.b_j[b], 3 * m.b_j[b] + 1, 3 * m.b_j[b] + 2};
    for (int r = 0; r < 6; ++r)
      for (int c = 0; c < 6; ++c)
        row[dofs[r]] += std::abs(K(r, c)) / std::sqrt(dof_mass(dofs[r]) * dof_mass(dofs[c]));
  }
  double lambda = 0;
  int arg = -1;
  for (size_t d = 0; d < row.size(); ++d)
    if (row[d] > lambda) lambda = row[d], arg = static_cast<int>(d);
  e.dt_beams = lambda > 0 ? 2.0 / std::sqrt(lambda) : INFINITY;

  const double m_min = m.min_mass();
  const double w2 = (2.0 * contact.kn + 4.0 * contact.kt) / m_min;
  const double z = contact.zeta;
  e.dt_contacts = w2 > 0 ? 2.0 * (std::sqrt(1.0 + z * z) - z) / std::sqrt(w2) : INFINITY;

  if (e.dt_beams <= e.dt_contacts) {
    e.dt_crit = e.dt_beams;
    e.limiting_particle = arg / 3;
    e.limiting_mode = arg % 3 == 2 ? "rotation (bending)" : "translation (axial/shear)";
  } else {
    e.dt_crit = e.dt_contacts;
    e.limiting_mode = "contact";
  }
  return e;
}

}  // namespace bp2d
