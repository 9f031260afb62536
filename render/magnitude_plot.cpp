// SPDX-License-Identifier: MIT
#include "render/magnitude_plot.h"

#include <algorithm>
#include <cmath>

#include "render/format.h"
#include "render/plot.h"
#include "render/text.h"

namespace bp2d::render {
namespace {

constexpr Rgb kInk{30, 30, 30}, kAxis{60, 60, 60}, kGrid{232, 232, 232}, kPoints{31, 78, 160}, kFit{214, 39, 40};

TextStyle style(int px, Align a = Align::left, Weight w = Weight::regular, Rgb c = kInk) {
  TextStyle s;
  s.px = px, s.align = a, s.weight = w, s.colour = c;
  return s;
}

// the axis ends of a log axis on 1, 2 or 5 x 10^k around the data (as fractal_plot.cpp)
double snap_down(double lg) {
  const double d = std::floor(lg);
  for (double m : {5.0, 2.0, 1.0})
    if (d + std::log10(m) <= lg + 1e-9) return d + std::log10(m);
  return d;
}
double snap_up(double lg) {
  const double d = std::floor(lg);
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (d + std::log10(m) >= lg - 1e-9) return d + std::log10(m);
  return d + 1;
}

}  // namespace

Image draw_magnitude_plot(const std::string& name, const std::vector<double>& all, int width) {
  std::vector<double> m;
  for (double v : all)
    if (std::isfinite(v)) m.push_back(v);
  std::sort(m.begin(), m.end());
  const size_t n = m.size();
  const double b = b_value(m);

  const int W = width, H = static_cast<int>(std::lround(0.75 * width));
  Image im(W, H);
  const int f = std::clamp(static_cast<int>(std::lround(W / 50.0)), 10, 36), fs = std::max(8, static_cast<int>(std::lround(0.85 * f)));
  const double L = 4.2 * f, R = W - 1.2 * f, T = 2.6 * f, B = H - 4.0 * f;
  const double aw = std::max(1.0, f / 12.0), tick = 0.45 * f;
  draw_text(im, 0.5 * (L + R), H - 0.6 * f - text_descent(style(f)), "moment magnitude Mw", style(f, Align::centre));
  draw_text_up(im, 0.6 * f + text_ascent(style(f)), 0.5 * (T + B), "events with magnitude \u2265 Mw, N", style(f, Align::centre));
  draw_text(im, L, 0.5 * f + text_ascent(style(f, Align::left, Weight::bold)),
            name + ": magnitude\u2013frequency of the acoustic emission", style(f, Align::left, Weight::bold));
  if (n == 0) {
    // a run without a break: the frame, and why it is empty
    draw::rect_outline(im, L - aw, T - aw, R + aw, B + aw, aw, kAxis);
    draw_text(im, 0.5 * (L + R), 0.5 * (T + B), "no events: no beam broke (events.csv lists none)", style(f, Align::centre));
    return im;
  }

  // the Gutenberg-Richter line of Aki's b through (Mw_min, n), over the events' range
  const double lo = m.front(), hi = m.back(), lgn = std::log10(static_cast<double>(n));
  const double fit_hi = b > 0 ? lgn - b * (hi - lo) : lgn;
  const double pad = hi > lo ? 0.05 * (hi - lo) : 0.1;
  const std::vector<double> xt = nice_ticks(lo - pad, hi + pad, 6);
  const double x_lo = std::min(lo - pad, xt.front()), x_hi = std::max(hi + pad, xt.back());
  const double y_hi = snap_up(lgn + 0.02), y_lo = snap_down(std::max(-3.0, std::min(0.0, fit_hi)) - 0.02);
  auto X = [&](double v) { return L + (v - x_lo) / (x_hi - x_lo) * (R - L); };
  auto Y = [&](double lg) { return B - (lg - y_lo) / (y_hi - y_lo) * (B - T); };

  const double step = xt.size() > 1 ? xt[1] - xt[0] : 1;
  const int dec = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6);
  for (double v : xt) {
    if (v < x_lo - 1e-9 || v > x_hi + 1e-9) continue;
    draw::rect(im, X(v) - 0.5, T, X(v) + 0.5, B, kGrid);
    draw::rect(im, X(v) - 0.5 * aw, B, X(v) + 0.5 * aw, B + tick, kAxis);
    draw_text(im, X(v), B + tick + 0.4 * f + text_ascent(style(fs)), fixed(v, dec), style(fs, Align::centre));
  }
  for (double d = std::floor(y_lo); d <= y_hi + 1e-9; d += 1)
    for (double k : {1.0, 2.0, 5.0}) {
      const double lg = d + std::log10(k);
      if (lg < y_lo - 1e-9 || lg > y_hi + 1e-9) continue;
      draw::rect(im, L, Y(lg) - 0.5, R, Y(lg) + 0.5, kGrid);
      draw::rect(im, L - tick, Y(lg) - 0.5 * aw, L, Y(lg) + 0.5 * aw, kAxis);
      const double v = std::pow(10.0, lg);
      draw_text(im, L - tick - 0.4 * f, Y(lg) + 0.36 * fs, v >= 1 ? fixed(v, 0) : general(v, 3), style(fs, Align::right));
    }
  draw::rect_outline(im, L - aw, T - aw, R + aw, B + aw, aw, kAxis);

  if (b > 0) {
    // clipped where it leaves the axis at the bottom
    const double m_end = fit_hi >= y_lo ? hi : lo + (lgn - y_lo) / b;
    draw::line(im, X(lo), Y(lgn), X(m_end), Y(lgn - b * (m_end - lo)), std::max(1.5, 0.12 * f), kFit);
  }
  // N(>= M) at each event: the events at or above its magnitude (ties share the largest count)
  for (size_t k = 0; k < n; ++k) {
    const size_t first = static_cast<size_t>(std::lower_bound(m.begin(), m.end(), m[k]) - m.begin());
    draw::disc(im, X(m[k]), Y(std::log10(static_cast<double>(n - first))), 0.24 * f, kPoints);
  }

  // legend, top right (the points fall to the bottom right)
  double ly = T + 0.8 * f + text_ascent(style(fs));
  const std::string points = std::to_string(n) + (n == 1 ? " event" : " events") + ", Mw " + fixed(lo, 2) + " to " + fixed(hi, 2);
  const std::string line = b > 0 ? "Gutenberg\u2013Richter, Aki's b = " + fixed(b, 2)
                                 : "b not estimated (" + std::string(n < kMinEventsForB ? "fewer than 10 events" : "all magnitudes equal") + ")";
  for (int k = 0; k < 2; ++k) {
    const std::string& text = k == 0 ? points : line;
    const double tw = text_width(text, style(fs)), x1 = R - 1.0 * f - tw - 0.6 * f;
    if (k == 0)
      draw::disc(im, x1 - 0.7 * f, ly - 0.3 * fs, 0.24 * f, kPoints);
    else if (b > 0)
      draw::line(im, x1 - 1.4 * f, ly - 0.3 * fs, x1, ly - 0.3 * fs, std::max(1.5, 0.12 * f), kFit);
    draw_text_halo(im, R - 1.0 * f, ly, text, style(fs, Align::right), 2);
    ly += 1.35 * fs;
  }
  return im;
}

}  // namespace bp2d::render
