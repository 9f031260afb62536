// SPDX-License-Identifier: MIT
// Tests only: defects planted in the contact stage's pair finder, to show that its audit
// (contact_audit.h) catches what a broken or imprecise broadphase would miss
// (tests/contact_frame_test.cpp). A run never sets them: ContactWorld and SimulationOptions
// default to none.
#pragma once

namespace bp2d {

struct ContactFaults {
  // 1 drops every wall pair the broadphase reports, 2 every particle pair (a broken pair finder)
  int drop_pairs = 0;
  // shift Box2D's frame by this much [m] (as when it was given world coordinates), so that
  // float32 misses what the audit then catches
  double b2_shift_x = 0, b2_shift_y = 0;
};

}  // namespace bp2d
