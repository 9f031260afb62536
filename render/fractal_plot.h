// SPDX-License-Identifier: MIT
// fractal.png: box counts N against box size eps on log-log axes, one series per stage with its
// least-squares line and slope D labelled, in the manner of the paper's Fig. 9 (from the run's
// fractal_boxes.csv).
#pragma once

#include <string>
#include <vector>

#include "render/image.h"

namespace bp2d::render {

struct FractalSeries {
  std::string label;          // "(a) 0.150 mm", "peak 0.148 mm"
  std::vector<double> eps_m;  // box sizes [m]
  std::vector<double> boxes;  // boxes holding crack
};

// Reads fractal_boxes.csv of a run folder: stage -> series (labels left empty); none: empty.
// A damaged file: RunFileError naming the file and the line.
std::vector<std::pair<std::string, FractalSeries>> read_fractal_boxes(const std::string& dir);

// Series with fewer than two positive counts are left out; none left: std::invalid_argument.
Image draw_fractal_plot(const std::string& name, const std::vector<FractalSeries>& series, int width);

}  // namespace bp2d::render
