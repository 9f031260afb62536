// SPDX-License-Identifier: MIT
// An 8-bit RGB raster (rows top-down) and the few anti-aliased primitives the renderer draws on
// the CPU: text backgrounds, legends, the load-displacement plot and the sheet layout.
#pragma once

#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

namespace bp2d::render {

struct Rgb {
  uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb&, const Rgb&) = default;
};

inline constexpr Rgb kWhite{255, 255, 255};
inline constexpr Rgb kBlack{0, 0, 0};

// the most pixels an image may have (768 MiB of RGB): a larger one is refused with
// std::invalid_argument before anything is allocated
inline constexpr uint64_t kMaxImagePixels = uint64_t{1} << 28;

struct Image {
  int w = 0, h = 0;
  std::vector<uint8_t> px;  // w * h * 3, row 0 at the top

  Image() = default;
  Image(int width, int height, Rgb fill = kWhite);  // over kMaxImagePixels: std::invalid_argument

  bool inside(int x, int y) const { return x >= 0 && y >= 0 && x < w && y < h; }
  Rgb get(int x, int y) const {
    const uint8_t* p = &px[(static_cast<size_t>(y) * w + x) * 3];
    return {p[0], p[1], p[2]};
  }
  void set(int x, int y, Rgb c) {
    uint8_t* p = &px[(static_cast<size_t>(y) * w + x) * 3];
    p[0] = c.r, p[1] = c.g, p[2] = c.b;
  }
  // c over the pixel with coverage a in [0, 1]; outside the image: nothing
  void blend(int x, int y, Rgb c, float a);
  // copies src with its top-left corner at (x, y), clipped
  void blit(const Image& src, int x, int y);
};

Rgb mix(Rgb a, Rgb b, double t);  // a at t = 0, b at t = 1

// Primitives in pixel coordinates: (0, 0) is the top-left corner of the top-left pixel, so pixel
// (i, j) covers [i, i+1] x [j, j+1]. All are anti-aliased by area coverage.
namespace draw {
void rect(Image& im, double x0, double y0, double x1, double y1, Rgb c, float alpha = 1.f);
void rect_outline(Image& im, double x0, double y0, double x1, double y1, double width, Rgb c);
// a straight stroke of the given width with round ends
void line(Image& im, double x0, double y0, double x1, double y1, double width, Rgb c, float alpha = 1.f);
// a joined stroke through the points (no double-blending where segments meet)
void polyline(Image& im, const std::vector<std::pair<double, double>>& pts, double width, Rgb c);
// dashed straight line: dash and gap lengths in pixels
void dashed(Image& im, double x0, double y0, double x1, double y1, double width, double dash, double gap, Rgb c);
void disc(Image& im, double cx, double cy, double r, Rgb c, float alpha = 1.f);
void ring(Image& im, double cx, double cy, double r, double width, Rgb c);
void triangle(Image& im, double ax, double ay, double bx, double by, double cx, double cy, Rgb c);
// an arrow from (x0, y0) to (x1, y1): shaft of the given width, head at (x1, y1)
void arrow(Image& im, double x0, double y0, double x1, double y1, double width, Rgb c);
}  // namespace draw

}  // namespace bp2d::render
