// SPDX-License-Identifier: MIT
// Tests for engine/run/rate_estimate.h: the time left follows the recent rate, not the first one.
#include "engine/run/rate_estimate.h"

#include <gtest/gtest.h>

namespace bp2d {
namespace {

TEST(RateEstimate, NoRateBeforeTwoSamples) {
  RateEstimate e;
  EXPECT_EQ(e.rate(), 0);
  EXPECT_EQ(e.seconds_left(100), -1);
  e.sample(1.0, 100);
  EXPECT_EQ(e.rate(), 0);
  e.sample(1.0, 200);  // no wall time between: ignored
  EXPECT_EQ(e.rate(), 0);
  e.sample(2.0, 300);
  EXPECT_DOUBLE_EQ(e.rate(), 200);
  EXPECT_DOUBLE_EQ(e.seconds_left(1000), 5);
}

// The 0.3 m cube's shape: fast while intact, three times slower once it fractures. The first
// rate would say 1/3 of the time left; within a few time constants the estimate is the new rate's.
TEST(RateEstimate, FollowsTheRecentRate) {
  RateEstimate e(5);
  double t = 0;
  int64_t steps = 0;
  e.sample(t, steps);
  for (int k = 0; k < 40; ++k) e.sample(t += 0.5, steps += 1500);  // 3000 steps/s
  EXPECT_NEAR(e.rate(), 3000, 1e-6);
  for (int k = 0; k < 20; ++k) e.sample(t += 0.5, steps += 500);  // 1000 steps/s, for 10 s
  EXPECT_NEAR(e.rate(), 1000, 0.15 * 2000);   // within 15 % of the change after 2 time constants
  for (int k = 0; k < 60; ++k) e.sample(t += 0.5, steps += 500);  // 30 s more
  EXPECT_NEAR(e.rate(), 1000, 1);
  EXPECT_NEAR(e.seconds_left(1e5), 100, 0.1);
}

// Uneven sampling intervals weigh by their wall time: one long interval counts as its pieces.
TEST(RateEstimate, WeighsByWallTime) {
  RateEstimate a(5), b(5);
  a.sample(0, 0), b.sample(0, 0);
  a.sample(1, 1000), b.sample(1, 1000);
  a.sample(5, 2000);                         // 4 s at 250 steps/s in one sample
  for (int k = 1; k <= 4; ++k) b.sample(1 + k, 1000 + 250 * k);  // the same in four
  EXPECT_NEAR(a.rate(), b.rate(), 1e-9);
  EXPECT_NEAR(a.seconds_left(-5), 0, 0);     // nothing left
}

}  // namespace
}  // namespace bp2d
