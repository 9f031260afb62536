// SPDX-License-Identifier: MIT
#include "render/sheet.h"

#include <algorithm>
#include <cmath>

#include "render/format.h"

namespace bp2d::render {

SheetLayout layout_sheet(const RunData& run, size_t n, const Box& world, int panel_width, const FrameStyle& st) {
  SheetLayout l;
  const int gap = std::max(6, panel_width / 25), pad = std::max(4, static_cast<int>(std::lround(0.02 * panel_width)));
  const int W = static_cast<int>(n) * panel_width + static_cast<int>(n - 1) * gap + 2 * pad;
  // panel labels as large as the sheet's legend, where they fit
  const int label_px = std::clamp(static_cast<int>(std::lround(W / 75.0)), 11, 40);
  FrameSpec panel = plan_frame(run, world, panel_width, 0, FrameKind::crack, st, true, false, label_px);
  panel.pad = pad;

  // a legend spec at the panels' scale, with text sized for the sheet
  FrameSpec legend = panel;
  legend.w = W;
  legend.small_px = std::clamp(static_cast<int>(std::lround(0.85 * panel.font_px)), 9, 34);
  legend.scale_bar_px = 0.6 * (panel_width - 2 * pad);
  while (legend.small_px > 7 && legend_min_width(FrameKind::crack, st, legend.small_px) > W - 2 * panel.pad)
    --legend.small_px;
  const int title_px = static_cast<int>(std::lround(1.15 * panel.font_px));
  l.title_h = static_cast<int>(std::lround(panel.pad + 1.5 * title_px));
  const int legend_h = legend_rows(FrameKind::crack, st) * legend_row_height(legend.small_px) + panel.pad;
  l.w = W, l.h = l.title_h + panel.h + legend_h, l.gap = gap;
  l.panel = panel, l.legend = legend;
  return l;
}

Image draw_sheet(GlContext& gl, const RunData& run, const std::vector<size_t>& stages,
                 const std::vector<const RunSnapshot*>& snaps, const Box& world, int panel_width,
                 const FrameStyle& st) {
  const size_t n = stages.size();
  const SheetLayout l = layout_sheet(run, n, world, panel_width, st);
  const FrameSpec &panel = l.panel, &legend = l.legend;
  const int W = l.w, H = l.h, gap = l.gap, title_h = l.title_h;
  const int title_px = static_cast<int>(std::lround(1.15 * panel.font_px));
  const TextStyle title_style{title_px, {30, 30, 30}, Weight::bold, Align::left};
  Image im(W, H);
  std::string title = run.name + ": crack history";
  if (st.magnification != 1) title += " (displacements \u00d7" + general(st.magnification) + ")";
  draw_text(im, panel.pad, panel.pad + text_ascent(title_style), title, title_style);

  std::vector<std::pair<int64_t, std::string>> ticks;
  for (size_t k = 0; k < n; ++k) {
    const std::string tag = stage_tag(static_cast<int>(k));
    const Image p = draw_frame(gl, run, *snaps[k], stages[k], tag, panel, FrameKind::crack, st);
    im.blit(p, panel.pad + static_cast<int>(k) * (panel_width + gap), title_h);
    ticks.push_back({snaps[k]->step, tag});
  }
  draw_crack_legend(im, panel.pad, title_h + panel.h + panel.pad / 2, W - 2 * panel.pad, run, legend, st, ticks);
  return im;
}

}  // namespace bp2d::render
