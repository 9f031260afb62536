// SPDX-License-Identifier: MIT
// One frame of a run: the crack image (particles, platens, broken beams drawn as cracks) and the
// velocity image (an arrow per particle, or per cell of a coarser grid), each with a header
// label (stage, displacement, load) and a footer legend with a scale bar.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "render/gl_context.h"
#include "render/image.h"
#include "render/run_files.h"
#include "render/text.h"

namespace bp2d::render {

struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // [m]
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

enum class FrameKind { crack, velocity };

struct FrameStyle {
  double magnification = 1;
  bool stage_colours = false;  // cracks coloured by break step instead of by mode
  bool type_colours = false;   // cracks coloured by the type of the beam that broke (matrix, reinforcing, bond)
  bool full_velocity = false;  // arrows show (vx, vy)
  // the legend has an entry for pre-broken beams (status 3); set when a drawn snapshot has one,
  // so that the images of a run without defects are as before
  bool defects = false;
  // acoustic-emission events (events.csv) drawn on the crack images as circles scaled by their
  // magnitude, those up to the frame's step (render --events); null: none, and the images are as
  // before the option existed
  const std::vector<EventRow>* events = nullptr;
};

// the layout of a frame: header band, drawing area, footer band, and the world-to-pixel map
struct FrameSpec {
  int w = 0, h = 0;
  int font_px = 14, small_px = 11, pad = 8;
  int header_h = 0, footer_h = 0;  // 0: no band
  double scale_bar_px = 100;       // the scale bar's length is the nice length below this
  Box world;                       // the world rectangle drawn [m]
  double scale = 1;                // pixels per metre
  double ox = 0, oy = 0;           // pixel position of the world's top-left corner (x0, y1)
  double px(double x) const { return ox + (x - world.x0) * scale; }
  double py(double y) const { return oy + (world.y1 - y) * scale; }
};

// colours (shared with the legend and the sheet)
inline constexpr Rgb kMatrixGrey{206, 206, 206}, kReinforcingGrey{128, 128, 128}, kPlaten{52, 54, 60};
inline constexpr Rgb kTension{214, 39, 40}, kCompression{31, 87, 204};
// --crack-colour type: the beam type that broke
inline constexpr Rgb kMatrixCrack{31, 87, 204}, kReinforcingCrack{255, 215, 0}, kBondCrack{240, 90, 0};
// a pre-broken beam (a defect, status 3): a thin near-black line across it, under the cracks
inline constexpr Rgb kDefect{20, 20, 20};
inline constexpr Rgb kEventRing{0, 140, 70};  // an acoustic-emission event
inline constexpr Rgb kRightward{217, 72, 1}, kLeftward{33, 102, 172};
Rgb stage_ramp(double t);  // t in [0, 1]: dark blue -> purple -> orange

double platen_thickness(const RunData& run);  // [m]
// the world rectangle that holds the specimen and its platens in every one of the snapshots
Box world_box(const RunData& run, const std::vector<const RunSnapshot*>& snaps, double magnification);
// lays a frame out; height 0: from the aspect of `world`; font_px 0: from the width (a given
// size still shrinks to fit the header). Throws std::invalid_argument when the size is unusable.
FrameSpec plan_frame(const RunData& run, const Box& world, int width, int height, FrameKind kind, const FrameStyle& st,
                     bool header, bool footer, int font_px = 0);

// tag: "(a)" or empty; snapshot: position in run.snapshots
Image draw_frame(GlContext& gl, const RunData& run, const RunSnapshot& snap, size_t snapshot, const std::string& tag,
                 const FrameSpec& spec, FrameKind kind, const FrameStyle& st);

// true when any beam of the snapshot is pre-broken (status 3)
bool has_defects(const RunSnapshot& snap);

// the crack legend (mode or type swatches, or the stage colour bar; a pre-broken swatch when
// st.defects) and a scale bar, in the band
// [x0, x0 + w] x [y0, y0 + h]; stage ticks mark (step, tag) on the colour bar
void draw_crack_legend(Image& im, int x0, int y0, int w, const RunData& run, const FrameSpec& spec, const FrameStyle& st,
                       const std::vector<std::pair<int64_t, std::string>>& stage_ticks);
int legend_rows(FrameKind kind, const FrameStyle& st);
int legend_row_height(int small_px);
// the smallest width that holds the legend's rows at this text size
double legend_min_width(FrameKind kind, const FrameStyle& st, int small_px);

// The speed a velocity image's longest arrow (0.9 particle spacings) stands for: the 95th
// percentile of `speeds` (non-finite ones left out; the largest when that percentile is 0; 0 for
// none). An arrow scales with its speed up to it; faster ones are clipped at that length, so a few
// fast particles do not shrink every other arrow to a dot.
double arrow_scale(std::vector<double> speeds);

// the snapshots (positions in `index`) nearest to evenly spread displacements, or to `at` [m];
// sorted and without repeats. notes get a line for each adjustment a user should know about.
std::vector<size_t> choose_stages(const std::vector<SnapshotEntry>& index, int frames, const std::vector<double>& at,
                                  std::vector<std::string>* notes);

// The default stages, from the load-displacement curve: (1) before the peak, the last snapshot on
// the rise (before the failure peak's step) with a load at most 0.8 x the failure peak load;
// (2) at the peak, the snapshot nearest the failure peak's step (at or after it when one is as
// near); (3) in the softening, the first snapshot after the peak with a load at most 0.5 x it
// (else the lowest after it); (4) the end, the last snapshot. frames 1: (4); 2: (2), (4); 3: (1),
// (2), (4); 4: all four; more: the four and the snapshots nearest to evenly spread displacements
// for the rest. The failure peak is failure_peak_row's; a curve without one (the load never falls
// 10 %, or no curve) gets choose_stages' evenly spread stages. Sorted, without repeats; names
// (when given) get "before the peak", "at the peak", "softening", "the end" or "" for each.
std::vector<size_t> choose_curve_stages(const std::vector<SnapshotEntry>& index, const std::vector<CurveRow>& curve,
                                        int frames, std::vector<std::string>* names = nullptr);

}  // namespace bp2d::render
