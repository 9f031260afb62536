// SPDX-License-Identifier: MIT
// magnitude_frequency.png: the acoustic-emission events' magnitude-frequency distribution, the
// cumulative count N(>= Mw) on a log axis against the moment magnitude Mw (from the run's
// events.csv), with the Gutenberg-Richter line log10 N = log10 n - b (Mw - Mw_min) of Aki's b.
#pragma once

#include <string>
#include <vector>

#include "engine/io/gutenberg_richter.h"  // b_value, kMinEventsForB: header-only, the summary's
#include "render/image.h"

namespace bp2d::render {

// The plot of these moment magnitudes (non-finite ones left out). No events: the axes and a
// line saying so, a valid image; fewer than kMinEventsForB: the points, and no line.
Image draw_magnitude_plot(const std::string& name, const std::vector<double>& moment_magnitudes, int width);

}  // namespace bp2d::render
