// SPDX-License-Identifier: MIT
// Tests for engine/fractal.cpp: box counting on exact sets, rasterised by the same rules as the
// crack patterns. Tolerance 0.03 on D: a finite ladder (6-8 sizes) over a finite construction
// level leaves an offset of that order in the fitted slope (the classic box-counting bias); the
// four sets span D = 1 to 2 so a wrong rasteriser fails several of them.
#include "engine/fractal.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>

namespace bp2d {
namespace {

TEST(Fractal, StraightLineIsOne) {
  const std::vector<Segment> line = {{0.1234, 0.2345, 0.9011, 0.7702}};
  // N = (|dx| + |dy|) / eps + O(1): the O(1) bends the top of a ladder that reaches the set's size
  // (D = 0.96 up to eps = 0.25), so the exact-set checks stay a decade below it
  const FractalDimension f = box_counting(line, 0, 0, geometric_ladder(1e-4, 1.0 / 32, 2));
  std::printf("  D = %.4f, r2 = %.5f over %zu sizes\n", f.D, f.r2, f.counts.size());
  EXPECT_NEAR(f.D, 1.0, 0.03);
  EXPECT_GT(f.r2, 0.999);
}

TEST(Fractal, FilledSquareIsTwo) {
  std::vector<Segment> hatch;  // lines closer than the smallest box fill the unit square
  for (double y = 0.5e-4; y < 1.0; y += 2.5e-4) hatch.push_back({0.0, y, 0.9999999, y});
  const FractalDimension f = box_counting(hatch, 0, 0, geometric_ladder(1.0 / 512, 0.25, 2));
  std::printf("  D = %.4f, r2 = %.5f over %zu sizes\n", f.D, f.r2, f.counts.size());
  EXPECT_NEAR(f.D, 2.0, 0.03);
}

TEST(Fractal, SierpinskiTriangleIs1585) {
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
  tri(0.01, 0.013, 1.0, 9);
  const FractalDimension f = box_counting(edges, 0, 0, geometric_ladder(1.0 / 256, 0.25, 2));
  std::printf("  D = %.4f, r2 = %.5f over %zu sizes\n", f.D, f.r2, f.counts.size());
  EXPECT_NEAR(f.D, std::log(3.0) / std::log(2.0), 0.03);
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
  koch(0.0123, 0.0171, 1.0123, 0.0171, 8);
  const FractalDimension f = box_counting(curve, 0, 0, geometric_ladder(1.0 / 729, 1.0 / 9, 3));
  std::printf("  D = %.4f, r2 = %.5f over %zu sizes\n", f.D, f.r2, f.counts.size());
  EXPECT_NEAR(f.D, std::log(4.0) / std::log(3.0), 0.03);
}

TEST(Fractal, CountsEveryCellAPathCrosses) {
  // a diagonal from (0.5, 0.5) to (2.5, 1.5) in unit boxes crosses (0,0) (1,0) (1,1) (2,1)
  EXPECT_EQ(count_boxes({{0.5, 0.5, 2.5, 1.5}}, 0, 0, 1.0), 4);
  // through a corner exactly: the two cells beside it count too
  EXPECT_EQ(count_boxes({{0.5, 0.5, 1.5, 1.5}}, 0, 0, 1.0), 4);
  EXPECT_EQ(count_boxes({{0.2, 0.5, 0.7, 0.5}}, 0, 0, 1.0), 1);
}

}  // namespace
}  // namespace bp2d
