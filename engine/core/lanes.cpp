// SPDX-License-Identifier: MIT
#include "engine/core/lanes.h"

#include <atomic>

namespace bp2d {
namespace {

// __builtin_cpu_init: this initialiser may run before libgcc's own (GCC's manual)
const bool has_avx2 = (__builtin_cpu_init(), __builtin_cpu_supports("avx2"));
std::atomic<bool> baseline_forced{false};

}  // namespace

bool lanes_use_avx2() { return has_avx2 && !baseline_forced.load(std::memory_order_relaxed); }
void force_baseline_lanes(bool force) { baseline_forced.store(force, std::memory_order_relaxed); }

}  // namespace bp2d
