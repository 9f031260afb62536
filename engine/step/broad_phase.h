// SPDX-License-Identifier: MIT
// The contact stage's broadphase: Box2D 2.4.1's AABB tree (b2DynamicTree), the only part of Box2D
// bp2d uses, and broad_phase.cpp the only file that includes Box2D. One proxy per
// contact-capable particle (its skin circle, radius r (1 + skin)) and per wall (its box), placed
// at the neighbour list's reference poses; it answers "whose skin overlaps this one's" at list
// builds only. Lengths cross into Box2D in one place, in float32 and in the specimen's frame
// scaled so that a particle is ~5 units across (v2.4's b2_common.h, "0.1 - 10 meters").
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "engine/core/model.h"
#include "engine/step/contact_faults.h"

namespace bp2d {

class BroadPhase {
 public:
  BroadPhase(const Model& m, double skin, const ContactFaults& faults);
  ~BroadPhase();
  BroadPhase(const BroadPhase&) = delete;
  BroadPhase& operator=(const BroadPhase&) = delete;

  double units_per_metre() const { return scale_; }
  bool has_body(int p) const { return proxy_[p] >= 0; }
  const std::vector<int>& bodies() const { return bodies_; }  // in the order they got a proxy
  // particle p's skin circle centred at (x, y), specimen frame [m]: a new proxy (none yet), or
  // the proxy moved there
  void add_body(int p, double x, double y);
  void move_body(int p, double x, double y);
  // wall w's box centred at (cx, cy), half sizes (hx, hy) [m]: a new proxy, or the one moved;
  // its index among the candidates is np + w
  void place_wall(int w, double cx, double cy, double hx, double hy);
  // Into `out`: the particles and walls whose skin circle (a wall: its box) overlaps p's at
  // their places, in float32, p itself left out, in increasing index. Only reads the tree:
  // threads may call it side by side, each with its own `out`.
  void skin_neighbours(int p, std::vector<int>& out) const;

 private:
  struct Tree;  // Box2D's
  const Model& m_;
  double skin_;
  double scale_;  // Box2D units per metre
  std::vector<int32_t> proxy_;  // per particle, -1 while it cannot touch anything
  std::vector<int> bodies_;
  std::unique_ptr<Tree> tree_;
};

}  // namespace bp2d
