// SPDX-License-Identifier: MIT
#include "render/plot.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "render/format.h"
#include "render/text.h"

namespace bp2d::render {
namespace {

constexpr Rgb kInk{30, 30, 30}, kAxis{60, 60, 60}, kGrid{232, 232, 232}, kCurve{31, 78, 160}, kPeak{214, 39, 40};
constexpr Rgb kStageLine{175, 175, 175}, kLargest{150, 90, 20};

struct AxisNames {
  std::string load, stress;
};
// the test's own load and stress (the curve's stress_Pa column is the test's: engine/setup/lab_tests.cpp)
AxisNames axis_names(const std::string& test) {
  if (test == "tension") return {"load on the grips", "tensile stress"};
  if (test == "brazilian") return {"load on the platens", "splitting tensile stress 2P/(\u03c0Dt)"};
  if (test == "bending") return {"load at mid-span", "flexural stress 3PL/(2th\u00b2)"};
  if (test == "biaxial" || test == "confined") return {"axial load on the platens", "axial compressive stress"};
  return {"load on the platens", "compressive stress"};
}

TextStyle style(int px, Align a = Align::left, Weight w = Weight::regular, Rgb c = kInk) {
  TextStyle s;
  s.px = px, s.align = a, s.weight = w, s.colour = c;
  return s;
}

double nice_step(double range, int target) {
  const double raw = range / std::max(1, target);
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * p >= raw * (1 - 1e-9)) return m * p;
  return 10 * p;
}

int decimals_for(double step) {  // enough decimals to tell ticks `step` apart
  int d = 0;
  while (d < 8 && std::abs(std::round(step * std::pow(10.0, d)) - step * std::pow(10.0, d)) > 1e-6 * std::pow(10.0, d))
    ++d;
  return d;
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> t;
  if (!(hi > lo) || !std::isfinite(hi - lo)) return {lo};
  const double step = nice_step((hi - lo) * (1 - 1e-3), target);
  if (!(step > 0) || !std::isfinite(step)) return {lo};
  // a step too small to move v (a range of a few ulps far from 0) must not loop forever
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + 1e-9 * step && t.size() < 1000; v += step) {
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
    if (v + step == v) break;
  }
  return t;
}

