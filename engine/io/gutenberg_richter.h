// SPDX-License-Identifier: MIT
// The Gutenberg-Richter b-value of a catalogue of magnitudes: Aki's maximum-likelihood estimate
// b = log10(e) / (mean M - M_min). Header-only and free of the engine, so that the renderer's
// magnitude-frequency line (render/magnitude_plot.cpp, which does not link the engine) is the
// summary's b_value by construction.
#pragma once

#include <algorithm>
#include <cmath>
#include <vector>

namespace bp2d {

// fewer events and the b-value is not estimated (its standard error b / sqrt(n) would be 30 %)
inline constexpr int kMinEventsForB = 10;

// Aki's estimate; 0 when fewer than kMinEventsForB magnitudes or all equal
inline double b_value(const std::vector<double>& magnitudes) {
  if (static_cast<int>(magnitudes.size()) < kMinEventsForB) return 0;
  double mean = 0, lowest = INFINITY;
  for (double m : magnitudes) mean += m, lowest = std::min(lowest, m);
  mean /= static_cast<double>(magnitudes.size());
  return mean > lowest ? std::log10(std::exp(1.0)) / (mean - lowest) : 0;
}

}  // namespace bp2d
