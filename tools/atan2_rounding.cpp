// SPDX-License-Identifier: MIT
// How far libm's atan2 strays from the nearest double on a beam's chord, against libquadmath's
// atan2q (113 bits): the margin chord_rotation_series (engine/step/beam_kernel.h) must keep from the
// midpoint between two doubles for its accepted results to be libm's. Chords of the six lattice
// directions, 5 mm long, stretched up to 1e-3, turned by a log-uniform angle in each range.
// Prints per range: chords, how many libm did not round to the nearest double, the worst error
// [ulp], and how many chord_rotation_series accepted and whether each was libm's double.
//   build/atan2_rounding [chords per range, 1e7 by default] [seed]
#include <quadmath.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <initializer_list>
#include <numbers>

#include "engine/step/beam_kernel.h"
#include "engine/core/rng.h"

namespace {

struct Range {
  const char* name;
  int lo_exp, hi_exp;  // turns from 2^lo_exp to 2^hi_exp rad
};

void measure(const Range& range, long chords, bp2d::Rng& rng) {
  long not_nearest = 0, accepted = 0, accepted_not_libm = 0;
  double worst = 0;
  const double l = 0.005;
  for (long n = 0; n < chords; ++n) {
    const double dir = (n % 6) * std::numbers::pi / 3;
    const double turn = std::ldexp(1.0, range.lo_exp) * std::exp2((range.hi_exp - range.lo_exp) * rng.uniform()) *
                        (rng.uniform() < 0.5 ? -1 : 1);
    const double L = l * (1 + 1e-3 * rng.uniform(-1.0, 1.0));
    const double dx0 = l * std::cos(dir), dy0 = l * std::sin(dir);
    const double dx = L * std::cos(dir + turn), dy = L * std::sin(dir + turn);
    const double y = dx0 * dy - dy0 * dx, x = dx0 * dx + dy0 * dy;  // as beam_chord forms them
    const double r = std::atan2(y, x);
    const __float128 exact = atan2q(static_cast<__float128>(y), static_cast<__float128>(x));
    // the error in units of the gap from |r| towards the exact value (the smaller one below a
    // power of two)
    const double toward = fabsq(exact) > std::abs(r) ? std::nextafter(std::abs(r), INFINITY)
                                                      : std::nextafter(std::abs(r), 0.0);
    const double err = static_cast<double>(fabsq(static_cast<__float128>(r) - exact) /
                                           static_cast<__float128>(std::abs(toward - std::abs(r))));
    worst = std::max(worst, err);
    not_nearest += err > 0.5;
    bool is_exact;
    const double s = bp2d::chord_rotation_series(y, x, is_exact);
    accepted += is_exact;
    accepted_not_libm += is_exact && std::bit_cast<uint64_t>(s) != std::bit_cast<uint64_t>(r);
  }
  std::printf("turned %-14s %ld chords: libm not the nearest double %ld (%.2g), worst %.6f ulp; "
              "chord_rotation_series accepted %ld (%.4f), not libm's double %ld\n",
              range.name, chords, not_nearest, double(not_nearest) / chords, worst, accepted,
              double(accepted) / chords, accepted_not_libm);
}

}  // namespace

int main(int argc, char** argv) {
  const long chords = argc > 1 ? std::atol(argv[1]) : 10000000;
  bp2d::Rng rng(argc > 2 ? std::strtoull(argv[2], nullptr, 10) : 1);
  if (chords <= 0) {
    std::fprintf(stderr, "atan2_rounding: chords per range must be a positive count, got %s\n", argv[1]);
    return 2;
  }
  // the series' range, and the next two binades past it
  for (const Range& r : {Range{"2^-20..2^-8", -20, -8}, Range{"2^-9..2^-6", -9, -6}}) measure(r, chords, rng);
  return 0;
}
