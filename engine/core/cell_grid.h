// SPDX-License-Identifier: MIT
// Indices of points in square cells: every point within one cell side of a query lies in the
// query's 3 x 3 block of cells, so a "anything closer than the side?" test is O(1) per query
// instead of O(points). Used by the placement of voids and of aggregates.
#pragma once

#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace bp2d {

class CellGrid {
 public:
  // `cell`: at least the largest distance any query asks about [m]
  explicit CellGrid(double cell) : cell_(cell) {}
  void add(double x, double y, int k) { cells_[key(cell(x), cell(y))].push_back(k); }
  // true as soon as hit(k) holds for some point k in the 3 x 3 block of cells round (x, y)
  template <class Hit>
  bool any(double x, double y, Hit hit) const {
    const int64_t cx = cell(x), cy = cell(y);
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = cells_.find(key(cx + dx, cy + dy));
        if (it == cells_.end()) continue;
        for (int k : it->second)
          if (hit(k)) return true;
      }
    return false;
  }

 private:
  int64_t cell(double x) const { return static_cast<int64_t>(std::floor(x / cell_)); }
  static uint64_t key(int64_t cx, int64_t cy) { return (static_cast<uint64_t>(cx) << 32) ^ static_cast<uint32_t>(cy); }
  double cell_;
  std::unordered_map<uint64_t, std::vector<int>> cells_;
};

}  // namespace bp2d
