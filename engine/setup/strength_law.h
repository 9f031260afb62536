// SPDX-License-Identifier: MIT
// Beam-to-beam disorder: the strength (and optionally stiffness) factor of each beam, drawn from
// its material's law with the case's seeded Rng (engine/core/rng.h), so a seed gives the same lattice
// byte for byte on every platform. One strength factor scales both the tensile and the
// compressive strength: a weak beam is weak in both modes.
//   uniform   1 + strength_scatter x U(-1, 1); no draw at all when strength_scatter = 0
//             (today's scatter, byte-identical)
//   gaussian  N(1, strength_cv^2), truncated below at kGaussianFloor (redrawn there)
//   weibull   (-ln(1 - U))^(1/m), m = weibull_modulus: the material's strength is the Weibull
//             scale (the 63rd percentile), the mean is Gamma(1 + 1/m) of it
// stiffness_cv > 0 draws one more N(1, stiffness_cv^2) factor (same floor) for E and G.
#pragma once

#include "engine/core/model.h"
#include "engine/core/rng.h"

namespace bp2d {

inline constexpr double kGaussianFloor = 0.05;  // smallest Gaussian factor [-]

// A standard normal deviate from two uniforms (Box-Muller, cosine branch only): the same
// numbers everywhere, unlike std::normal_distribution.
double standard_normal(Rng& rng);
// N(1, cv^2) truncated below at kGaussianFloor; cv = 0 gives 1 without a draw.
double gaussian_factor(double cv, Rng& rng);
// Strength factor of one beam of material m (draws only what the law needs).
double strength_factor(const Material& m, Rng& rng);
// Stiffness factor of one beam of material m: 1 without a draw unless stiffness_cv > 0.
double stiffness_factor(const Material& m, Rng& rng);

}  // namespace bp2d
