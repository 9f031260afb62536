// SPDX-License-Identifier: MIT
#include "engine/step/broad_phase.h"

#include <algorithm>

#include <box2d/b2_dynamic_tree.h>

namespace bp2d {

struct BroadPhase::Tree {
  b2DynamicTree tree;
  std::vector<b2Vec2> at;   // per particle: its proxy's centre, Box2D's frame
  b2AABB wall[4];           // the walls' boxes
  int32 wall_proxy[4] = {-1, -1, -1, -1};
  double scale;             // Box2D units per metre
  double shift_x, shift_y;  // ContactFaults::b2_shift_* [m]
  // The one place lengths cross into Box2D: specimen frame [m] -> Box2D units. Box2D works in
  // the specimen's frame, never the world's: a float32 position 1e4 m out (1e7 units) is good to
  // a unit, a fifth of a particle. m.origin_x/y belongs to the output files alone.
  b2Vec2 to_b2(double x, double y) const { return b2Vec2(float((shift_x + x) * scale), float((shift_y + y) * scale)); }
};

namespace {

b2AABB box_around(b2Vec2 c, float hx, float hy) {
  b2AABB box;
  box.lowerBound = b2Vec2(c.x - hx, c.y - hy);
  box.upperBound = b2Vec2(c.x + hx, c.y + hy);
  return box;
}

// b2DynamicTree::Query's callback: the proxies' user data (index + 1) into `found`
struct Collector {
  const b2DynamicTree* tree;
  std::vector<int>* found;
  bool QueryCallback(int32 id) {
    found->push_back(static_cast<int>(reinterpret_cast<uintptr_t>(tree->GetUserData(id))) - 1);
    return true;
  }
};

}  // namespace

BroadPhase::BroadPhase(const Model& m, double skin, const ContactFaults& faults)
    : m_(m), skin_(skin), tree_(std::make_unique<Tree>()) {
  double mean_r = 0;
  for (double r : m.p_radius) mean_r += r;
  mean_r /= std::max(1, m.np());
  scale_ = 2.5 / mean_r;
  proxy_.assign(m.np(), -1);
  tree_->at.assign(m.np(), b2Vec2(0.0f, 0.0f));
  tree_->scale = scale_;
  tree_->shift_x = faults.b2_shift_x;
  tree_->shift_y = faults.b2_shift_y;
}

BroadPhase::~BroadPhase() = default;

namespace {
float skin_radius(const Model& m, int p, double skin, double scale) { return float(m.p_radius[p] * (1.0 + skin) * scale); }
}  // namespace

void BroadPhase::add_body(int p, double x, double y) {
  tree_->at[p] = tree_->to_b2(x, y);
  const float r = skin_radius(m_, p, skin_, scale_);
  proxy_[p] = tree_->tree.CreateProxy(box_around(tree_->at[p], r, r), reinterpret_cast<void*>(uintptr_t(p) + 1));
  bodies_.push_back(p);
}

void BroadPhase::move_body(int p, double x, double y) {
  tree_->at[p] = tree_->to_b2(x, y);
  const float r = skin_radius(m_, p, skin_, scale_);
  tree_->tree.MoveProxy(proxy_[p], box_around(tree_->at[p], r, r), b2Vec2(0.0f, 0.0f));
}

void BroadPhase::place_wall(int w, double cx, double cy, double hx, double hy) {
  Tree& t = *tree_;
  t.wall[w] = box_around(t.to_b2(cx, cy), float(hx * scale_), float(hy * scale_));
  if (t.wall_proxy[w] < 0)
    t.wall_proxy[w] = t.tree.CreateProxy(t.wall[w], reinterpret_cast<void*>(uintptr_t(m_.np() + w) + 1));
  else
    t.tree.MoveProxy(t.wall_proxy[w], t.wall[w], b2Vec2(0.0f, 0.0f));
}

void BroadPhase::skin_neighbours(int p, std::vector<int>& out) const {
  const Tree& t = *tree_;
  const int np = m_.np();
  const b2Vec2 c = t.at[p];
  const float rp = skin_radius(m_, p, skin_, scale_);
  out.clear();
  Collector collect{&t.tree, &out};
  t.tree.Query(&collect, box_around(c, rp, rp));
  // the skin circles overlap, or the circle and the wall's box (float32)
  auto overlaps = [&](int q) {
    if (q == p) return false;
    if (q >= np) {
      const b2AABB& box = t.wall[q - np];
      const float ex = std::max({box.lowerBound.x - c.x, c.x - box.upperBound.x, 0.0f});
      const float ey = std::max({box.lowerBound.y - c.y, c.y - box.upperBound.y, 0.0f});
      return ex * ex + ey * ey < rp * rp;
    }
    const b2Vec2 d = t.at[q] - c;
    const float r = rp + skin_radius(m_, q, skin_, scale_);
    return d.x * d.x + d.y * d.y < r * r;
  };
  out.erase(std::remove_if(out.begin(), out.end(), [&](int q) { return !overlaps(q); }), out.end());
  std::sort(out.begin(), out.end());
}

}  // namespace bp2d
