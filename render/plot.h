// SPDX-License-Identifier: MIT
// curve.png: the load-displacement curve with axes, ticks and units (stress on the right axis),
// the peak load marked, and the stages of the crack images marked on the curve.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "render/image.h"
#include "render/run_files.h"

namespace bp2d::render {

struct PlotMark {
  double displacement = 0, load = 0;  // [m], [N]
  std::string tag;                    // "(a)"
};

// width: of the image (its height is 0.62 x width); empty curve: std::invalid_argument
Image draw_curve_plot(const RunData& run, const std::vector<PlotMark>& stages, int width);

// tick positions for [lo, hi]: about `target` ticks at 1, 2, 2.5 or 5 x 10^k
std::vector<double> nice_ticks(double lo, double hi, int target);

}  // namespace bp2d::render