Image draw_curve_plot(const RunData& run, const std::vector<PlotMark>& stages, int width) {
  if (run.curve.empty()) throw std::invalid_argument("curve.csv has no rows");
  const int W = width, H = static_cast<int>(std::lround(0.62 * width));
  Image im(W, H);
  const int f = std::clamp(static_cast<int>(std::lround(W / 55.0)), 10, 36), fs = std::max(8, static_cast<int>(std::lround(0.85 * f)));

  // data in plot units: mm and kN
  double xmax = 0, ymin = 0, ymax = 0;
  size_t peak = 0;
  for (size_t k = 0; k < run.curve.size(); ++k) {
    const CurveRow& r = run.curve[k];
    xmax = std::max(xmax, r.displacement * 1e3);
    ymin = std::min(ymin, r.load * 1e-3), ymax = std::max(ymax, r.load * 1e-3);
    if (r.load > run.curve[peak].load) peak = k;
  }
  if (!(xmax > 0)) xmax = 1;
  if (!(ymax > ymin)) ymax = ymin + 1;
  // axis ends on ticks; a maximum a hair past a tick (0.60005 mm) does not add a whole step
  auto axis = [](double lo, double hi, double& a, double& b) {
    const double step = nice_step((hi - lo) * (1 - 1e-3), 6);
    a = std::floor(lo / step + 1e-3) * step;
    b = std::max(a + step, std::ceil(hi / step - 1e-3) * step);
  };
  double x_lo, x_hi, y_lo, y_hi;
  axis(0, xmax, x_lo, x_hi);
  axis(ymin, ymax * 1.04, y_lo, y_hi);
  const std::vector<double> xt_all = nice_ticks(x_lo, x_hi, 6), yt_all = nice_ticks(y_lo, y_hi, 6);

  // stress axis on the right when curve.csv has stress: stress = k x load
  double k_stress = 0;
  for (const CurveRow& r : run.curve)
    if (std::abs(r.load) > 1e-9 * std::max(1.0, std::abs(run.curve[peak].load)) && r.stress != 0) {
      k_stress = r.stress / r.load;
      break;
    }
  const bool right_axis = k_stress > 0 && std::isfinite(k_stress);

  // margins from the label widths
  const int xdec = decimals_for(xt_all.size() > 1 ? xt_all[1] - xt_all[0] : 1);
  const int ydec = decimals_for(yt_all.size() > 1 ? yt_all[1] - yt_all[0] : 1);
  double ylab_w = 0;
  for (double v : yt_all) ylab_w = std::max(ylab_w, text_width(fixed(v, ydec), style(fs)));
  std::vector<double> st_ticks;
  int sdec = 0;
  double slab_w = 0;
  if (right_axis) {
    const double s_lo = y_lo * 1e3 * k_stress / 1e6, s_hi = y_hi * 1e3 * k_stress / 1e6;  // MPa
    st_ticks = nice_ticks(s_lo, s_hi, 6);
    sdec = decimals_for(st_ticks.size() > 1 ? st_ticks[1] - st_ticks[0] : 1);
    for (double v : st_ticks) slab_w = std::max(slab_w, text_width(fixed(v, sdec), style(fs)));
  }
  const double tick = 0.45 * f;
  const double L = 0.9 * f + 1.4 * f + ylab_w + tick + 0.5 * f;
  const double R = W - (right_axis ? 0.9 * f + 1.4 * f + slab_w + tick + 0.5 * f : 1.2 * f);
  const double T = 2.6 * f, B = H - (tick + 0.4 * f + 1.2 * fs + 0.6 * f + 1.3 * f + 0.6 * f);
  auto X = [&](double v) { return L + (v - x_lo) / (x_hi - x_lo) * (R - L); };
  auto Y = [&](double v) { return B - (v - y_lo) / (y_hi - y_lo) * (B - T); };

  // grid, axes box, ticks and labels
  for (double v : xt_all) draw::rect(im, X(v) - 0.5, T, X(v) + 0.5, B, kGrid);
  for (double v : yt_all) draw::rect(im, L, Y(v) - 0.5, R, Y(v) + 0.5, kGrid);
  if (y_lo < 0) draw::rect(im, L, Y(0) - 0.75, R, Y(0) + 0.75, {170, 170, 170});
  const double aw = std::max(1.0, f / 12.0);
  draw::rect_outline(im, L - aw, T - aw, R + aw, B + aw, aw, kAxis);
  for (double v : xt_all) {
    draw::rect(im, X(v) - 0.5 * aw, B, X(v) + 0.5 * aw, B + tick, kAxis);
    draw_text(im, X(v), B + tick + 0.4 * f + text_ascent(style(fs)), fixed(v, xdec), style(fs, Align::centre));
  }
  for (double v : yt_all) {
    draw::rect(im, L - tick, Y(v) - 0.5 * aw, L, Y(v) + 0.5 * aw, kAxis);
    draw_text(im, L - tick - 0.4 * f, Y(v) + 0.36 * fs, fixed(v, ydec), style(fs, Align::right));
  }
  draw_text(im, 0.5 * (L + R), H - 0.6 * f - text_descent(style(f)), "platen displacement [mm]", style(f, Align::centre));
  const AxisNames names = axis_names(run.test);
  draw_text_up(im, 0.6 * f + text_ascent(style(f)), 0.5 * (T + B), names.load + " [kN]", style(f, Align::centre));
  if (right_axis) {
    for (double v : st_ticks) {
      const double y = Y(v * 1e6 / k_stress / 1e3);
      if (y < T - 0.5 || y > B + 0.5) continue;
      draw::rect(im, R, y - 0.5 * aw, R + tick, y + 0.5 * aw, kAxis);
      draw_text(im, R + tick + 0.4 * f, y + 0.36 * fs, fixed(v, sdec), style(fs));
    }
    draw_text_up(im, W - 0.6 * f - text_descent(style(f)), 0.5 * (T + B), names.stress + " [MPa]", style(f, Align::centre));
  }
  draw_text(im, L, 0.5 * f + text_ascent(style(f, Align::left, Weight::bold)), run.name + ": load\u2013displacement",
            style(f, Align::left, Weight::bold));

  // stages: a dashed line down to the axis, a marker and the tag
  for (const PlotMark& s : stages) {
    const double x = X(s.displacement * 1e3), y = Y(s.load * 1e-3);
    draw::dashed(im, x, y, x, B, std::max(1.0, 0.08 * f), 0.4 * f, 0.3 * f, kStageLine);
  }

  // the curve
  std::vector<std::pair<double, double>> pts;
  pts.reserve(run.curve.size());
  for (const CurveRow& r : run.curve) pts.emplace_back(X(r.displacement * 1e3), Y(r.load * 1e-3));
  draw::polyline(im, pts, std::max(1.5, 0.16 * f), kCurve);

  const int dec = mm_decimals(xmax * 1e-3);
  // the failure peak (summary.json's failure_peak_*), and the largest load when it is another
  // (a broken specimen that jams and climbs past its strength)
  const int fp = failure_peak_row(run.curve);
  const CurveRow& pk = run.curve[fp >= 0 ? static_cast<size_t>(fp) : peak];
  auto with_stress = [&](const CurveRow& r) {
    return kN(r.load) + (right_axis ? " = " + fixed(r.load * k_stress * 1e-6, 2) + " MPa" : std::string()) + " at " +
           mm(r.displacement, dec);
  };
  if (fp >= 0 && run.curve[peak].load > pk.load) {
    const CurveRow& big = run.curve[peak];
    const double bx = X(big.displacement * 1e3), by = Y(big.load * 1e-3);
    draw::disc(im, bx, by, 0.42 * f, kLargest);
    draw::disc(im, bx, by, 0.22 * f, kWhite);
    const TextStyle bs = style(fs, Align::left, Weight::regular, kLargest);
    const std::string bl = "largest load " + with_stress(big);
    const double bw = text_width(bl, bs);
    const double blx = bx + 0.8 * f + bw < R - 0.3 * f ? bx + 0.8 * f : std::max(L + 0.3 * f, bx - 0.8 * f - bw);
    draw_text_halo(im, blx, std::max(T + 0.3 * f + text_ascent(bs), by - 0.55 * f), bl, bs, 2);
  }
  const double px = X(pk.displacement * 1e3), py = Y(pk.load * 1e-3);
  draw::disc(im, px, py, 0.5 * f, kPeak);
  const std::string label = "failure peak " + with_stress(pk);
  const TextStyle ps = style(fs, Align::left, Weight::regular, kPeak);
  const double lw = text_width(label, ps);
  const double lx = px + 0.8 * f + lw < R - 0.3 * f ? px + 0.8 * f : std::max(L + 0.3 * f, px - 0.8 * f - lw);
  // above the peak, unless a stage marker or its tag is in the way: then below
  double ly = std::max(T + 0.3 * f + text_ascent(ps), py - 0.55 * f);
  for (const PlotMark& s : stages) {
    const double x = X(s.displacement * 1e3), y = Y(s.load * 1e-3);
    if (x > lx - f && x < lx + lw + f && y > ly - text_ascent(ps) - 2.2 * f && y < ly + 1.2 * f) {
      ly = py + 0.6 * f + text_ascent(ps);
      break;
    }
  }
  for (const PlotMark& s : stages) {
    const double x = X(s.displacement * 1e3), y = Y(s.load * 1e-3), r = 0.32 * f;
    draw::disc(im, x, y, r + aw, kInk);
    draw::disc(im, x, y, r, kWhite);
    // tag above the marker, or below when the curve's top would cover it
    const double ty = y - r - 0.45 * f > T + f ? y - r - 0.45 * f : y + r + 0.4 * f + text_ascent(style(fs));
    draw_text_halo(im, x, ty, s.tag, style(fs, Align::centre, Weight::bold), 2);
  }

  draw_text_halo(im, lx, ly, label, ps, 2);
  return im;
}

}  // namespace bp2d::render
