// SPDX-License-Identifier: MIT
#include "engine/step/walls.h"

namespace bp2d {

Walls make_walls(const Model& m, const ContactSetup& setup) {
  Walls walls;
  auto make = [&](Wall w, double cx, double cy, double hx, double hy, Plane pl) {
    walls.present[w] = true;
    walls.plane[w] = pl;
    walls.plane[w].lo = pl.nx == 0 ? cx - hx : cy - hy;
    walls.plane[w].hi = pl.nx == 0 ? cx + hx : cy + hy;
    walls.cx[w] = cx, walls.cy[w] = cy, walls.hx[w] = hx, walls.hy[w] = hy;
  };
  const double width = m.right - m.left, height = m.top - m.bottom;
  const double cx = 0.5 * (m.left + m.right), cy = 0.5 * (m.bottom + m.top);
  const double thick = 2.0 * (m.p_radius.empty() ? 0.01 : m.p_radius[0]);  // a diameter
  if (setup.platens) {
    const double hx = width;  // reaches half a width beyond each side
    make(kTop, cx, m.top + thick, hx, thick, {cx, m.top, 0, -1, true, setup.platen_mu, 1.0});
    make(kBottom, cx, m.bottom - thick, hx, thick, {cx, m.bottom, 0, 1, false, setup.platen_mu, 1.0});
  }
  if (setup.lateral_restraint) {
    const double hy = height;
    make(kLeft, m.left - thick, cy, thick, hy, {m.left, cy, 1, 0, setup.side_walls_move, setup.restraint_mu, setup.restraint_stiffness});
    make(kRight, m.right + thick, cy, thick, hy, {m.right, cy, -1, 0, setup.side_walls_move, setup.restraint_mu, setup.restraint_stiffness});
  }
  return walls;
}

}  // namespace bp2d
