// SPDX-License-Identifier: MIT
#include "render/image.h"

#include <algorithm>
#include <cmath>

namespace bp2d::render {

Image::Image(int width, int height, Rgb fill) : w(width), h(height), px(static_cast<size_t>(width) * height * 3) {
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
    x0 = std::max(0, static_cast<int>(std::floor(bx0)));
    y0 = std::max(0, static_cast<int>(std::floor(by0)));
    const int x1 = std::min(im.w, static_cast<int>(std::ceil(bx1)) + 1);
    const int y1 = std::min(im.h, static_cast<int>(std::ceil(by1)) + 1);
    w = std::max(0, x1 - x0), h = std::max(0, y1 - y0);
    a.assign(static_cast<size_t>(w) * h, 0.f);
  }
  void capsule(double ax, double ay, double bx, double by, double half) {
    const int i0 = std::max(x0, static_cast<int>(std::floor(std::min(ax, bx) - half - 1)));
    const int i1 = std::min(x0 + w - 1, static_cast<int>(std::ceil(std::max(ax, bx) + half + 1)));
    const int j0 = std::max(y0, static_cast<int>(std::floor(std::min(ay, by) - half - 1)));
    const int j1 = std::min(y0 + h - 1, static_cast<int>(std::ceil(std::max(ay, by) + half + 1)));
    const double dx = bx - ax, dy = by - ay, len2 = dx * dx + dy * dy;
    for (int j = j0; j <= j1; ++j)
      for (int i = i0; i <= i1; ++i) {
        const double px = i + 0.5 - ax, py = j + 0.5 - ay;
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
  if (x1 < x0) std::swap(x0, x1);
  if (y1 < y0) std::swap(y0, y1);
  const int i0 = std::max(0, static_cast<int>(std::floor(x0))), i1 = std::min(im.w - 1, static_cast<int>(std::ceil(x1)));
  const int j0 = std::max(0, static_cast<int>(std::floor(y0))), j1 = std::min(im.h - 1, static_cast<int>(std::ceil(y1)));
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
  const double half = 0.5 * width;
  Mask m(std::min(x0, x1) - half - 1, std::min(y0, y1) - half - 1, std::max(x0, x1) + half + 1,
         std::max(y0, y1) + half + 1, im);
  m.capsule(x0, y0, x1, y1, half);
  m.apply(im, c, alpha);
}

void polyline(Image& im, const std::vector<std::pair<double, double>>& pts, double width, Rgb c) {
  if (pts.empty()) return;
  const double half = 0.5 * width;
  double bx0 = pts[0].first, bx1 = bx0, by0 = pts[0].second, by1 = by0;
  for (auto [x, y] : pts) bx0 = std::min(bx0, x), bx1 = std::max(bx1, x), by0 = std::min(by0, y), by1 = std::max(by1, y);
  Mask m(bx0 - half - 1, by0 - half - 1, bx1 + half + 1, by1 + half + 1, im);
  if (pts.size() == 1) m.capsule(pts[0].first, pts[0].second, pts[0].first, pts[0].second, half);
  for (size_t k = 1; k < pts.size(); ++k)
    m.capsule(pts[k - 1].first, pts[k - 1].second, pts[k].first, pts[k].second, half);
  m.apply(im, c, 1.f);
}

void dashed(Image& im, double x0, double y0, double x1, double y1, double width, double dash, double gap, Rgb c) {
  const double len = std::hypot(x1 - x0, y1 - y0);
  if (len <= 0) return;
  const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
  for (double s = 0; s < len; s += dash + gap) {
    const double e = std::min(len, s + dash);
    line(im, x0 + ux * s, y0 + uy * s, x0 + ux * e, y0 + uy * e, width, c);
  }
}

void disc(Image& im, double cx, double cy, double r, Rgb c, float alpha) {
  const int i0 = std::max(0, static_cast<int>(std::floor(cx - r - 1))), i1 = std::min(im.w - 1, static_cast<int>(std::ceil(cx + r + 1)));
  const int j0 = std::max(0, static_cast<int>(std::floor(cy - r - 1))), j1 = std::min(im.h - 1, static_cast<int>(std::ceil(cy + r + 1)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double d = std::hypot(i + 0.5 - cx, j + 0.5 - cy);
      const double cov = std::clamp(r + 0.5 - d, 0.0, 1.0);
      if (cov > 0) im.blend(i, j, c, static_cast<float>(cov) * alpha);
    }
}

void ring(Image& im, double cx, double cy, double r, double width, Rgb c) {
  const int i0 = std::max(0, static_cast<int>(std::floor(cx - r - width))), i1 = std::min(im.w - 1, static_cast<int>(std::ceil(cx + r + width)));
  const int j0 = std::max(0, static_cast<int>(std::floor(cy - r - width))), j1 = std::min(im.h - 1, static_cast<int>(std::ceil(cy + r + width)));
  for (int j = j0; j <= j1; ++j)
    for (int i = i0; i <= i1; ++i) {
      const double d = std::abs(std::hypot(i + 0.5 - cx, j + 0.5 - cy) - r);
      const double cov = std::clamp(0.5 * width + 0.5 - d, 0.0, 1.0);
      if (cov > 0) im.blend(i, j, c, static_cast<float>(cov));
    }
}

void triangle(Image& im, double ax, double ay, double bx, double by, double cx, double cy, Rgb c) {
  // 4 x 4 supersampled coverage
  const int i0 = std::max(0, static_cast<int>(std::floor(std::min({ax, bx, cx}))));
  const int i1 = std::min(im.w - 1, static_cast<int>(std::ceil(std::max({ax, bx, cx}))));
  const int j0 = std::max(0, static_cast<int>(std::floor(std::min({ay, by, cy}))));
  const int j1 = std::min(im.h - 1, static_cast<int>(std::ceil(std::max({ay, by, cy}))));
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
  if (len <= 0) return;
  const double ux = (x1 - x0) / len, uy = (y1 - y0) / len;
  const double head = std::min(len * 0.45, 3.2 * width + 2), hw = 1.5 * width + 1.5;
  const double bx = x1 - ux * head, by = y1 - uy * head;
  if (len > head) line(im, x0, y0, bx + ux * 0.5, by + uy * 0.5, width, c);
  triangle(im, x1, y1, bx - uy * hw, by + ux * hw, bx + uy * hw, by - ux * hw, c);
}

}  // namespace draw
}  // namespace bp2d::render
