// SPDX-License-Identifier: MIT
#include "engine/setup/strength_law.h"

#include <cmath>
#include <numbers>

namespace bp2d {

double standard_normal(Rng& rng) {
  const double u1 = 1.0 - rng.uniform();  // (0, 1]: the log is finite
  const double u2 = rng.uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
}

double gaussian_factor(double cv, Rng& rng) {
  if (!(cv > 0)) return 1.0;
  // cv <= 1 (parse_case): at most some 17 % of the draws fall under the floor and are redrawn
  for (int k = 0; k < 1000; ++k) {
    const double f = 1.0 + cv * standard_normal(rng);
    if (f >= kGaussianFloor) return f;
  }
  return kGaussianFloor;
}

double strength_factor(const Material& m, Rng& rng) {
  switch (m.strength_law) {
    case StrengthLaw::uniform:
      return m.strength_scatter > 0 ? 1.0 + m.strength_scatter * rng.uniform(-1.0, 1.0) : 1.0;
    case StrengthLaw::gaussian:
      return gaussian_factor(m.strength_cv, rng);
    case StrengthLaw::weibull: {
      const double u = rng.uniform();  // [0, 1): -log1p(-u) is finite and >= 0
      const double f = std::pow(-std::log1p(-u), 1.0 / m.weibull_modulus);
      return f > 0 ? f : 1e-300;  // u = 0 exactly: a beam of (all but) no strength, never zero
    }
  }
  return 1.0;
}

double stiffness_factor(const Material& m, Rng& rng) { return gaussian_factor(m.stiffness_cv, rng); }

}  // namespace bp2d
