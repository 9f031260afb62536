// SPDX-License-Identifier: MIT
#include "render/fractal_plot.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include "render/format.h"
#include "render/run_files.h"
#include "render/text.h"

namespace bp2d::render {
namespace {

constexpr Rgb kInk{30, 30, 30}, kAxis{60, 60, 60}, kGrid{232, 232, 232};
constexpr Rgb kSeries[] = {{31, 78, 160}, {214, 39, 40}, {44, 160, 44}, {148, 103, 189}, {255, 127, 14},
                           {23, 190, 207}, {140, 86, 75}, {127, 127, 127}};

TextStyle style(int px, Align a = Align::left, Weight w = Weight::regular, Rgb c = kInk) {
  TextStyle s;
  s.px = px, s.align = a, s.weight = w, s.colour = c;
  return s;
}

// a point on the log-log axes: a positive count, and both logarithms finite
bool drawn(const FractalSeries& s, size_t k) {
  return s.boxes[k] > 0 && std::isfinite(std::log10(s.eps_m[k] * 1e3)) && std::isfinite(std::log10(s.boxes[k]));
}

// least squares of log N on log eps: D = -slope
void fit(const FractalSeries& s, double& slope, double& icpt) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  for (size_t k = 0; k < s.eps_m.size(); ++k) {
    if (!drawn(s, k)) continue;
    const double x = std::log10(s.eps_m[k] * 1e3), y = std::log10(s.boxes[k]);
    sx += x, sy += y, sxx += x * x, sxy += x * y, ++n;
  }
  const double den = n * sxx - sx * sx;
  slope = den > 0 ? (n * sxy - sx * sy) / den : 0;
  icpt = n > 0 ? (sy - slope * sx) / n : 0;
}

}  // namespace

std::vector<std::pair<std::string, FractalSeries>> read_fractal_boxes(const std::string& dir) {
  std::vector<std::pair<std::string, FractalSeries>> out;
  // one series per stage, even when its rows are not together: the series drawn stay as few as
  // the stages
  std::map<std::string, size_t> at;
  for (const BoxCountRow& r : read_box_counts(dir)) {
    const auto [it, added] = at.emplace(r.stage, out.size());
    if (added) out.push_back({r.stage, {}});
    out[it->second].second.eps_m.push_back(r.eps);
    out[it->second].second.boxes.push_back(r.boxes);
  }
  return out;
}

