// SPDX-License-Identifier: MIT
// Subnormal numbers flushed to zero while the engine steps (x86's MXCSR FTZ and DAZ bits).
//
// A specimen loaded from rest carries, ahead of its stress wave, displacements and velocities that
// decay geometrically from particle to particle down past 1e-308, where doubles go subnormal and
// every operation on them takes a microcode assist about a hundred times slower. Measured on the
// intact 1e5 block loaded from rest (tools/bench): the step 1.27x slower, and two threads unequal
// (the far half of the specimen, all subnormal, twice as slow). Nothing physical lives below
// 1e-308 m, N or m/s: flushed, the shipped cases write the same bytes as before. The guard
// restores the caller's mode, so a program that links the engine keeps its own.
#pragma once

#if defined(__SSE2__)
#include <xmmintrin.h>
#endif

namespace bp2d {

class FlushSubnormals {
 public:
#if defined(__SSE2__)
  static constexpr unsigned kFtzDaz = 0x8040;  // flush to zero (bit 15), denormals are zero (bit 6)
  FlushSubnormals() : saved_(_mm_getcsr()) { _mm_setcsr(saved_ | kFtzDaz); }
  ~FlushSubnormals() { _mm_setcsr(saved_); }
  static bool active() { return (_mm_getcsr() & kFtzDaz) == kFtzDaz; }

 private:
  unsigned saved_;
#else
  static bool active() { return false; }  // other targets: subnormals kept (slower, the same physics)
#endif
  FlushSubnormals(const FlushSubnormals&) = delete;
  FlushSubnormals& operator=(const FlushSubnormals&) = delete;
};

}  // namespace bp2d
