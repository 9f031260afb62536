// SPDX-License-Identifier: MIT
// Tests for engine/io/fractal.cpp: box counting on exact sets in the frames of the shipped specimens
// (the 60 x 57 mm hexagonal cube, the 60 x 150 mm prism), on the ladder the cracks get, and the
// fully cracked lattice built through the engine. The line, filled-frame and lattice tests fail on
// the old sqrt(2) ladder of square boxes hanging over the frame (engine/io/fractal.h; its readings
// are by each test); the Sierpinski and Koch ones check the rule converges, and passed on it too.
#include "engine/io/fractal.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <functional>
#include <string>

#include "engine/setup/case.h"
#include "engine/core/model.h"
#include "engine/setup/specimen.h"
#include "engine/core/state.h"

namespace bp2d {
namespace {

struct Frame {
  const char* name;
  double w, h;
};
// the shipped cube's and prism's bounding boxes (hexagonal rows of 5 mm discs) [m]
constexpr Frame kCube{"cube", 0.06, 0.056961524227066324}, kPrism{"prism", 0.06, 0.14789419162443238};
constexpr double kDiameter = 0.005;

FractalDimension dimension(const std::vector<Segment>& set, const Frame& f, double eps_min = kDiameter) {
  const FractalDimension d = box_dimension(set, 0, 0, f.w, f.h, eps_min);
  std::printf("  %-6s D = %.4f, r2 = %.5f, %d sizes %.2f-%.2f mm\n", f.name, d.D, d.r2, d.sizes, d.eps_min * 1e3,
              d.eps_max * 1e3);
  return d;
}

std::vector<Segment> line_at(const Frame& f, double angle_deg, double u = 0.5013, double v = 0.4987) {
  // through (u w, v h), from edge to edge
  const double t = angle_deg * M_PI / 180, c = std::cos(t), s = std::sin(t), px = u * f.w, py = v * f.h;
  double t0 = -INFINITY, t1 = INFINITY;
  auto clip = [&](double p, double d, double hi) {
    if (std::abs(d) < 1e-12) return;
    const double a = (1e-9 - p) / d, b = (hi - 1e-9 - p) / d;
    t0 = std::max(t0, std::min(a, b)), t1 = std::min(t1, std::max(a, b));
  };
  clip(px, c, f.w);
  clip(py, s, f.h);
  return {{px + t0 * c, py + t0 * s, px + t1 * c, py + t1 * s}};
}

TEST(Fractal, StraightLineIsOne) {
  // old ladder: 0.86 axis-aligned in the cube, 0.91 at 30 degrees, mean 0.91 over many lines
  for (double angle : {0.0, 90.0, 30.0}) EXPECT_NEAR(dimension(line_at(kCube, angle), kCube).D, 1.0, 0.05) << angle;
  for (double angle : {0.0, 90.0}) EXPECT_NEAR(dimension(line_at(kPrism, angle), kPrism).D, 1.0, 0.05) << angle;
  // one line over 0.8 decade of boxes reads 0.87-1.19 by where it crosses the cells (the prism's
  // 30 degree line through its centre 0.89); over 200 lines at every angle and place the mean is 1
  for (const Frame& f : {kCube, kPrism}) {
    double sum = 0, lo = 9, hi = 0;
    const int n = 200;
    for (int i = 0; i < n; ++i) {
      const auto frac = [](double x) { return x - std::floor(x); };  // low-discrepancy angles and places
      const double D = box_dimension(line_at(f, 180 * frac(i * 0.6180339887), 0.2 + 0.6 * frac(i * 0.7548776662),
                                             0.2 + 0.6 * frac(i * 0.5698402910)),
                                     0, 0, f.w, f.h, kDiameter)
                           .D;
      sum += D, lo = std::min(lo, D), hi = std::max(hi, D);
    }
    std::printf("  %-6s %d lines: mean D = %.4f, %.3f-%.3f\n", f.name, n, sum / n, lo, hi);
    EXPECT_NEAR(sum / n, 1.0, 0.05) << f.name;
  }
}

TEST(Fractal, FilledFrameIsTwo) {
  // old ladder: 1.72 on the cube, 1.79 on the prism
  for (const Frame& f : {kCube, kPrism}) {
    std::vector<Segment> hatch;  // lines closer than the smallest box fill the frame
    for (double y = 0.2e-3; y < f.h; y += 0.4e-3) hatch.push_back({0.0, y, f.w * (1 - 1e-9), y});
    const FractalDimension d = dimension(hatch, f);
    EXPECT_NEAR(d.D, 2.0, 0.02) << f.name;
    EXPECT_NEAR(d.r2, 1.0, 1e-9) << f.name;  // N = W H / eps^2 exactly
  }
}

TEST(Fractal, SierpinskiTriangleIs1585) {
  // old ladder: 1.60 (its overhanging boxes hang over the empty corners the triangle leaves)
  std::vector<Segment> edges;
  std::function<void(double, double, double, int)> tri = [&](double x, double y, double s, int level) {
    if (level == 0) {
      const double h = s * std::sqrt(3.0) / 2;
      edges.push_back({x, y, x + s, y});
      edges.push_back({x + s, y, x + s / 2, y + h});
      edges.push_back({x + s / 2, y + h, x, y});
      return;
    }
    tri(x, y, s / 2, level - 1);
    tri(x + s / 2, y, s / 2, level - 1);
    tri(x + s / 4, y + s * std::sqrt(3.0) / 4, s / 2, level - 1);
  };
  tri(0.01e-3, 0.013e-3, 0.0599, 9);  // smallest triangle 0.12 mm, far below the smallest box
  // the cracks' ladder (0.8 decade) reads 1.66 in the cube's frame, 1.62 in the prism's: the
  // enough depth is that of the boxes, 1.7 decades (0.6-29 mm) here
  for (const Frame& f : {kCube, kPrism})
    EXPECT_NEAR(dimension(edges, f, f.w / 96).D, std::log(3.0) / std::log(2.0), 0.05) << f.name;
}

TEST(Fractal, KochCurveIs1262) {
  std::vector<Segment> curve;
  std::function<void(double, double, double, double, int)> koch = [&](double ax, double ay, double bx, double by,
                                                                       int level) {
    if (level == 0) {
      curve.push_back({ax, ay, bx, by});
      return;
    }
    const double dx = (bx - ax) / 3, dy = (by - ay) / 3;
    const double px = ax + dx, py = ay + dy, qx = ax + 2 * dx, qy = ay + 2 * dy;
    const double c = 0.5, s = std::sqrt(3.0) / 2;  // the peak: (q - p) turned by 60 degrees
    const double tx = px + c * dx - s * dy, ty = py + s * dx + c * dy;
    koch(ax, ay, px, py, level - 1);
    koch(px, py, tx, ty, level - 1);
    koch(tx, ty, qx, qy, level - 1);
    koch(qx, qy, bx, by, level - 1);
  };
  koch(0.0123e-3, 20.0171e-3, 59.99e-3, 20.0171e-3, 8);  // the smallest segment 9 um
  // the cracks' ladder reads 1.23 with r2 0.88 (boxes above the curve's 17 mm height see a line);
  // 1.7 decades, 0.6-29 mm, 1.31 (the old ladder 1.25)
  EXPECT_NEAR(dimension(curve, kCube, kCube.w / 96).D, std::log(4.0) / std::log(3.0), 0.06);
}

TEST(Fractal, FullyCrackedLatticeIsTwo) {
  // every beam broken: the old ladder read 1.68, 1.75, 1.59, 1.71
  for (const char* file : {"cube.json", "prism.json", "cube_meso.json", "prism_meso.json"}) {
    const Model m = build_specimen(parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + file)));
    State s;
    s.reset(m);
    std::vector<Segment> cracks;
    for (int b = 0; b < m.nb(); ++b) cracks.push_back(crack_segment(m, s, b));
    const FractalDimension d = crack_dimension(m, cracks);
    std::printf("  %-15s D = %.4f, r2 = %.5f, %d sizes %.2f-%.2f mm\n", file, d.D, d.r2, d.sizes, d.eps_min * 1e3,
                d.eps_max * 1e3);
    EXPECT_GE(d.D, 1.95) << file;
  }
}

