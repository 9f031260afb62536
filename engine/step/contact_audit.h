// SPDX-License-Identifier: MIT
// The contact stage's audit, which does not trust Box2D: every step each particle against each
// wall, every ContactSetup::audit_every steps every pair that can touch, searched in double on the
// state without the broadphase. An overlap above audit_tolerance (a fraction of the smaller
// radius) that the neighbour list does not hold is a missed contact: recorded in ContactStats
// (missed, missed_a, ...), which the health check (engine/step/health.h) stops the run on. It
// only reads: with it and without it the same numbers (tests/contact_frame_test.cpp).
#pragma once

#include <cstdint>
#include <utility>
#include <vector>

#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/step/contact.h"
#include "engine/step/neighbour_list.h"
#include "engine/step/walls.h"

namespace bp2d {

class ContactAudit {
 public:
  ContactAudit(const Model& m, const ContactSetup& setup, const Walls& walls);

  // This step's audit (after the force pass, on its list): the walls, and at every audit_every-th
  // step the pairs, with the walls' pass over every particle. Adds its wall time to stats.audit_s.
  void run(const State& s, const NeighbourList& list, ContactStats& stats);

  // checkpoints: the particles near each wall pair (platens [0], side walls [1])
  std::vector<int> near_wall[2];

 private:
  void audit_walls(const State& s, bool all, const NeighbourList& list, ContactStats& stats);
  void audit_pairs(const State& s, const NeighbourList& list, ContactStats& stats);

  const Model& m_;
  const Walls& walls_;
  double tolerance_;
  int every_;
  double r_max_ = 0;
  double min_rest_gap_ = 0;  // the smallest rest gap of two particles no beam ever linked [m]
  std::vector<std::pair<uint64_t, int>> cells_;  // the cell grid's scratch
  std::vector<double> ax_, ay_;                  // the positions now [m]
};

}  // namespace bp2d
