// SPDX-License-Identifier: MIT
#include "engine/step/failure.h"

#include "engine/core/model.h"

namespace bp2d {

void process_broken(const Model& m, State& s, const std::vector<BreakEvent>& events) {
  for (const BreakEvent& e : events) {
    s.beam_status[e.beam] = e.mode;
    s.beam_break_step[e.beam] = static_cast<int32_t>(s.step);
    --s.intact_beams[m.b_i[e.beam]];
    --s.intact_beams[m.b_j[e.beam]];
    ++s.broken_beams;
  }
}

}  // namespace bp2d