TEST(Fractal, CountsEveryCellAPathCrosses) {
  const Grid unit{1.0, 1.0};
  // a diagonal from (0.5, 0.5) to (2.5, 1.5) in unit boxes crosses (0,0) (1,0) (1,1) (2,1)
  EXPECT_EQ(count_boxes({{0.5, 0.5, 2.5, 1.5}}, 0, 0, unit), 4);
  // through a corner exactly: the two cells beside it count too
  EXPECT_EQ(count_boxes({{0.5, 0.5, 1.5, 1.5}}, 0, 0, unit), 4);
  EXPECT_EQ(count_boxes({{0.2, 0.5, 0.7, 0.5}}, 0, 0, unit), 1);
  // past a 2 x 2 tiling: the edge cells
  EXPECT_EQ(count_boxes({{-3.0, 0.5, 5.0, 0.5}}, 0, 0, Grid{1.0, 1.0, 2, 2}), 2);
  EXPECT_EQ(count_boxes({{-3.0, 0.5, 5.0, 0.5}}, 0, 0, unit), 9);
}

TEST(Fractal, EveryGridTilesTheFrame) {
  for (const Frame& f : {kCube, kPrism, Frame{"meso", 0.06, 0.06}}) {
    const std::vector<Grid> l = tiling_ladder(f.w, f.h, f.w == f.h ? 0.0025 : kDiameter);
    ASSERT_GE(l.size(), 6u) << f.name;
    for (const Grid& g : l) {
      EXPECT_NEAR(g.ax * g.nx, f.w, 1e-15) << f.name;
      EXPECT_NEAR(g.ay * g.ny, f.h, 1e-15) << f.name;
      EXPECT_LT(std::max(g.ax / g.ay, g.ay / g.ax), 1.1) << f.name;  // as square as tiling allows
    }
    EXPECT_EQ(std::min(l.back().nx, l.back().ny), 2) << f.name;  // the largest: half the smaller side
  }
}

}  // namespace
}  // namespace bp2d