Image draw_fractal_plot(const std::string& name, const std::vector<FractalSeries>& all, int width) {
  std::vector<FractalSeries> series;
  for (const FractalSeries& s : all) {
    int n = 0;
    for (size_t k = 0; k < s.eps_m.size() && k < s.boxes.size() && n < 2; ++k) n += drawn(s, k);
    if (n >= 2 && s.eps_m.size() == s.boxes.size()) series.push_back(s);
  }
  if (series.empty()) throw std::invalid_argument("no stage with cracks to count");
  const int W = width, H = static_cast<int>(std::lround(0.75 * width));
  Image im(W, H);
  const int f = std::clamp(static_cast<int>(std::lround(W / 50.0)), 10, 36), fs = std::max(8, static_cast<int>(std::lround(0.85 * f)));

  // decades that hold every point
  double ex_lo = INFINITY, ex_hi = -INFINITY, ny_lo = INFINITY, ny_hi = -INFINITY;
  for (const FractalSeries& s : series)
    for (size_t k = 0; k < s.eps_m.size(); ++k) {
      if (!drawn(s, k)) continue;
      ex_lo = std::min(ex_lo, std::log10(s.eps_m[k] * 1e3)), ex_hi = std::max(ex_hi, std::log10(s.eps_m[k] * 1e3));
      ny_lo = std::min(ny_lo, std::log10(s.boxes[k])), ny_hi = std::max(ny_hi, std::log10(s.boxes[k]));
    }
  // axis ends on 1, 2 or 5 x 10^k around the data, grid and labels at every such value
  auto snap_down = [](double lg) {
    const double d = std::floor(lg);
    for (double m : {5.0, 2.0, 1.0})
      if (d + std::log10(m) <= lg + 1e-9) return d + std::log10(m);
    return d;
  };
  auto snap_up = [](double lg) {
    const double d = std::floor(lg);
    for (double m : {1.0, 2.0, 5.0, 10.0})
      if (d + std::log10(m) >= lg - 1e-9) return d + std::log10(m);
    return d + 1;
  };
  const double x_lo = snap_down(ex_lo - 0.02), x_hi = snap_up(ex_hi + 0.02);
  const double y_lo = snap_down(ny_lo - 0.02), y_hi = snap_up(ny_hi + 0.02);
  const double L = 4.2 * f, R = W - 1.2 * f, T = 2.6 * f, B = H - 4.0 * f;
  auto X = [&](double lg) { return L + (lg - x_lo) / (x_hi - x_lo) * (R - L); };
  auto Y = [&](double lg) { return B - (lg - y_lo) / (y_hi - y_lo) * (B - T); };
  const double aw = std::max(1.0, f / 12.0), tick = 0.45 * f;
  auto label = [](double v) { return v >= 1 ? fixed(v, 0) : general(v, 3); };
  auto grid_values = [](double lo, double hi) {
    std::vector<double> v;
    // lo and hi are finite logarithms of doubles: at most some 700 decades
    for (double d = std::floor(lo); d <= hi + 1e-9 && v.size() < 3000; d += 1)
      for (double m : {1.0, 2.0, 5.0}) {
        const double lg = d + std::log10(m);
        if (lg >= lo - 1e-9 && lg <= hi + 1e-9) v.push_back(lg);
      }
    return v;
  };
  for (double lg : grid_values(x_lo, x_hi)) {
    draw::rect(im, X(lg) - 0.5, T, X(lg) + 0.5, B, kGrid);
    draw::rect(im, X(lg) - 0.5 * aw, B, X(lg) + 0.5 * aw, B + tick, kAxis);
    draw_text(im, X(lg), B + tick + 0.4 * f + text_ascent(style(fs)), label(std::pow(10.0, lg)), style(fs, Align::centre));
  }
  for (double lg : grid_values(y_lo, y_hi)) {
    draw::rect(im, L, Y(lg) - 0.5, R, Y(lg) + 0.5, kGrid);
    draw::rect(im, L - tick, Y(lg) - 0.5 * aw, L, Y(lg) + 0.5 * aw, kAxis);
    draw_text(im, L - tick - 0.4 * f, Y(lg) + 0.36 * fs, label(std::pow(10.0, lg)), style(fs, Align::right));
  }
  draw::rect_outline(im, L - aw, T - aw, R + aw, B + aw, aw, kAxis);
  draw_text(im, 0.5 * (L + R), H - 0.6 * f - text_descent(style(f)), "box size \u03b5 [mm]", style(f, Align::centre));
  draw_text_up(im, 0.6 * f + text_ascent(style(f)), 0.5 * (T + B), "boxes holding crack N", style(f, Align::centre));
  draw_text(im, L, 0.5 * f + text_ascent(style(f, Align::left, Weight::bold)),
            name + ": fractal dimension of the crack pattern (D = \u2212slope)", style(f, Align::left, Weight::bold));

  // points, fitted lines, and a legend with the slopes (top right, where N is small: bottom left
  // is where the lines start, so the legend goes top right)
  double ly = T + 0.8 * f + text_ascent(style(fs));
  for (size_t k = 0; k < series.size(); ++k) {
    const Rgb c = kSeries[k % std::size(kSeries)];
    const FractalSeries& s = series[k];
    double slope, icpt;
    fit(s, slope, icpt);
    draw::line(im, X(ex_lo), Y(icpt + slope * ex_lo), X(ex_hi), Y(icpt + slope * ex_hi), std::max(1.5, 0.12 * f), c);
    for (size_t i = 0; i < s.eps_m.size(); ++i)
      if (drawn(s, i)) draw::disc(im, X(std::log10(s.eps_m[i] * 1e3)), Y(std::log10(s.boxes[i])), 0.28 * f, c);
    const std::string text = s.label + ":  D = " + fixed(-slope, 2);
    const double tw = text_width(text, style(fs));
    draw::line(im, R - 1.0 * f - tw - 2.0 * f, ly - 0.3 * fs, R - 1.0 * f - tw - 0.6 * f, ly - 0.3 * fs,
               std::max(1.5, 0.12 * f), c);
    draw_text_halo(im, R - 1.0 * f, ly, text, style(fs, Align::right), 2);
    ly += 1.35 * fs;
  }
  return im;
}

}  // namespace bp2d::render
