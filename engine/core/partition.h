// SPDX-License-Identifier: MIT
// A threaded pass's work items (the beam stage's beams, the contact stage's listed pairs) split
// into one contiguous run per thread, in proportion to shares that follow the threads' measured
// times (balanced_shares). Both passes sum in an order that does not depend on where a run ends
// (a particle whose items fall in two runs gathers them after a barrier, in the serial order), so
// a new split moves time, never a bit.
#pragma once

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <vector>

#include "engine/core/thread_team.h"

namespace bp2d {

struct WorkShares {
  std::vector<double> share;              // per thread, summing to 1; empty: equal runs
  std::vector<PerThread<double>> busy_s;  // per thread: time in its run since the last balance [s]
  int since_balance = 0;                  // the pass's steps (or list changes) since then

  // equal runs for a new team
  void reset(int threads) {
    share.clear();
    busy_s.assign(threads, {0.0});
    since_balance = 0;
  }

  // first[t]: the first item of thread t's run of n, and first[threads] = n. Equal shares: n t /
  // threads; otherwise the item nearest the shares' sum before t, never before the run before.
  void split(int n, int threads, std::vector<int>& first) const {
    first.resize(threads + 1);
    double upto = 0;
    for (int t = 0; t <= threads; ++t) {
      first[t] = share.empty() ? static_cast<int>(int64_t(n) * t / threads)
                               : std::clamp(static_cast<int>(std::lround(upto * n)), first[std::max(t - 1, 0)], n);
      if (t < threads && !share.empty()) upto += share[t];
    }
    first[0] = 0, first[threads] = n;
  }

  // thread t's run took from `start` to now
  void add_busy(int t, std::chrono::steady_clock::time_point start) {
    busy_s[t].value += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

  // New shares from the busy times over the runs `first` gave the threads (split's), if the
  // threads were more than 2 % apart: true. The busy times and the count restart either way.
  bool balance(const std::vector<int>& first) {
    const int threads = static_cast<int>(busy_s.size());
    std::vector<double> busy(threads), items(threads);
    for (int t = 0; t < threads; ++t) busy[t] = busy_s[t].value, items[t] = first[t + 1] - first[t];
    std::vector<double> next = balanced_shares(busy, items);
    const bool changed = !next.empty();
    if (changed) share = std::move(next);
    busy_s.assign(threads, {0.0});
    since_balance = 0;
    return changed;
  }
};

}  // namespace bp2d
