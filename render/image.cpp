// SPDX-License-Identifier: MIT
#include "render/image.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bp2d::render {
namespace {

// a pixel bound as an int: a huge or non-finite coordinate (from a damaged run) must not
// overflow the cast; the callers clip to the image anyway
int to_int(double v) {
  if (!(v == v)) return 0;
  return static_cast<int>(std::clamp(v, -1e9, 1e9));
}
bool finite(std::initializer_list<double> vs) {
  for (double v : vs)
    if (!std::isfinite(v)) return false;
  return true;
}

size_t checked_pixels(int width, int height) {
  if (width < 0 || height < 0 || static_cast<uint64_t>(width) * static_cast<uint64_t>(height) > kMaxImagePixels)
    throw std::invalid_argument("an image of " + std::to_string(width) + " x " + std::to_string(height) +
                                " px is more than the renderer draws (" + std::to_string(kMaxImagePixels) +
                                " pixels); give a smaller --width or --height");
  return static_cast<size_t>(width) * static_cast<size_t>(height);
}

}  // namespace

Image::Image(int width, int height, Rgb fill) : w(width), h(height), px(checked_pixels(width, height) * 3) {
  for (size_t i = 0; i < px.size(); i += 3) px[i] = fill.r, px[i + 1] = fill.g, px[i + 2] = fill.b;
}

void Image::blend(int x, int y, Rgb c, float a) {
  if (!inside(x, y) || !(a > 0.f)) return;
  if (a >= 1.f) return set(x, y, c);
  uint8_t* p = &px[(static_cast<size_t>(y) * w + x) * 3];
  auto one = [a](uint8_t dst, uint8_t src) {
    return static_cast<uint8_t>(std::lround(dst + (static_cast<float>(src) - dst) * a));
  };
  p[0] = one(p[0], c.r), p[1] = one(p[1], c.g), p[2] = one(p[2], c.b);
}

void Image::blit(const Image& src, int x, int y) {
  for (int j = 0; j < src.h; ++j) {
    const int ty = y + j;
    if (ty < 0 || ty >= h) continue;
    const int i0 = std::max(0, -x), i1 = std::min(src.w, w - x);
    if (i1 <= i0) continue;
    std::copy_n(&src.px[(static_cast<size_t>(j) * src.w + i0) * 3], (i1 - i0) * 3,
                &px[(static_cast<size_t>(ty) * w + x + i0) * 3]);
  }
}

Rgb mix(Rgb a, Rgb b, double t) {
  t = std::clamp(t, 0.0, 1.0);
  auto m = [t](uint8_t p, uint8_t q) { return static_cast<uint8_t>(std::lround(p + (q - p) * t)); };
  return {m(a.r, b.r), m(a.g, b.g), m(a.b, b.b)};
}

