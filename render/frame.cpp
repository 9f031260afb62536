// SPDX-License-Identifier: MIT
#include "render/frame.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "render/format.h"

namespace bp2d::render {
namespace {

constexpr Rgb kInk{30, 30, 30}, kGreyInk{90, 90, 90};
constexpr Rgb kPaleMatrix{228, 228, 228}, kPaleReinforcing{196, 196, 196}, kPaleCrack{150, 150, 150};
constexpr Rgb kPaleDefect{172, 172, 172};

// above ~5000 particles the velocity image shows one arrow per grid cell
constexpr size_t kArrowsPerParticleMax = 5000;
// crack segment length over the particle diameter
constexpr double kCrackLength = 0.64;

void push_quad(std::vector<GlVertex>& v, double ax, double ay, double bx, double by, double cx, double cy, double dx,
               double dy, Rgb c) {
  auto vert = [&](double x, double y) { return GlVertex{static_cast<float>(x), static_cast<float>(y), {c.r, c.g, c.b, 255}}; };
  v.push_back(vert(ax, ay)), v.push_back(vert(bx, by)), v.push_back(vert(cx, cy));
  v.push_back(vert(ax, ay)), v.push_back(vert(cx, cy)), v.push_back(vert(dx, dy));
}
void push_rect(std::vector<GlVertex>& v, double x0, double y0, double x1, double y1, Rgb c) {
  push_quad(v, x0, y0, x1, y0, x1, y1, x0, y1, c);
}
void push_tri(std::vector<GlVertex>& v, double ax, double ay, double bx, double by, double cx, double cy, Rgb c) {
  auto vert = [&](double x, double y) { return GlVertex{static_cast<float>(x), static_cast<float>(y), {c.r, c.g, c.b, 255}}; };
  v.push_back(vert(ax, ay)), v.push_back(vert(bx, by)), v.push_back(vert(cx, cy));
}
// a segment of the given width centred on (cx, cy) along the unit direction (ux, uy)
void push_segment(std::vector<GlVertex>& v, double cx, double cy, double ux, double uy, double half_len,
                  double half_w, Rgb c) {
  const double nx = -uy, ny = ux;
  push_quad(v, cx - ux * half_len - nx * half_w, cy - uy * half_len - ny * half_w, cx + ux * half_len - nx * half_w,
            cy + uy * half_len - ny * half_w, cx + ux * half_len + nx * half_w, cy + uy * half_len + ny * half_w,
            cx - ux * half_len + nx * half_w, cy - uy * half_len + ny * half_w, c);
}
void push_arrow(std::vector<GlVertex>& v, double x, double y, double ux, double uy, double len, double width,
                double head, Rgb c) {
  // a short arrow is a scaled-down long one, so that it still points along its direction
  const double hw0 = std::max(1.7 * width, 0.42 * head);
  const double h = std::min(head, 0.5 * len), k = h / head;
  const double hw = hw0 * k, sw = std::min(width, 1.2 * hw);
  const double shaft = len - h;
  if (shaft > 0) push_segment(v, x + ux * 0.5 * (shaft + 0.5), y + uy * 0.5 * (shaft + 0.5), ux, uy, 0.5 * (shaft + 0.5), 0.5 * sw, c);
  const double bx = x + ux * shaft, by = y + uy * shaft, nx = -uy, ny = ux;
  push_tri(v, x + ux * len, y + uy * len, bx + nx * hw, by + ny * hw, bx - nx * hw, by - ny * hw, c);
}

// a circle outline of the given width: quads between the inner and outer edge
void push_ring(std::vector<GlVertex>& v, double cx, double cy, double r, double width, Rgb c) {
  constexpr int kSides = 48;
  const double ri = std::max(0.0, r - 0.5 * width), ro = r + 0.5 * width;
  for (int k = 0; k < kSides; ++k) {
    const double a0 = 2 * M_PI * k / kSides, a1 = 2 * M_PI * (k + 1) / kSides;
    const double c0 = std::cos(a0), s0 = std::sin(a0), c1 = std::cos(a1), s1 = std::sin(a1);
    push_quad(v, cx + ri * c0, cy + ri * s0, cx + ro * c0, cy + ro * s0, cx + ro * c1, cy + ro * s1, cx + ri * c1,
              cy + ri * s1, c);
  }
}

// the magnitude an event's circle is scaled by: its moment magnitude, else (a run from before
// events.csv had it) its energy magnitude
double event_magnitude(const EventRow& e) { return std::isfinite(e.moment_magnitude) ? e.moment_magnitude : e.magnitude; }

double nice_length(double target) {  // largest 1, 2 or 5 x 10^k not above target
  if (!(target > 0)) return 0;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (double m : {5.0, 2.0, 1.0})
    if (m * p <= target * (1 + 1e-9)) return m * p;
  return p;
}

std::string length_label(double metres) {  // "50 mm", "2.5 mm", "0.2 mm"
  auto g = [](double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.3g", v);
    return std::string(b);
  };
  if (metres >= 1) return g(metres) + " m";
  if (metres >= 1e-4) return g(metres * 1e3) + " mm";
  return g(metres * 1e6) + " \u00b5m";
}

TextStyle style(int px, Rgb c = kInk, Weight w = Weight::regular, Align a = Align::left) {
  TextStyle s;
  s.px = px, s.colour = c, s.weight = w, s.align = a;
  return s;
}

// scale bar ending at x_right, on the baseline y; returns its total width (bar + label)
double scale_bar(Image* im, double x_right, double y, const FrameSpec& spec, double max_px) {
  // max_px holds the bar, a gap and the label
  const TextStyle ts = style(spec.small_px);
  const double gap = 0.5 * spec.small_px;
  double len_m = nice_length(std::min(max_px - gap - text_width("500 mm", ts), spec.scale_bar_px) / spec.scale);
  if (!(len_m > 0)) return 0;
  const double len_px = len_m * spec.scale;
  const std::string label = length_label(len_m);
  const double tw = text_width(label, ts);
  if (im && len_px > 0) {
    const double x1 = x_right - tw - gap, x0 = x1 - len_px;
    const double yb = y - 0.33 * spec.small_px, th = std::max(2.0, 0.16 * spec.small_px);
    draw::rect(*im, x0, yb - 0.5 * th, x1, yb + 0.5 * th, kInk);
    draw::rect(*im, x0, yb - 0.45 * spec.small_px, x0 + th, yb + 0.45 * spec.small_px, kInk);
    draw::rect(*im, x1 - th, yb - 0.45 * spec.small_px, x1, yb + 0.45 * spec.small_px, kInk);
    draw_text(*im, x_right, y, label, style(spec.small_px, kInk, Weight::regular, Align::right));
  }
  return len_px + gap + tw;
}
// the scale bar's width at its smallest useful length (for fitting the legend)
double scale_bar_min_width(int small_px) { return 4.0 * small_px + text_width("500 mm", style(small_px)); }

int run_mm_decimals(const RunData& run) {
  double dmax = 0;
  for (const SnapshotEntry& e : run.snapshots) dmax = std::max(dmax, std::abs(e.displacement));
  return mm_decimals(dmax);
}

Rgb crack_rgb(const RunData& run, const FrameStyle& st, size_t beam, uint8_t status, int64_t snap_step) {
  if (st.type_colours) {
    const uint8_t type = run.model.beam_type[beam];  // 0..2: read_model checked it
    return type == 2 ? kBondCrack : type == 1 ? kReinforcingCrack : kMatrixCrack;
  }
  if (!st.stage_colours) return status == 2 ? kCompression : kTension;
  int64_t s = run.break_step[beam];
  if (s < 0 || s > snap_step) s = snap_step;  // not in cracks.csv: at most as old as the snapshot
  const double t = static_cast<double>(s - run.first_break_step) / static_cast<double>(run.last_step - run.first_break_step);
  return stage_ramp(t);
}

struct Arrow {
  double x, y, vx, vy;  // world position and velocity
};

// the swatches of the one-row legends (mode or type), without the pre-broken one
struct Swatch {
  Rgb colour;
  const char* name;
};
std::vector<Swatch> swatches(const FrameStyle& st) {
  if (st.type_colours) return {{kMatrixCrack, "matrix"}, {kReinforcingCrack, "through aggregate"}, {kBondCrack, "interface (bond)"}};
  return {{kTension, "tension"}, {kCompression, "compression"}};
}
constexpr const char* kDefectName = "pre-broken (defect)";
// a swatch and its name, from x on the baseline; returns the x after it (and its gap)
double draw_swatch(Image* im, double x, double base, int s, Rgb c, const std::string& name, bool thin) {
  const TextStyle ts = style(s);
  const double sw = 2.2 * s, yc = base - 0.36 * s, hh = thin ? std::max(1.0, 0.1 * s) : 0.22 * s;
  if (im) draw::rect(*im, x, yc - hh, x + sw, yc + hh, c);
  x += sw + 0.4 * s;
  if (im) draw_text(*im, x, base, name, ts);
  return x + text_width(name, ts) + 1.2 * s;
}

}  // namespace

double arrow_scale(std::vector<double> speeds) {
  speeds.erase(std::remove_if(speeds.begin(), speeds.end(), [](double v) { return !std::isfinite(v); }), speeds.end());
  if (speeds.empty()) return 0;
  const size_t k = std::min(speeds.size() - 1, static_cast<size_t>(std::ceil(0.95 * static_cast<double>(speeds.size()))) - 1);
  std::nth_element(speeds.begin(), speeds.begin() + static_cast<std::ptrdiff_t>(k), speeds.end());
  const double p95 = speeds[k];
  // mostly at rest (the 95th percentile 0): the fastest sets the scale
  return p95 > 0 ? p95 : *std::max_element(speeds.begin(), speeds.end());
}

Rgb stage_ramp(double t) {
  // matplotlib's "plasma" from 0 to 0.8 (its last yellows do not show on light grey)
  static const Rgb k[] = {{13, 8, 135},   {65, 4, 157},   {106, 0, 168}, {143, 13, 164}, {177, 42, 144},
                          {204, 71, 120}, {225, 100, 98}, {242, 132, 75}, {252, 166, 54}};
  t = (t == t ? std::clamp(t, 0.0, 1.0) : 0.0) * 8;  // nan: the cast below would be undefined
  const int i = std::min(7, static_cast<int>(std::floor(t)));
  return mix(k[i], k[i + 1], t - i);
}

double platen_thickness(const RunData& run) {
  const RunModel& m = run.model;
  return std::max(0.025 * std::max(m.right - m.left, m.top - m.bottom), 0.3 * run.diameter);
}

Box world_box(const RunData& run, const std::vector<const RunSnapshot*>& snaps, double mag) {
  const RunModel& m = run.model;
  const double W = m.right - m.left, H = m.top - m.bottom;
  Box b{m.left, m.bottom, m.right, m.top};
  for (const RunSnapshot* s : snaps)
    for (size_t p = 0; p < m.np(); ++p) {
      const double x = m.x0[p] + mag * s->ux[p], y = m.y0[p] + mag * s->uy[p], r = m.radius[p];
      if (!std::isfinite(x) || !std::isfinite(y)) continue;
      b.x0 = std::min(b.x0, x - r), b.x1 = std::max(b.x1, x + r);
      b.y0 = std::min(b.y0, y - r), b.y1 = std::max(b.y1, y + r);
    }
  // particles thrown far away (or far up, magnified) leave the picture rather than shrink the
  // specimen in it
  b.x0 = std::max(b.x0, m.left - 0.25 * W), b.x1 = std::min(b.x1, m.right + 0.25 * W);
  b.y0 = std::max(b.y0, m.bottom - 0.04 * H), b.y1 = std::min(b.y1, m.top + 0.04 * H);
  const double t = platen_thickness(run), over = 0.06 * W + (run.lateral_restraint ? t : 0);
  b.x0 = std::min(b.x0, m.left - over), b.x1 = std::max(b.x1, m.right + over);
  // centred on the specimen
  const double side = std::max(m.left - b.x0, b.x1 - m.right);
  b.x0 = m.left - side, b.x1 = m.right + side;
  b.y0 = std::min(b.y0, m.bottom - t), b.y1 = std::max(b.y1, m.top + t);
  return b;
}

bool has_defects(const RunSnapshot& snap) {
  return std::find(snap.beam_status.begin(), snap.beam_status.end(), uint8_t{3}) != snap.beam_status.end();
}

int legend_rows(FrameKind kind, const FrameStyle& st) {
  if (kind == FrameKind::velocity) return 2;
  return st.stage_colours ? 3 : 1;
}
int legend_row_height(int small_px) { return static_cast<int>(std::lround(1.9 * small_px)); }

double legend_min_width(FrameKind kind, const FrameStyle& st, int small_px) {
  const TextStyle ts = style(small_px);
  const double sw = 2.2 * small_px, gap = 1.2 * small_px, bar = scale_bar_min_width(small_px);
  if (kind == FrameKind::velocity) {
    const double row1 = 2 * (sw + 0.4 * small_px) + text_width("vx > 0 (moving right)", ts) +
                        text_width("vx < 0 (moving left)", ts) + 2 * gap + bar;
    const double row2 = sw + text_width(" = 000 mm/s (95th pct.)", ts);
    return std::max(row1, row2);
  }
  const double defect = st.defects ? draw_swatch(nullptr, 0, 0, small_px, kDefect, kDefectName, true) : 0;
  if (st.stage_colours)
    return std::max(text_width("colour: step of breaking", ts) + gap + defect + bar,
                    2 * text_width("0.0000 mm", ts) + 6 * small_px);
  double x = 0;
  for (const Swatch& k : swatches(st)) x = draw_swatch(nullptr, x, 0, small_px, k.colour, k.name, false);
  return x + defect + bar;
}

FrameSpec plan_frame(const RunData& run, const Box& world, int width, int height, FrameKind kind, const FrameStyle& st,
                     bool header, bool footer, int font_px) {
  if (width < 64) throw std::invalid_argument("width " + std::to_string(width) + " px is too small; give at least 64");
  FrameSpec f;
  f.w = width;
  f.world = world;
  f.pad = std::max(4, static_cast<int>(std::lround(0.02 * width)));
  const double avail = width - 2 * f.pad;
  int font = font_px > 0 ? font_px : std::clamp(static_cast<int>(std::lround(width / 36.0)), 11, 40);
  if (header) {
    const std::string line1 = "(a)  d = " + mm(-0.0001234, run_mm_decimals(run)) + "    F = -000.0 kN";
    while (font > 7 && text_width(line1, style(font, kInk, Weight::bold)) > avail) --font;
  }
  f.font_px = font;
  f.scale_bar_px = 0.22 * avail;
  int small = std::max(7, static_cast<int>(std::lround(0.78 * font)));
  if (footer)
    while (small > 7 && legend_min_width(kind, st, small) > avail) --small;
  f.small_px = small;
  f.header_h = header ? static_cast<int>(std::lround(f.pad + 1.25 * font + 1.35 * small + 0.35 * font)) : 0;
  f.footer_h = footer ? legend_rows(kind, st) * legend_row_height(small) + f.pad / 2 : 0;

  const double aspect = world.height() / world.width();
  if (height <= 0) {
    const double area_h = avail * aspect;
    // capped before the cast: a sliver of a specimen must not overflow it
    height = static_cast<int>(std::min(std::ceil(f.header_h + f.footer_h + 2 * f.pad + area_h),
                                       static_cast<double>(std::max(4 * width, 256))));
  }
  f.h = height;
  const double area_w = avail, area_h = height - f.header_h - f.footer_h - 2 * f.pad;
  if (area_h < 16)
    throw std::invalid_argument("height " + std::to_string(height) + " px leaves no room for the specimen; give more");
  f.scale = std::min(area_w / world.width(), area_h / world.height());
  f.ox = f.pad + 0.5 * (area_w - f.scale * world.width());
  f.oy = f.header_h + f.pad + 0.5 * (area_h - f.scale * world.height());
  return f;
}

void draw_crack_legend(Image& im, int x0, int y0, int w, const RunData& run, const FrameSpec& spec, const FrameStyle& st,
                       const std::vector<std::pair<int64_t, std::string>>& ticks) {
  const int s = spec.small_px, rh = legend_row_height(s);
  const TextStyle ts = style(s);
  const double base1 = y0 + 0.5 * rh + 0.36 * s;  // baseline of row 1
  double x = x0;
  if (!st.stage_colours) {
    for (const Swatch& k : swatches(st)) x = draw_swatch(&im, x, base1, s, k.colour, k.name, false);
    if (st.defects) x = draw_swatch(&im, x, base1, s, kDefect, kDefectName, true);
    if (x0 + w - x >= scale_bar_min_width(s)) scale_bar(&im, x0 + w, base1, spec, x0 + w - x);
    return;
  }
  // the caption that leaves room for the scale bar (and the pre-broken swatch)
  const double bar = scale_bar_min_width(s);
  const double defect = st.defects ? draw_swatch(nullptr, 0, 0, s, kDefect, kDefectName, true) : 0;
  std::string cap;
  for (const char* c : {"crack colour: step at which the beam broke", "colour: step of breaking", "break step"})
    if (text_width(c, ts) + 1.2 * s + defect + bar <= w) {
      cap = c;
      break;
    }
  draw_text(im, x0, base1, cap, ts);
  if (!cap.empty() && st.defects) {
    x = draw_swatch(&im, x0 + text_width(cap, ts) + 1.2 * s, base1, s, kDefect, kDefectName, true);
    scale_bar(&im, x0 + w, base1, spec, x0 + w - x);
  } else if (!cap.empty()) {
    scale_bar(&im, x0 + w, base1, spec, w - text_width(cap, ts) - 1.2 * s);
  }
  // row 2: the bar between the displacements at its two ends
  const int dec = run_mm_decimals(run);
  double d_first = 0;
  for (const CrackRow& c : run.cracks)
    if (c.step == run.first_break_step) {
      d_first = c.displacement;
      break;
    }
  double d_last = 0;
  for (const SnapshotEntry& e : run.snapshots)
    if (e.step == run.last_step) d_last = e.displacement;
  const std::string l = run.cracks.empty() ? "first" : mm(d_first, dec), r = mm(d_last, dec);
  const double base2 = base1 + rh;
  const double bx0 = x0 + text_width(l, ts) + 0.6 * s, bx1 = x0 + w - text_width(r, ts) - 0.6 * s;
  draw_text(im, x0, base2, l, ts);
  draw_text(im, x0 + w, base2, r, style(s, kInk, Weight::regular, Align::right));
  const double by0 = base2 - 0.95 * s, by1 = base2 + 0.1 * s;
  for (int i = static_cast<int>(std::floor(bx0)); i < static_cast<int>(std::ceil(bx1)); ++i) {
    const double t = (i + 0.5 - bx0) / (bx1 - bx0);
    draw::rect(im, std::max<double>(i, bx0), by0, std::min<double>(i + 1, bx1), by1, stage_ramp(t));
  }
  // row 3: stage ticks under the bar
  for (const auto& [step, tag] : ticks) {
    const double t = std::clamp(static_cast<double>(step - run.first_break_step) /
                                    static_cast<double>(run.last_step - run.first_break_step), 0.0, 1.0);
    const double tx = bx0 + t * (bx1 - bx0);
    draw::triangle(im, tx, by1 + 1, tx - 0.35 * s, by1 + 1 + 0.6 * s, tx + 0.35 * s, by1 + 1 + 0.6 * s, kInk);
    draw_text(im, tx, base2 + rh, tag, style(s, kInk, Weight::regular, Align::centre));
  }
}

Image draw_frame(GlContext& gl, const RunData& run, const RunSnapshot& snap, size_t snapshot, const std::string& tag,
                 const FrameSpec& f, FrameKind kind, const FrameStyle& st) {
  const RunModel& m = run.model;
  const double mag = st.magnification;
  const bool vel = kind == FrameKind::velocity;
  GlScene sc;
  sc.w = f.w, sc.h = f.h;

  // particles
  std::vector<double> X(m.np()), Y(m.np());
  sc.discs.reserve(m.np());
  for (size_t p = 0; p < m.np(); ++p) {
    X[p] = m.x0[p] + mag * snap.ux[p], Y[p] = m.y0[p] + mag * snap.uy[p];
    const Rgb c = m.particle_type[p] == 1 ? (vel ? kPaleReinforcing : kReinforcingGrey) : (vel ? kPaleMatrix : kMatrixGrey);
    const GlDisc d{static_cast<float>(f.px(X[p])), static_cast<float>(f.py(Y[p])),
                   static_cast<float>(m.radius[p] * f.scale), {c.r, c.g, c.b, 255}};
    // a blown-up state (nan) or a position beyond float: not drawn
    if (std::isfinite(d.x) && std::isfinite(d.y) && std::isfinite(d.r)) sc.discs.push_back(d);
  }

  // platens: top face at top - magnified platen displacement, bottom face at bottom
  const double t = platen_thickness(run) * f.scale, over = 0.06 * (m.right - m.left) * f.scale;
  // tension: the grips hold the end rows and the top one moves up with its platen
  const double travel = run.test == "tension" ? -snap.platen_displacement : snap.platen_displacement;
  const double top_face = f.py(m.top - mag * travel), bottom_face = f.py(m.bottom);
  if (run.load_point >= 0) {
    // bending: a triangle under each support particle, a block on the loading point (moving with it)
    const double r = run.diameter * f.scale;
    for (int p : {run.support_pin, run.support_roller}) {
      const double x = f.px(X[p]), y = f.py(Y[p] - m.radius[p]);
      push_tri(sc.triangles, x, y, x - r, y + 1.6 * r, x + r, y + 1.6 * r, kPlaten);
    }
    const int q = run.load_point;
    const double x = f.px(X[q]), y = f.py(Y[q] + m.radius[q]);
    push_rect(sc.triangles, x - 0.6 * r, y - 1.6 * r, x + 0.6 * r, y, kPlaten);
  } else if (run.test != "groups") {  // groups: no platens (their particles are the grips)
    push_rect(sc.triangles, f.px(m.left) - over, top_face - t, f.px(m.right) + over, top_face, kPlaten);
    push_rect(sc.triangles, f.px(m.left) - over, bottom_face, f.px(m.right) + over, bottom_face + t, kPlaten);
  }
  if (run.lateral_restraint) {
    const double wt = 0.4 * t;
    // biaxial: the servo's walls moved in, each by half the lateral strain's travel (curve.csv's
    // last row at or before the snapshot; the walls' own positions are not in the snapshots)
    double side = 0;
    if (run.test == "biaxial")
      for (const CurveRow& r : run.curve)
        if (r.step <= snap.step) side = 0.5 * r.lateral_strain * (m.right - m.left);
    const double left = f.px(m.left + mag * side), right = f.px(m.right - mag * side);
    push_rect(sc.triangles, left - wt, top_face, left, bottom_face, kPlaten);
    push_rect(sc.triangles, right, top_face, right + wt, bottom_face, kPlaten);
  }

  // cracks: a segment across each broken beam at its midpoint, about a particle diameter long.
  // Pre-broken beams (defects, status 3) first, as thin grey segments, so that a crack drawn
  // next to one lies over it.
  size_t broken = 0, prebroken = 0;
  for (size_t b = 0; b < m.nb(); ++b) {
    if (snap.beam_status[b] != 3) continue;
    ++prebroken;
    const int i = m.beam_i[b], j = m.beam_j[b];
    const double xi = f.px(X[i]), yi = f.py(Y[i]), xj = f.px(X[j]), yj = f.py(Y[j]);
    if (!std::isfinite(xi + yi + xj + yj)) continue;
    double dx = xj - xi, dy = yj - yi, len = std::hypot(dx, dy);
    if (!(len > 1e-9)) dx = 1, dy = 0, len = 1;
    const double d = (m.radius[i] + m.radius[j]) * f.scale, L = kCrackLength * d;
    const double wpx = std::max(vel ? 1.0 : 1.5, (vel ? 0.04 : 0.06) * d);
    push_segment(sc.triangles, 0.5 * (xi + xj), 0.5 * (yi + yj), -dy / len, dx / len, 0.5 * L, 0.5 * wpx,
                 vel ? kPaleDefect : kDefect);
  }
  for (size_t b = 0; b < m.nb(); ++b) {
    const uint8_t status = snap.beam_status[b];
    if (!status || status == 3) continue;
    ++broken;
    const int i = m.beam_i[b], j = m.beam_j[b];
    const double xi = f.px(X[i]), yi = f.py(Y[i]), xj = f.px(X[j]), yj = f.py(Y[j]);
    if (!std::isfinite(xi + yi + xj + yj)) continue;  // a blown-up state: not drawn
    double dx = xj - xi, dy = yj - yi, len = std::hypot(dx, dy);
    if (!(len > 1e-9)) dx = 1, dy = 0, len = 1;
    // the edge shared by the two particles' hexagonal cells is d / sqrt(3) long; a little more,
    // so that the segments of neighbouring broken beams join into one line
    const double d = (m.radius[i] + m.radius[j]) * f.scale, L = kCrackLength * d;
    const double wpx = std::max(vel ? 1.0 : 1.6, (vel ? 0.07 : 0.12) * d);
    // the segment runs across the beam: along the perpendicular (-dy, dx)
    push_segment(sc.triangles, 0.5 * (xi + xj), 0.5 * (yi + yj), -dy / len, dx / len, 0.5 * L, 0.5 * wpx,
                 vel ? kPaleCrack : crack_rgb(run, st, b, status, snap.step));
  }

  // acoustic-emission events up to this frame's step: circles from 0.5 to 2 diameters across the
  // run's magnitude range, the same size in every frame; with magnification, moved with the
  // nearest particle's magnified displacement (events.csv has the centroid at break, unmagnified)
  size_t events_drawn = 0;
  if (!vel && st.events) {
    double lo = INFINITY, hi = -INFINITY;
    for (const EventRow& e : *st.events)
      if (std::isfinite(event_magnitude(e))) lo = std::min(lo, event_magnitude(e)), hi = std::max(hi, event_magnitude(e));
    const double d = run.diameter * f.scale, width = std::max(1.2, 0.06 * d);
    for (const EventRow& e : *st.events) {
      if (e.step > snap.step) continue;
      ++events_drawn;
      const double mw = event_magnitude(e);
      const double t = std::isfinite(mw) && hi > lo ? (mw - lo) / (hi - lo) : 1.0;
      double x = e.x, y = e.y;
      if (mag != 1) {
        size_t near = 0;
        double best = INFINITY;
        for (size_t p = 0; p < m.np(); ++p) {
          const double dist = std::hypot(m.x0[p] + snap.ux[p] - e.x, m.y0[p] + snap.uy[p] - e.y);
          if (dist < best) best = dist, near = p;
        }
        if (m.np()) x += (mag - 1) * snap.ux[near], y += (mag - 1) * snap.uy[near];
      }
      if (std::isfinite(f.px(x) + f.py(y))) push_ring(sc.triangles, f.px(x), f.py(y), d * (0.25 + 0.75 * t), width, kEventRing);
    }
  }

  // velocity arrows
  double vmax = 0, cell = 0;
  size_t capped = 0;
  bool loose = false;
  if (vel) {
    // particles with no intact beam left are loose: thrown off by the fracture, they can be
    // orders of magnitude faster than the specimen and would shrink every other arrow to nothing
    std::vector<uint8_t> bonded(m.np(), 0);
    for (size_t b = 0; b < m.nb(); ++b)
      if (!snap.beam_status[b]) bonded[m.beam_i[b]] = bonded[m.beam_j[b]] = 1;
    const size_t n_bonded = static_cast<size_t>(std::count(bonded.begin(), bonded.end(), 1));
    if (n_bonded == 0) bonded.assign(m.np(), 1);  // nothing bonded (or no beams): every particle counts
    loose = n_bonded > 0 && n_bonded < m.np();
    auto speed_of = [&](const Arrow& a) { return st.full_velocity ? std::hypot(a.vx, a.vy) : std::abs(a.vx); };
    std::vector<Arrow> arrows;
    if (m.np() <= kArrowsPerParticleMax) {
      // an arrow per particle; the scale is the bonded ones' 95th percentile, faster ones clipped
      std::vector<double> speeds;
      for (size_t p = 0; p < m.np(); ++p) {
        arrows.push_back({X[p], Y[p], snap.vx[p], snap.vy[p]});
        if (bonded[p]) speeds.push_back(speed_of(arrows.back()));
      }
      vmax = arrow_scale(speeds);
      for (const Arrow& a : arrows) capped += speed_of(a) > vmax;
    } else {
      // an arrow per cell of a grid over the rest positions: the mean of its bonded particles
      const double W = m.right - m.left, H = m.top - m.bottom;
      // at most 2500 cells along a side, also for a sliver of a specimen (a valid one is never
      // 2500 times longer than wide, so the side bounds change nothing there)
      cell = std::max({2 * run.diameter, std::sqrt(W * H / 2500.0), W / 2500, H / 2500});
      const int nx = std::max(1, static_cast<int>(std::ceil(W / cell))), ny = std::max(1, static_cast<int>(std::ceil(H / cell)));
      struct Sum {
        double x = 0, y = 0, vx = 0, vy = 0;
        int n = 0;
      };
      std::vector<Sum> sums(static_cast<size_t>(nx) * ny);
      for (size_t p = 0; p < m.np(); ++p) {
        if (!bonded[p]) continue;
        // clamped before the cast: a rest position may lie far outside the specimen box
        const int cx = static_cast<int>(std::clamp(std::floor((m.x0[p] - m.left) / cell), 0.0, nx - 1.0));
        const int cy = static_cast<int>(std::clamp(std::floor((m.y0[p] - m.bottom) / cell), 0.0, ny - 1.0));
        Sum& s = sums[static_cast<size_t>(cy) * nx + cx];
        s.x += X[p], s.y += Y[p], s.vx += snap.vx[p], s.vy += snap.vy[p], ++s.n;
      }
      std::vector<double> speeds;
      for (const Sum& s : sums)
        if (s.n) {
          arrows.push_back({s.x / s.n, s.y / s.n, s.vx / s.n, s.vy / s.n});
          speeds.push_back(speed_of(arrows.back()));
        }
      vmax = arrow_scale(speeds);
      for (const Arrow& a : arrows) capped += speed_of(a) > vmax;
    }
    const double spacing = (cell > 0 ? cell : run.diameter) * f.scale;
    const double lmax = 0.9 * spacing, width = std::clamp(0.12 * spacing, 1.0, 0.12 * spacing + 1.0);
    if (vmax > 0 && std::isfinite(vmax))
      for (const Arrow& a : arrows) {
        double ux, uy;
        const double v = speed_of(a);
        if (!(v > 0) || !std::isfinite(v)) continue;
        if (st.full_velocity) {
          ux = a.vx / v, uy = -a.vy / v;  // pixel y points down
        } else {
          ux = a.vx >= 0 ? 1 : -1, uy = 0;
        }
        const double len = lmax * std::min(1.0, v / vmax);
        if (len < 1.5 || !std::isfinite(f.px(a.x) + f.py(a.y))) continue;
        push_arrow(sc.triangles, f.px(a.x), f.py(a.y), ux, uy, len, width, std::max(3.0 * width, 0.32 * lmax),
                   a.vx >= 0 ? kRightward : kLeftward);
      }
  }

  Image im = gl.draw(sc);

  // header: stage, displacement, load; then a smaller line of context
  const int dec = run_mm_decimals(run);
  const SnapshotEntry& e = run.snapshots[snapshot];
  if (f.header_h > 0) {
    const double base1 = f.pad + text_ascent(style(f.font_px));
    double x = f.pad;
    if (!tag.empty()) {
      draw_text(im, x, base1, tag, style(f.font_px, kInk, Weight::bold));
      x += text_width(tag + "  ", style(f.font_px, kInk, Weight::bold));
    }
    draw_text(im, x, base1, "d = " + mm(snap.platen_displacement, dec) + "    F = " + kN(snap.load), style(f.font_px));
    // the parts that fit, chosen with the run's largest numbers so that every frame of the run
    // shows the same parts
    const SnapshotEntry& last = run.snapshots.back();
    auto parts_of = [&](size_t nbroken, size_t nprebroken, size_t nevents, int index, int64_t step, double time) {
      std::vector<std::string> p;
      if (vel)
        p.push_back(st.full_velocity ? "velocity (vx, vy)" : "horizontal velocity vx");
      else
        p.push_back(std::to_string(nbroken) + (nbroken == 1 ? " broken beam" : " broken beams"));
      if (!vel && st.defects) p.push_back(std::to_string(nprebroken) + " pre-broken");
      if (!vel && st.events) p.push_back(std::to_string(nevents) + (nevents == 1 ? " AE event" : " AE events") + " (circles by Mw)");
      if (mag != 1) p.push_back("displacements \u00d7" + general(mag));
      p.push_back("snapshot " + std::to_string(index));
      p.push_back("step " + std::to_string(step));
      p.push_back("t = " + sig(time * 1e3, 4) + " ms");
      return p;
    };
    const std::vector<std::string> parts = parts_of(broken, prebroken, events_drawn, e.index, snap.step, snap.time);
    const size_t all_events = st.events ? std::max<size_t>(st.events->size(), 10) : 0;
    const std::vector<std::string> widest = parts_of(std::max<size_t>(m.nb(), 10), std::max<size_t>(m.nb(), 10),
                                                     all_events, std::max(last.index, 10),
                                                     std::max<int64_t>(run.last_step, 10), -last.time * 1.0001);
    const TextStyle ss = style(f.small_px, kGreyInk);
    std::string line, probe;
    for (size_t k = 0; k < parts.size(); ++k) {
      probe += (k ? "  \u00b7  " : "") + widest[k];
      if (text_width(probe, ss) > f.w - 2 * f.pad) break;
      line += (k ? "  \u00b7  " : "") + parts[k];
    }
    draw_text(im, f.pad, base1 + text_descent(style(f.font_px)) + 0.35 * f.font_px + text_ascent(ss), line, ss);
  }

  // footer: legend and scale bar
  if (f.footer_h > 0) {
    const int y0 = f.h - f.footer_h, x0 = f.pad, w = f.w - 2 * f.pad;
    if (!vel) {
      std::vector<std::pair<int64_t, std::string>> now;
      if (st.stage_colours) now.push_back({snap.step, "this frame"});
      draw_crack_legend(im, x0, y0, w, run, f, st, now);
    } else {
      const int s = f.small_px, rh = legend_row_height(s);
      const TextStyle ts = style(s);
      const double base1 = y0 + 0.5 * rh + 0.36 * s, sw = 2.2 * s, aw = std::max(1.5, 0.14 * s);
      double x = x0;
      for (int k = 0; k < 2; ++k) {
        const double yc = base1 - 0.36 * s;
        if (k == 0)
          draw::arrow(im, x, yc, x + sw, yc, aw, kRightward);
        else
          draw::arrow(im, x + sw, yc, x, yc, aw, kLeftward);
        x += sw + 0.4 * s;
        const std::string name = k == 0 ? "vx > 0 (moving right)" : "vx < 0 (moving left)";
        draw_text(im, x, base1, name, ts);
        x += text_width(name, ts) + 1.2 * s;
      }
      if (x0 + w - x >= scale_bar_min_width(s)) scale_bar(&im, x0 + w, base1, f, x0 + w - x);
      const double base2 = base1 + rh, yc = base2 - 0.36 * s;
      const std::string comp = st.full_velocity ? "|v|" : "|vx|";
      std::string text;
      if (vmax > 0 && std::isfinite(vmax)) {
        const double spacing = (cell > 0 ? cell : run.diameter) * f.scale, lmax = 0.9 * spacing;
        draw::arrow(im, x0, yc, x0 + lmax, yc, std::max(1.0, std::min(0.12 * spacing, 0.12 * spacing + 1.0)), kInk);
        const double room = x0 + w - (x0 + lmax + 0.3 * s);
        std::vector<std::string> texts;
        // the scale: the 95th percentile; faster arrows are clipped at this length
        const std::string n = std::to_string(capped);
        const std::string clipped = capped == 0 ? "" : "; " + n + (capped == 1 ? " faster one clipped" : " faster ones clipped");
        if (cell > 0) {
          const std::string what = " of the means over " + length_label(cell) + " cells";
          texts = {" = " + speed(vmax) + " (95th percentile of " + comp + what + (loose ? ", loose particles left out" : "") +
                       clipped + ")",
                   " = " + speed(vmax) + " (95th percentile of " + comp + what + clipped + ")",
                   " = " + speed(vmax) + " (95th pct. cell mean" + clipped + ")", " = " + speed(vmax) + " (95th pct.)",
                   " = " + speed(vmax)};
        } else {
          texts = {" = " + speed(vmax) + " (95th percentile of " + comp + (loose ? " of bonded particles" : "") + clipped + ")",
                   " = " + speed(vmax) + " (95th pct." + (capped ? "; " + n + " clipped)" : ")"), " = " + speed(vmax) + " (95th pct.)",
                   " = " + speed(vmax)};
        }
        text = texts.back();
        for (const std::string& t : texts)
          if (text_width(t, ts) <= room) {
            text = t;
            break;
          }
        draw_text(im, x0 + lmax + 0.3 * s, base2, text, ts);
      } else {
        draw_text(im, x0, base2, "all particles at rest (" + comp + " = 0)", ts);
      }
    }
  }
  return im;
}

namespace {
// a displacement far beyond any run, e.g. --at 1e21: "1e+21 mm", not 22 digits
std::string far_mm(double metres) {
  char s[32];
  std::snprintf(s, sizeof s, "%.4g mm", metres * 1e3);
  return s;
}
}  // namespace

std::vector<size_t> choose_stages(const std::vector<SnapshotEntry>& index, int frames, const std::vector<double>& at,
                                  std::vector<std::string>* notes) {
  std::vector<size_t> out;
  if (index.empty()) return out;
  double dmax = 0, dmin = INFINITY;
  for (const SnapshotEntry& e : index) dmax = std::max(dmax, e.displacement), dmin = std::min(dmin, e.displacement);
  std::vector<double> targets = at;
  if (targets.empty())
    for (int k = 1; k <= frames; ++k) targets.push_back(dmax * k / frames);
  const int dec = mm_decimals(dmax);
  for (double d : targets) {
    // beyond the run's range the nearest snapshot is the one at its end; clamped first, since
    // far beyond (1e18 m) every distance rounds to the same double and the first would win
    const double c = std::clamp(d, std::min(dmin, dmax), dmax);
    size_t best = 0;
    for (size_t k = 1; k < index.size(); ++k)
      if (std::abs(index[k].displacement - c) < std::abs(index[best].displacement - c)) best = k;
    if (!at.empty() && notes && d > dmax * 1.001 + 1e-15)
      notes->push_back("--at " + (d * 1e3 < 1e9 ? mm(d, dec) : far_mm(d)) +
                       " is beyond the run's last snapshot (" + mm(dmax, dec) + "); drawing the nearest, " +
                       (best + 1 == index.size() ? "the last snapshot, " : "snapshot ") +
                       std::to_string(index[best].index) + " at " + mm(index[best].displacement, dec));
    out.push_back(best);
  }
  std::sort(out.begin(), out.end());
  const size_t asked = out.size();
  out.erase(std::unique(out.begin(), out.end()), out.end());
  if (notes && out.size() < asked)
    notes->push_back(std::to_string(asked) + " stages asked for, but only " + std::to_string(out.size()) +
                     " distinct snapshots lie nearest; drawing " + std::to_string(out.size()));
  return out;
}

std::vector<size_t> choose_curve_stages(const std::vector<SnapshotEntry>& index, const std::vector<CurveRow>& curve,
                                        int frames, std::vector<std::string>* names) {
  if (index.empty() || frames <= 0) return {};
  // no failure peak (a load that never fell 10 %: still rising, or hardening): nothing to
  // straddle, the stages evenly spread as before
  const int pk = failure_peak_row(curve);
  if (pk < 0 || !(curve[pk].load > 0)) {
    std::vector<std::string> unused;
    const std::vector<size_t> even = choose_stages(index, frames, {}, &unused);
    if (names) names->assign(even.size(), "");
    return even;
  }
  const CurveRow& peak = curve[pk];
  const size_t none = index.size();
  size_t before = none, at = 0, soft = none, lowest = none;
  for (size_t k = 0; k < index.size(); ++k) {
    const SnapshotEntry& e = index[k];
    if (e.step < peak.step && e.load <= 0.8 * peak.load && e.step > 0) before = k;
    // nearest by step; a tie goes to the later one (at or past the peak)
    if (std::llabs(e.step - peak.step) <= std::llabs(index[at].step - peak.step)) at = k;
    if (e.step > peak.step && k + 1 < index.size()) {
      if (soft == none && e.load <= 0.5 * peak.load) soft = k;
      if (lowest == none || e.load < index[lowest].load) lowest = k;
    }
  }
  if (soft == none) soft = lowest;
  const size_t end = index.size() - 1;
  std::vector<std::pair<size_t, const char*>> picks;
  auto pick = [&](size_t k, const char* name) {
    if (k != none) picks.push_back({k, name});
  };
  if (frames >= 3) pick(before, "before the peak");
  if (frames >= 2) pick(at, "at the peak");
  if (frames >= 4) pick(soft, "softening");
  pick(end, "the end");
  if (frames > 4) {
    std::vector<std::string> unused;
    for (size_t k : choose_stages(index, frames - 4, {}, &unused)) pick(k, "");
  }
  std::sort(picks.begin(), picks.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<size_t> out;
  if (names) names->clear();
  for (const auto& [k, name] : picks) {
    if (!out.empty() && out.back() == k) {
      if (names && names->back().empty()) names->back() = name;  // a named stage names the snapshot
      continue;
    }
    out.push_back(k);
    if (names) names->push_back(name);
  }
  return out;
}

}  // namespace bp2d::render
