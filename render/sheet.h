// SPDX-License-Identifier: MIT
// crack_history.png: the crack images of the stages side by side, panels (a), (b), ... each
// labelled with its displacement and load, under a title and over one shared legend.
#pragma once

#include <vector>

#include "render/frame.h"

namespace bp2d::render {

// the sheet's layout for n panels, computed without drawing (render sizes it before it draws)
struct SheetLayout {
  int w = 0, h = 0, gap = 0, title_h = 0;
  FrameSpec panel, legend;
};
SheetLayout layout_sheet(const RunData& run, size_t n, const Box& world, int panel_width, const FrameStyle& st);

// snaps[k] is run.snapshots[stages[k]]; panel_width: of each panel
Image draw_sheet(GlContext& gl, const RunData& run, const std::vector<size_t>& stages,
                 const std::vector<const RunSnapshot*>& snaps, const Box& world, int panel_width,
                 const FrameStyle& st);

}  // namespace bp2d::render