namespace draw {
namespace {

// coverage mask over a pixel box, combined by max so that overlapping pieces of one stroke do
// not darken where they meet, then blended once
struct Mask {
  int x0, y0, w, h;
  std::vector<float> a;
  Mask(double bx0, double by0, double bx1, double by1, const Image& im) {
    x0 = std::max(0, to_int(std::floor(bx0)));
    y0 = std::max(0, to_int(std::floor(by0)));
    const int x1 = std::min(im.w, to_int(std::ceil(bx1)) + 1);
    const int y1 = std::min(im.h, to_int(std::ceil(by1)) + 1);
    w = std::max(0, x1 - x0), h = std::max(0, y1 - y0);
    a.assign(static_cast<size_t>(w) * h, 0.f);
  }
  void capsule(double ax, double ay, double bx, double by, double half) {
    if (!finite({ax, ay, bx, by, half})) return;
    const int i0 = std::max(x0, to_int(std::floor(std::min(ax, bx) - half - 1)));
    const int i1 = std::min(x0 + w - 1, to_int(std::ceil(std::max(ax, bx) + half + 1)));
    const int j0 = std::max(y0, to_int(std::floor(std::min(ay, by) - half - 1)));
    const int j1 = std::min(y0 + h - 1, to_int(std::ceil(std::max(ay, by) + half + 1)));
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    // coverage is 0 beyond half + 1 of the segment: each row visits only the span of the
    // segment within that reach (a long diagonal would otherwise cost its whole bounding box)
    const double reach = half + 1;
    for (int j = j0; j <= j1; ++j) {
      const double py = j + 0.5 - ay;
      double t0 = 0, t1 = 1;
      if (dy != 0) {
        const double ta = (py - reach) / dy, tb = (py + reach) / dy;
        t0 = std::max(0.0, std::min(ta, tb)), t1 = std::min(1.0, std::max(ta, tb));
        if (t0 > t1) continue;
      } else if (std::abs(py) > reach) {
        continue;
      }
      const double xa = ax + std::min(t0 * dx, t1 * dx) - reach, xb = ax + std::max(t0 * dx, t1 * dx) + reach;
      const int ia = std::max(i0, to_int(std::floor(xa - 0.5)) - 1), ib = std::min(i1, to_int(std::ceil(xb - 0.5)) + 1);
      for (int i = ia; i <= ib; ++i) {
        const double px = i + 0.5 - ax;
        double t = len2 > 0 ? (px * dx + py * dy) / len2 : 0.0;
        t = std::clamp(t, 0.0, 1.0);
        const double d = std::hypot(px - t * dx, py - t * dy);
        // strokes thinner than a pixel keep their width as reduced coverage
        const double cov = half < 0.5 ? std::clamp(2 * half * (1.0 - std::max(0.0, d - half)), 0.0, 1.0)
                                      : std::clamp(half + 0.5 - d, 0.0, 1.0);
        float& m = a[static_cast<size_t>(j - y0) * w + (i - x0)];
        m = std::max(m, static_cast<float>(cov));
      }
    }
  }
  void apply(Image& im, Rgb c, float alpha) const {
    for (int j = 0; j < h; ++j)
      for (int i = 0; i < w; ++i) {
        const float m = a[static_cast<size_t>(j) * w + i];
        if (m > 0.f) im.blend(x0 + i, y0 + j, c, m * alpha);
      }
  }
};

double overlap(double a0, double a1, double b0, double b1) { return std::max(0.0, std::min(a1, b1) - std::max(a0, b0)); }

}  // namespace

void rect(Image& im, double x0, double y0, double x1, double y1, Rgb c, float alpha) {
  if (!finite({x0, y0, x1, y1})) return;
  if (x1 < x0) std::swap(x0, x1);
  if (y1 < y0) std::swap(y0, y1);
  const int i0 = std::max(0, to_int(std::floor(x0))), i1 = std::min(im.w - 1, to_int(std::ceil(x1)));
  const int j0 = std::max(0, to_int(std::floor(y0))), j1 = std::min(im.h - 1, to_int(std::ceil(y1)));
  for (int j = j0; j <= j1; ++j) {
    const double fy = overlap(j, j + 1, y0, y1);
    if (fy <= 0) continue;
    for (int i = i0; i <= i1; ++i) {
      const double f = fy * overlap(i, i + 1, x0, x1);
      if (f > 0) im.blend(i, j, c, static_cast<float>(f) * alpha);
    }
  }
}

void rect_outline(Image& im, double x0, double y0, double x1, double y1, double width, Rgb c) {
  rect(im, x0, y0, x1, y0 + width, c);
  rect(im, x0, y1 - width, x1, y1, c);
  rect(im, x0, y0 + width, x0 + width, y1 - width, c);
  rect(im, x1 - width, y0 + width, x1, y1 - width, c);
}

void line(Image& im, double x0, double y0, double x1, double y1, double width, Rgb c, float alpha) {
  if (!finite({x0, y0, x1, y1, width})) return;
  const double half = 0.5 * width;
  Mask m(std::min(x0, x1) - half - 1, std::min(y0, y1) - half - 1, std::max(x0, x1) + half + 1,
         std::max(y0, y1) + half + 1, im);
  m.capsule(x0, y0, x1, y1, half);
  m.apply(im, c, alpha);
}

void polyline(Image& im, const std::vector<std::pair<double, double>>& pts, double width, Rgb c) {
  if (pts.empty() || !std::isfinite(width)) return;
  const double half = 0.5 * width;
  // the box of the finite points (a point that is not finite draws no segment)
  double bx0 = INFINITY, bx1 = -INFINITY, by0 = INFINITY, by1 = -INFINITY;
  for (auto [x, y] : pts)
    if (finite({x, y})) bx0 = std::min(bx0, x), bx1 = std::max(bx1, x), by0 = std::min(by0, y), by1 = std::max(by1, y);
  if (!(bx0 <= bx1)) return;
  Mask m(bx0 - half - 1, by0 - half - 1, bx1 + half + 1, by1 + half + 1, im);
  if (pts.size() == 1) m.capsule(pts[0].first, pts[0].second, pts[0].first, pts[0].second, half);
  for (size_t k = 1; k < pts.size(); ++k)
    m.capsule(pts[k - 1].first, pts[k - 1].second, pts[k].first, pts[k].second, half);
  m.apply(im, c, 1.f);
}

void dashed(Image& im, double x0, double y0, double x1, double y1, double width, double dash, double gap, Rgb c) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (!(len > 0) || !finite({x0, y0, len, width}) || !(dash > 0) || !(gap >= 0) || !std::isfinite(dash + gap)) return;
  const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
  // only the stretch over the image (and a stroke's width around it) is walked: a line from a
  // coordinate far outside must not loop over dashes that nobody sees
  double s0 = 0, s1 = len;
  const double margin = width + 2;
  auto clip = [&](double p, double u, double lo, double hi) {
    if (u == 0) {
      if (p < lo || p > hi) s1 = s0 - 1;
      return;
    }
    const double ta = (lo - p) / u, tb = (hi - p) / u;
    s0 = std::max(s0, std::min(ta, tb)), s1 = std::min(s1, std::max(ta, tb));
  };
  clip(x0, ux, -margin, im.w + margin);
  clip(y0, uy, -margin, im.h + margin);
  if (!(s0 < s1)) return;
  if (s0 > 0) {
    // start at the dash the visible stretch begins in, and walk from there
    const double period = dash + gap, start = std::floor(s0 / period) * period;
    x0 += ux * start, y0 += uy * start;
    s1 -= start;
  }
  if (s1 / (dash + gap) > 1e6) return;  // dashes under a millionth of the image: nothing to see
  for (double s = 0; s < s1; s += dash + gap) {
    const double e = std::min(s1, s + dash);
    line(im, x0 + ux * s, y0 + uy * s, x0 + ux * e, y0 + uy * e, width, c);
  }
}

void disc(Image& im, double cx, double cy, double r, Rgb c, float alpha) {
  if (!finite({cx, cy, r})) return;
  const int i0 = std::max(0, to_int(std::floor(cx - r - 1))), i1 = std::min(im.w - 1, to_int(std::ceil(cx + r + 1)));
  const int j0 = std::max(0, to_int(std::floor(cy - r - 1))), j1 = std::min(im.h - 1, to_int(std::ceil(cy + r + 1)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double d = std::hypot(i + 0.5 - cx, j + 0.5 - cy);
      const double cov = std::clamp(r + 0.5 - d, 0.0, 1.0);
      if (cov > 0) im.blend(i, j, c, static_cast<float>(cov) * alpha);
    }
}

void ring(Image& im, double cx, double cy, double r, double width, Rgb c) {
  if (!finite({cx, cy, r, width})) return;
  const int i0 = std::max(0, to_int(std::floor(cx - r - width))), i1 = std::min(im.w - 1, to_int(std::ceil(cx + r + width)));
  const int j0 = std::max(0, to_int(std::floor(cy - r - width))), j1 = std::min(im.h - 1, to_int(std::ceil(cy + r + width)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double d = std::abs(std::hypot(i + 0.5 - cx, j + 0.5 - cy) - r);
      const double cov = std::clamp(0.5 * width + 0.5 - d, 0.0, 1.0);
      if (cov > 0) im.blend(i, j, c, static_cast<float>(cov));
    }
}

void triangle(Image& im, double ax, double ay, double bx, double by, double cx, double cy, Rgb c) {
  // 4 x 4 supersampled coverage
  if (!finite({ax, ay, bx, by, cx, cy})) return;
  const int i0 = std::max(0, to_int(std::floor(std::min({ax, bx, cx}))));
  const int i1 = std::min(im.w - 1, to_int(std::ceil(std::max({ax, bx, cx}))));
  const int j0 = std::max(0, to_int(std::floor(std::min({ay, by, cy}))));
  const int j1 = std::min(im.h - 1, to_int(std::ceil(std::max({ay, by, cy}))));
  const double area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
  if (area == 0) return;
  const double sgn = area > 0 ? 1 : -1;
  auto edge = [](double x0, double y0, double x1, double y1, double x, double y) {
    return (x1 - x0) * (y - y0) - (y1 - y0) * (x - x0);
  };
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      int n = 0;
      for (int sy = 0; sy < 4; ++sy)
        for (int sx = 0; sx < 4; ++sx) {
          const double x = i + (sx + 0.5) / 4, y = j + (sy + 0.5) / 4;
          if (sgn * edge(ax, ay, bx, by, x, y) >= 0 && sgn * edge(bx, by, cx, cy, x, y) >= 0 &&
              sgn * edge(cx, cy, ax, ay, x, y) >= 0)
            ++n;
        }
      if (n) im.blend(i, j, c, n / 16.f);
    }
}

void arrow(Image& im, double x0, double y0, double x1, double y1, double width, Rgb c) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (!(len > 0) || !finite({x0, y0, len, width})) return;
  const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
  const double head = std::min(len * 0.45, 3.2 * width + 2), hw = 1.5 * width + 1.5;
  const double bx = x1 - ux * head, by = y1 - uy * head;
  if (len > head) line(im, x0, y0, bx + ux * 0.5, by + uy * 0.5, width, c);
  triangle(im, x1, y1, bx - uy * hw, by + ux * hw, bx + uy * hw, by - ux * hw, c);
}

}  // namespace draw
}  // namespace bp2d::render
