// SPDX-License-Identifier: MIT
#include "engine/step/contact_b2.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <limits>

#include <box2d/b2_dynamic_tree.h>
#include <box2d/b2_body.h>

namespace bp2d {

ContactSetup contact_setup(const CaseSpec& c) {
  ContactSetup s;
  s.particle = {c.contact.normal_stiffness, c.contact.shear_stiffness,
                std::tan(c.contact.friction_angle_deg * std::numbers::pi / 180.0), c.contact.damping_ratio};
  s.platen_mu = c.loading.platen_friction;
  s.restraint_mu = c.loading.restraint_friction;
  s.restraint_stiffness = c.loading.restraint_stiffness;
  s.skin = c.contact.skin;
  s.lateral_restraint = c.loading.lateral_restraint;
  s.side_walls_move = c.loading.test == TestType::biaxial;
  return s;
}

namespace {

// fixture user data: particle p is p + 1; walls carry a tag above every particle index
constexpr uintptr_t kWallTag = uintptr_t(1) << 40;
enum Wall { kTop = 0, kBottom = 1, kLeft = 2, kRight = 3, kWalls = 4 };
const char* const kWallName[kWalls] = {"top platen", "bottom platen", "left wall", "right wall"};

struct Plane {
  double x0, y0;   // a point of the plane at rest [m]
  double nx, ny;   // unit normal pointing to the particles' side
  bool moves;      // moves: the top platen with the platen, the side walls with their servo
  double mu;
  double stiffness;  // fraction of the particle law's kn, kt
  double lo = 0, hi = 0;  // extent of the wall's face along the plane (x for platens, y for side walls) [m]
};

// Calls f(i, j) once for every pair of points closer than `reach` (and some farther): a cell grid
// of cells `reach` wide, sorted by (row, column), each point against the rest of its cell, the
// next cell of its row and three cells of the next row. In double, independent of Box2D.
template <class F>
void for_each_close_pair(const std::vector<double>& x, const std::vector<double>& y, double reach,
                         std::vector<std::pair<uint64_t, int>>& cells, F&& f) {
  const int n = static_cast<int>(x.size());
  if (n < 2 || !(reach > 0)) return;
  double xmin = x[0], ymin = y[0];
  for (int p = 1; p < n; ++p) xmin = std::min(xmin, x[p]), ymin = std::min(ymin, y[p]);
  auto cell = [&](double v, double vmin) {
    const double c = std::floor((v - vmin) / reach);
    return c > 0 ? static_cast<uint64_t>(std::min(c, 2147483646.0)) : uint64_t(0);  // NaN: 0 (health's to catch)
  };
  cells.resize(n);
  for (int p = 0; p < n; ++p) cells[p] = {cell(y[p], ymin) << 32 | cell(x[p], xmin), p};
  std::sort(cells.begin(), cells.end());
  auto row_from = [&](uint64_t key) {
    return std::lower_bound(cells.begin(), cells.end(), std::pair<uint64_t, int>{key, -1}) - cells.begin();
  };
  for (int k = 0; k < n; ++k) {
    const uint64_t key = cells[k].first, row = key >> 32, col = key & 0xffffffffu;
    const int i = cells[k].second;
    for (int l = k + 1; l < n && cells[l].first <= key + 1; ++l) f(i, cells[l].second);  // own cell, next one
    const uint64_t up = (row + 1) << 32, c0 = col > 0 ? col - 1 : 0;
    for (auto l = row_from(up | c0); l < n && cells[l].first <= (up | (col + 1)); ++l) f(i, cells[l].second);
  }
}

}  // namespace

namespace {

// What one listed pair did in a force pass (ContactWorld::Impl::evaluate).
struct Outcome {
  double fx, fy;          // force on b, a wall pair's on its particle (a gets the opposite) [N]
  double ft;              // tangential force [N]
  ContactEnergy energy;   // engine/step/energy.h
  double onset;           // at a first touch, the energy it starts with [J]
  double fraction;        // overlap over the smaller radius [-]
  bool fresh;             // a first touch
};
// The sums of the touching pairs of one block of particles (a pair belongs to the block of its
// lower particle a), in list order [J]
struct BlockTally {
  double elastic = 0, friction = 0, dashpot = 0, onset = 0;
};
// a wall pair's force on its particle, for the walls' loads (summed in list order) [N]
struct WallTouch {
  int32_t pair;
  double fx, fy;
};
// What one thread's range of the list counted: the touching pairs, the largest overlap (the first
// in list order of equal ones) and the wall touches in list order.
struct RangeTally {
  int active = 0;
  double max_overlap = 0;
  int max_a = -1, max_b = -1;
  std::vector<WallTouch> walls;
};

}  // namespace

struct ContactWorld::Impl {
  const Model& m;
  ContactSetup setup;
  double scale;                 // Box2D units per metre: every particle is ~5 units across
  // Box2D's AABB tree: one proxy per contact-capable particle and per wall, in float32 in
  // Box2D's frame (to_b2). It answers "which boxes overlap this one" at list builds only.
  b2DynamicTree tree;
  std::vector<int32> proxy;     // per particle, -1 while it cannot touch anything
  std::vector<int> active;      // particles with a proxy, in the order they got one
  int32 wall_proxy[kWalls] = {-1, -1, -1, -1};
  Plane plane[kWalls];
  double wall_cx[kWalls] = {}, wall_cy[kWalls] = {}, wall_hx[kWalls] = {}, wall_hy[kWalls] = {};  // boxes at rest [m]
  double top_rest_x = 0, top_rest_y = 0;  // the top platen's centre at rest, specimen frame [m]
  // The Verlet list: every pair whose skin circles (radius r (1 + skin)) overlapped at the
  // reference poses, in pair-key order ((a, b) lexicographic), so that forces add up in one order. It is rebuilt once
  // a particle (or the platen) has moved `trigger` from its reference pose: two particles then
  // close at most 2 trigger = 0.9 skin r_min, a particle and a wall 0.9 skin r_min, less than
  // the skin either pair was listed with; a pair left out cannot overlap before the next build.
  struct Pair {
    int a, b;                   // particles a < b; b >= np: the wall b - np (its key: pair_key(a, b))
    double xi;                  // tangential spring stretch [m]
    int64_t seen;               // step it last touched (its spring counts only from the step before)
    double damping;             // the pair's dashpot, contact_damping() [N s/m]
  };
  // key order, which is (a, b) in lexicographic order; the key itself is not kept (8 B a pair)
  static bool before(const Pair& x, const Pair& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; }
  static bool same(const Pair& x, const Pair& y) { return x.a == y.a && x.b == y.b; }
  std::vector<Pair> pairs, scratch;
  bool list_stale = true;       // build before the next force evaluation
  double trigger;               // rebuild once a particle or the platen moves this far [m]
  std::vector<double> ref_ux, ref_uy;  // displacement at the reference pose [m]
  std::vector<b2Vec2> ref_b2;   // reference pose in Box2D's frame
  double ref_platen = 0;        // platen travel at the reference pose [m]
  double ref_side[2] = {0, 0};  // the side walls' advance at the reference pose [m]
  int64_t last_step = -1;       // the step of the last force evaluation
  // the audit's own view: which wall pairs the list holds (bit w per particle), the smallest
  // rest gap of two particles no beam ever linked, scratch for the cell grid
  std::vector<uint8_t> wall_reported;
  std::vector<int> near_wall[2];  // particles within a radius of the platens [0], of the side walls [1]
  double r_max = 0;
  double min_rest_gap = 0;
  std::vector<std::pair<uint64_t, int>> cells;
  std::vector<double> ax, ay;
  // tree query scratch
  std::vector<int> found;
  // the list build's queries on the team's threads: each thread's candidates and new pairs
  std::vector<PerThread<std::vector<int>>> build_found;
  std::vector<PerThread<std::vector<Pair>>> build_pairs;
  // The force pass goes by blocks of particles (setup.tally_block, by the pair's lower particle
  // a): each block's energy sums are summed in list order, the blocks' in block order, so the
  // grouping depends on neither the thread count nor which untouching pairs the list holds (a
  // resumed run lists other pairs). On the team's threads each thread takes a contiguous run of
  // blocks; a particle all of whose pairs fall in one thread's run is that thread's, which adds
  // their forces straight in (list order, as the serial pass); the rest, on the runs' edges, are
  // shared: their pairs' forces go to pair_force, and after a barrier each sums them in list order.
  struct PairForce {
    double fx, fy, ft;
  };
  std::vector<PairForce> pair_force;  // per listed pair with a shared end: its force this step
  std::vector<uint8_t> pair_touches;  // per listed pair with a shared end: it touched this step
  std::vector<BlockTally> block_tally;
  std::vector<PerThread<RangeTally>> range_tally;
  static constexpr uint8_t kShared = 0xff, kNoPair = 0xfe;
  int partition_threads = 0;               // the team size the partition below was made for
  bool partition_stale = true;             // the list changed since it was made, and it was not carried over
  bool list_changed = true;                // a build or new pairs since the last force pass
  std::vector<int> inserted_before;        // the last merge's new pairs: the old index each went before
  // the runs' shares of the list (empty: equal), moved by the threads' measured times at every
  // kBalanceLists-th list change, as the beam stage's are (balanced_shares; no sum depends on
  // where a run ends)
  std::vector<double> range_share;
  std::vector<PerThread<double>> range_busy_s;  // per thread: time in its blocks since the last balance [s]
  int lists_since_balance = 0;
  static constexpr int kBalanceLists = 8;  // list changes (a build, or pairs added) between balances
  std::vector<int> range_block;            // per thread, and the end: its first block
  std::vector<int> range_pair;             // per thread, and the end: its first pair
  std::vector<uint8_t> owner;              // per particle: its thread, kShared, or kNoPair
  std::vector<int32_t> shared;             // the shared particles, in index order
  std::vector<int32_t> shared_start;       // per shared particle: its entries in shared_pairs
  std::vector<uint32_t> shared_pairs;      // pair index << 1, | 1 where the particle is a particle pair's a

  uint64_t pair_key(int a, int b) const {  // a < b, b >= np a wall
    return static_cast<uint64_t>(a + 1) * (m.np() + 1 + kWalls) + static_cast<uint64_t>(b + 1);
  }
  bool reported(int a, int b) const {
    const Pair probe{a, b, 0.0, 0, 0.0};
    auto it = std::lower_bound(pairs.begin(), pairs.end(), probe, before);
    return it != pairs.end() && same(*it, probe);
  }
  bool bonded(int i, int j, const State& s) const {
    for (int k = m.adj_start[i]; k < m.adj_start[i + 1]; ++k)
      if (m.other_end(k, i) == j && s.beam_status[m.adj_beam[k]] == BeamStatus::intact) return true;
    return false;
  }
  // how far wall w has advanced along its normal (towards the particles) [m], and how fast [m/s]
  static double advance(int w, const State& s) {
    return w == kTop ? s.platen_displacement : w >= kLeft ? s.side_advance[w - kLeft] : 0.0;
  }
  static double advance_velocity(int w, const State& s) {
    return w == kTop ? s.platen_velocity : w >= kLeft ? s.side_velocity[w - kLeft] : 0.0;
  }
  // signed distance of particle p's centre from the plane of wall w, for the contact force
  double wall_distance(int p, int w, const State& s) const {
    const Plane& pl = plane[w];
    const double a = pl.moves ? advance(w, s) : 0.0;
    return (m.p_x0[p] - pl.x0 - pl.nx * a) * pl.nx + (m.p_y0[p] - pl.y0 - pl.ny * a) * pl.ny + s.ux[p] * pl.nx +
           s.uy[p] * pl.ny;
  }
  double ref_advance(int w) const {
    return w == kTop ? ref_platen : w >= kLeft ? ref_side[w - kLeft] : 0.0;
  }

  Impl(const Model& model, const ContactSetup& s) : m(model), setup(s) {
    double mean_r = 0;
    for (double r : m.p_radius) mean_r += r;
    mean_r /= std::max(1, m.np());
    scale = 2.5 / mean_r;
    trigger = 0.45 * s.skin * (m.p_radius.empty() ? 0 : *std::min_element(m.p_radius.begin(), m.p_radius.end()));
    proxy.assign(m.np(), -1);
    ref_ux.assign(m.np(), 0);
    ref_uy.assign(m.np(), 0);
    ref_b2.assign(m.np(), b2Vec2(0.0f, 0.0f));
    wall_reported.assign(m.np(), 0);
    for (double r : m.p_radius) r_max = std::max(r_max, r);
    // rest gaps of pairs no beam links (second neighbours: (sqrt 3 - 1) d), looked for up to
    // 2 r_max; farther ones are at least that
    min_rest_gap = 2 * r_max;
    for_each_close_pair(m.p_x0, m.p_y0, 4 * r_max, cells, [&](int i, int j) {
      for (int k = m.adj_start[i]; k < m.adj_start[i + 1]; ++k)
        if (m.other_end(k, i) == j) return;
      const double gap = std::hypot(m.p_x0[j] - m.p_x0[i], m.p_y0[j] - m.p_y0[i]) - m.p_radius[i] - m.p_radius[j];
      min_rest_gap = std::min(min_rest_gap, gap);
    });
    std::vector<std::pair<uint64_t, int>>().swap(cells);  // 16 B a particle, until a full audit needs it
  }

  // the one place lengths cross into Box2D: specimen frame [m] -> Box2D units. Box2D works in
  // the specimen's frame, never the world's: a float32 position 1e4 m out (1e7 units) is good to
  // a unit, a fifth of a particle. m.origin_x/y belongs to the output files alone.
  b2Vec2 to_b2(double x, double y) const {
    return b2Vec2(float((setup.test_b2_shift_x + x) * scale), float((setup.test_b2_shift_y + y) * scale));
  }
  float skin_radius(int p) const { return float(m.p_radius[p] * (1.0 + setup.skin) * scale); }
  static b2AABB box_around(b2Vec2 c, float hx, float hy) {
    b2AABB box;
    box.lowerBound = b2Vec2(c.x - hx, c.y - hy);
    box.upperBound = b2Vec2(c.x + hx, c.y + hy);
    return box;
  }
  b2AABB wall_box(int w) const {
    const double a = plane[w].moves ? ref_advance(w) : 0.0;
    return box_around(to_b2(wall_cx[w] + plane[w].nx * a, wall_cy[w] + plane[w].ny * a), float(wall_hx[w] * scale),
                      float(wall_hy[w] * scale));
  }
  // the skin circle of p at its reference pose overlaps q's, or wall q - np's box (float32)
  bool skin_overlap(int p, int q) const {
    const b2Vec2 c = ref_b2[p];
    if (q >= m.np()) {
      const b2AABB box = wall_box(q - m.np());
      const float ex = std::max({box.lowerBound.x - c.x, c.x - box.upperBound.x, 0.0f});
      const float ey = std::max({box.lowerBound.y - c.y, c.y - box.upperBound.y, 0.0f});
      const float r = skin_radius(p);
      return ex * ex + ey * ey < r * r;
    }
    const b2Vec2 d = ref_b2[q] - c;
    const float r = skin_radius(p) + skin_radius(q);
    return d.x * d.x + d.y * d.y < r * r;
  }
  // b2DynamicTree::Query only reads the tree, so threads may query it side by side, each
  // collecting into its own vector
  struct Collector {
    const b2DynamicTree* tree;
    std::vector<int>* found;
    bool QueryCallback(int32 id) {
      found->push_back(static_cast<int>(reinterpret_cast<uintptr_t>(tree->GetUserData(id))) - 1);
      return true;
    }
  };
  // The new list's pairs (p, q > p) of particles p in [first, last), in key order, from the
  // tree at the reference poses.
  void list_pairs(int first, int last, const State& s, std::vector<int>& candidates, std::vector<Pair>& out) const {
    for (int p = first; p < last; ++p) {
      if (proxy[p] < 0) continue;
      query(p, candidates);
      std::sort(candidates.begin(), candidates.end());
      for (int q : candidates)
        if (q > p && listed_kind(q) && skin_overlap(p, q) && (q >= m.np() || !bonded(p, q, s)))
          out.push_back(new_pair(p, q));
    }
  }
  // candidates of p from the tree, into `into`: other particles and walls whose boxes overlap
  // p's skin circle
  void query(int p, std::vector<int>& into) const {
    into.clear();
    Collector collect{&tree, &into};
    const float r = skin_radius(p);
    tree.Query(&collect, box_around(ref_b2[p], r, r));
  }
  // the law of a pair (a wall's: its friction, its stiffness), as the force loop applies it
  ContactLaw law_of(int b) const {
    if (b < m.np()) return setup.particle;
    const Plane& pl = plane[b - m.np()];
    ContactLaw law = setup.particle;
    law.mu = pl.mu;
    law.kn *= pl.stiffness;
    law.kt *= pl.stiffness;
    return law;
  }
  Pair new_pair(int a, int b) const {
    const double m_eff = b >= m.np() ? m.p_mass[a] : m.p_mass[a] * m.p_mass[b] / (m.p_mass[a] + m.p_mass[b]);
    return {a, b, 0.0, std::numeric_limits<int64_t>::min(), contact_damping(law_of(b), m_eff)};
  }
  bool listed_kind(int b) const {  // tests only: a pair finder that drops one kind of pair
    return !((setup.test_drop_pairs == 1 && b >= m.np()) || (setup.test_drop_pairs == 2 && b < m.np()));
  }

  // The contact law on one listed pair, in double on the state: false if it does not touch.
  // Changes only the pair's spring (xi, seen), so pairs may be evaluated in any order.
  // (inlined into both passes: called out of line, its outcome went through memory)
  [[gnu::always_inline]] bool evaluate(Pair& pair, const State& s, double dt, Outcome& o) const {
    const int np = m.np();
    const double* rad = m.p_radius.data();
    if (pair.b >= np) {
      const int j = pair.a;
      const int wi = pair.b - np;
      const Plane& pl = plane[wi];
      const double dist = wall_distance(j, wi, s);  // the top platen moves down, side walls in
      const double delta = rad[j] - dist;
      if (delta <= 0) return false;
      const double tx = -pl.ny, ty = pl.nx;
      const double v_wall = pl.moves ? advance_velocity(wi, s) : 0.0;
      const double vpx = pl.nx * v_wall, vpy = pl.ny * v_wall;
      const double rvx = s.vx[j] - s.omega[j] * rad[j] * tx - vpx;
      const double rvy = s.vy[j] - s.omega[j] * rad[j] * ty - vpy;
      const bool fresh = pair.seen != s.step - 1 && pair.seen != s.step;
      if (fresh) pair.xi = 0;  // a new touch starts unstretched
      pair.seen = s.step;
      const ContactLaw& law = law_of(pair.b);
      const double vn = rvx * pl.nx + rvy * pl.ny, vt = rvx * tx + rvy * ty, xi_trial = pair.xi + vt * dt;
      const ContactForce f = contact_force_damped(law, delta, vn, vt, pair.damping, dt, pair.xi);
      o.energy = contact_energy(law, delta, vn, dt, xi_trial, pair.xi, f);
      o.fresh = fresh;
      o.onset = fresh ? 0.5 * law.kn * delta * delta : 0.0;
      o.fraction = delta / rad[j];
      o.fx = f.fn * pl.nx + f.ft * tx;
      o.fy = f.fn * pl.ny + f.ft * ty;
      o.ft = f.ft;
      return true;
    }
    const double* x0 = m.p_x0.data();
    const double* y0 = m.p_y0.data();
    const double* ux = s.ux.data();
    const double* uy = s.uy.data();
    const int a = pair.a, b = pair.b;
    const double dx = (x0[b] - x0[a]) + (ux[b] - ux[a]);
    const double dy = (y0[b] - y0[a]) + (uy[b] - uy[a]);
    const double ra = rad[a], rb = rad[b];
    const double reach = ra + rb;
    const double d2 = dx * dx + dy * dy;
    // clearly apart: skip the square root (the margin keeps every delta > 0 below, to the last bit)
    if (d2 > (1.0 + 1e-12) * (reach * reach)) return false;
    const double dist = std::sqrt(d2);
    const double delta = reach - dist;
    if (delta <= 0 || dist == 0) return false;
    const double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
    const double rvx = (s.vx[b] - s.omega[b] * rb * tx) - (s.vx[a] + s.omega[a] * ra * tx);
    const double rvy = (s.vy[b] - s.omega[b] * rb * ty) - (s.vy[a] + s.omega[a] * ra * ty);
    const bool fresh = pair.seen != s.step - 1 && pair.seen != s.step;
    if (fresh) pair.xi = 0;
    pair.seen = s.step;
    const double vn = rvx * nx + rvy * ny, vt = rvx * tx + rvy * ty, xi_trial = pair.xi + vt * dt;
    const ContactForce f = contact_force_damped(setup.particle, delta, vn, vt, pair.damping, dt, pair.xi);
    o.energy = contact_energy(setup.particle, delta, vn, dt, xi_trial, pair.xi, f);
    o.fresh = fresh;
    o.onset = fresh ? 0.5 * setup.particle.kn * delta * delta : 0.0;
    o.fraction = delta / std::min(ra, rb);
    o.fx = f.fn * nx + f.ft * tx;
    o.fy = f.fn * ny + f.ft * ty;
    o.ft = f.ft;
    return true;
  }
  int blocks() const { return (m.np() + setup.tally_block - 1) / setup.tally_block; }
  // the first listed pair whose particle a is at least p
  int first_pair_from(int p) const {
    const Pair probe{p, -1, 0.0, 0, 0.0};
    return static_cast<int>(std::lower_bound(pairs.begin(), pairs.end(), probe, before) - pairs.begin());
  }

  // each run's first pair in the list, from its first block, and the list's end
  void set_range_pairs(int threads) {
    for (int t = 0; t < threads; ++t) range_pair[t] = first_pair_from(std::min(m.np(), range_block[t] * setup.tally_block));
    range_pair[threads] = static_cast<int>(pairs.size());
  }

  // The threads' runs of blocks, and who owns which particle, anew for the list: runs of about
  // equal pair counts (or range_share's), cut at the block boundary nearest the share's end, or at
  // the other one where the nearest would leave a run empty (while the list holds only the
  // platens' pairs, the bottom row's block can hold half the list).
  void partition(int threads) {
    const int np = m.np(), nblocks = blocks(), n = static_cast<int>(pairs.size());
    if (range_share.size() != static_cast<size_t>(threads)) range_share.assign(threads, 1.0 / threads);
    range_block.resize(threads + 1);
    range_pair.resize(threads + 1);
    range_block[0] = 0;
    double upto = 0;
    for (int t = 1; t < threads; ++t) {
      upto += range_share[t - 1];
      const int k = std::clamp(static_cast<int>(std::lround(upto * n)), 0, n);
      int blk = nblocks;
      if (k < n) {
        blk = pairs[k].a / setup.tally_block;
        const int from = first_pair_from(std::min(np, blk * setup.tally_block));
        const int to = first_pair_from(std::min(np, (blk + 1) * setup.tally_block));
        if ((to - k < k - from && blk + 1 < nblocks) || blk <= range_block[t - 1]) ++blk;
      }
      range_block[t] = std::clamp(blk, range_block[t - 1], nblocks);
    }
    range_block[threads] = nblocks;
    set_range_pairs(threads);
    owner.assign(np, kNoPair);
    auto claim = [&](int p, uint8_t t) { owner[p] = owner[p] == kNoPair || owner[p] == t ? t : kShared; };
    for (int t = 0; t < threads; ++t)
      for (int k = range_pair[t]; k < range_pair[t + 1]; ++k) {
        claim(pairs[k].a, static_cast<uint8_t>(t));
        if (pairs[k].b < np) claim(pairs[k].b, static_cast<uint8_t>(t));
      }
    shared.clear();
    for (int p = 0; p < np; ++p)
      if (owner[p] == kShared) shared.push_back(p);
    // each shared particle's pairs in list order
    std::vector<int32_t> at(np, -1);
    for (size_t e = 0; e < shared.size(); ++e) at[shared[e]] = static_cast<int32_t>(e);
    shared_start.assign(shared.size() + 1, 0);
    for (const Pair& p : pairs) {
      if (at[p.a] >= 0) ++shared_start[at[p.a] + 1];
      if (p.b < np && at[p.b] >= 0) ++shared_start[at[p.b] + 1];
    }
    for (size_t e = 0; e < shared.size(); ++e) shared_start[e + 1] += shared_start[e];
    shared_pairs.resize(shared_start.back());
    std::vector<int32_t> fill(shared_start.begin(), shared_start.end() - 1);
    for (size_t k = 0; k < pairs.size(); ++k) {
      const uint32_t e = static_cast<uint32_t>(k) << 1;
      if (at[pairs[k].a] >= 0) shared_pairs[fill[at[pairs[k].a]]++] = pairs[k].b < np ? e | 1u : e;
      if (pairs[k].b < np && at[pairs[k].b] >= 0) shared_pairs[fill[at[pairs[k].b]]++] = e;
    }
    pair_force.resize(pairs.size());
    pair_touches.resize(pairs.size());
    partition_threads = threads;
    partition_stale = false;
  }

  // at a list change, new shares from the threads' times since the last balance, if they were
  // more than 2 % apart (a partition costs some passes over the list: not redone between changes)
  void balance(int threads) {
    std::vector<double> busy(threads), listed(threads);
    for (int t = 0; t < threads; ++t) busy[t] = range_busy_s[t].value, listed[t] = range_pair[t + 1] - range_pair[t];
    std::vector<double> share = balanced_shares(busy, listed);
    if (!share.empty()) range_share = std::move(share);
    range_busy_s.assign(threads, {0.0});
    lists_since_balance = 0;
  }

  // Blocks [first_block, last_block) (list pairs from first_pair on), on thread t: every pair's
  // law; its forces added into the particles `t` owns (all, on one thread), the others' to
  // pair_force; the blocks' sums and t's range tally.
  void evaluate_blocks(State& s, double dt, int first_block, int last_block, int first_pair, RangeTally& tally,
                       bool threaded, uint8_t t) {
    const int np = m.np(), n = static_cast<int>(pairs.size());
    const double* rad = m.p_radius.data();
    int k = first_pair;
    for (int blk = first_block; blk < last_block; ++blk) {
      const int end_a = std::min(np, (blk + 1) * setup.tally_block);
      BlockTally bt;
      for (; k < n && pairs[k].a < end_a; ++k) {
        Pair& pair = pairs[k];
        const bool wall = pair.b >= np;
        const bool own_a = !threaded || owner[pair.a] == t, own_b = wall || !threaded || owner[pair.b] == t;
        Outcome o;
        const bool touches = evaluate(pair, s, dt, o);
        if (!(own_a && own_b)) {
          pair_touches[k] = touches;
          if (touches) pair_force[k] = {o.fx, o.fy, o.ft};
        }
        if (!touches) continue;
        ++tally.active;
        bt.elastic += o.energy.elastic, bt.friction += o.energy.friction, bt.dashpot += o.energy.dashpot;
        if (o.fresh) bt.onset += o.onset;
        if (o.fraction > tally.max_overlap) tally.max_overlap = o.fraction, tally.max_a = pair.a, tally.max_b = wall ? -1 : pair.b;
        if (wall) {
          tally.walls.push_back({k, o.fx, o.fy});
          if (own_a) {
            s.fx[pair.a] += o.fx;
            s.fy[pair.a] += o.fy;
            s.tau[pair.a] -= rad[pair.a] * o.ft;
          }
          continue;
        }
        if (own_b) {
          s.fx[pair.b] += o.fx;
          s.fy[pair.b] += o.fy;
        }
        if (own_a) {
          s.fx[pair.a] -= o.fx;
          s.fy[pair.a] -= o.fy;
          s.tau[pair.a] -= rad[pair.a] * o.ft;
        }
        if (own_b) s.tau[pair.b] -= rad[pair.b] * o.ft;
      }
      block_tally[blk] = bt;
    }
  }

  // Each shared particle's pairs' forces, in list order, on top of what it held.
  void gather_shared(State& s, int first, int last) const {
    const double* rad = m.p_radius.data();
    for (int e = first; e < last; ++e) {
      const int p = shared[e];
      double fx = s.fx[p], fy = s.fy[p], tau = s.tau[p];
      const double r = rad[p];
      for (int q = shared_start[e]; q < shared_start[e + 1]; ++q) {
        const uint32_t k = shared_pairs[q] >> 1;
        if (!pair_touches[k]) continue;
        const PairForce& f = pair_force[k];
        if (shared_pairs[q] & 1u) {
          fx -= f.fx;
          fy -= f.fy;
        } else {
          fx += f.fx;
          fy += f.fy;
        }
        tau -= r * f.ft;
      }
      s.fx[p] = fx;
      s.fy[p] = fy;
      s.tau[p] = tau;
    }
  }

  void set_reference(int p, const State& s) {
    ref_ux[p] = s.ux[p];
    ref_uy[p] = s.uy[p];
    ref_b2[p] = to_b2(m.p_x0[p] + s.ux[p], m.p_y0[p] + s.uy[p]);
  }
  void make_proxy(int p, const State& s) {
    if (proxy[p] >= 0) return;
    set_reference(p, s);
    const float r = skin_radius(p);
    proxy[p] = tree.CreateProxy(box_around(ref_b2[p], r, r), reinterpret_cast<void*>(uintptr_t(p) + 1));
    active.push_back(p);
  }

  bool exposed(int p, const State& s) const {
    return s.intact_beams[p] < m.enclosing_beams(p);
  }
  void activate_with_neighbours(int p, const State& s) {
    make_proxy(p, s);
    for (int k = m.adj_start[p]; k < m.adj_start[p + 1]; ++k) make_proxy(m.other_end(k, p), s);
  }

  // `type` is the kind Box2D would give the wall's body (the top platen b2_kinematicBody); the
  // plane's `moves` is what moves it here
  void make_wall(Wall w, [[maybe_unused]] b2BodyType type, double cx, double cy, double hx, double hy, Plane pl) {
    plane[w] = pl;
    plane[w].lo = pl.nx == 0 ? cx - hx : cy - hy;
    plane[w].hi = pl.nx == 0 ? cx + hx : cy + hy;
    wall_cx[w] = cx, wall_cy[w] = cy, wall_hx[w] = hx, wall_hy[w] = hy;
    wall_proxy[w] = tree.CreateProxy(wall_box(w), reinterpret_cast<void*>(uintptr_t(m.np() + w) + 1));
  }

  // Some particle or the platen has moved `trigger` since the reference poses.
  // With a team, the bodies' check on its threads: serial, it was about 3 % of the post-peak
  // 1e5 step on two threads.
  bool moved_too_far(const State& s, ThreadTeam* team) {
    const double t2 = trigger * trigger;
    if (wall_proxy[kTop] >= 0 && std::abs(s.platen_displacement - ref_platen) > trigger) return true;
    // a moving side wall as a particle (its travel alone against the trigger, as the platen's)
    for (int w = kLeft; w <= kRight; ++w)
      if (wall_proxy[w] >= 0 && plane[w].moves && std::abs(s.side_advance[w - kLeft] - ref_side[w - kLeft]) > trigger)
        return true;
    auto far_in = [&](int first, int last) {
      bool far = false;
      for (int e = first; e < last; ++e) {
        const int p = active[e];
        const double dx = s.ux[p] - ref_ux[p], dy = s.uy[p] - ref_uy[p];
        far |= dx * dx + dy * dy > t2;
      }
      return far;
    };
    const int n = static_cast<int>(active.size());
    if (!team || n < setup.threaded_min_bodies) return far_in(0, n);
    moved.resize(team->size());
    team->run([&](int t, int T) {
      int first, last;
      ThreadTeam::range(n, t, T, first, last);
      moved[t].value = far_in(first, last);
    });
    for (const PerThread<bool>& f : moved)
      if (f.value) return true;
    return false;
  }
  std::vector<PerThread<bool>> moved;  // per thread: a body of its range moved too far

  // new pair entries from `scratch` (sorted, unique keys) into the list, keeping listed ones
  void merge_new_pairs() {
    if (scratch.empty()) return;
    std::vector<Pair> merged;
    merged.reserve(pairs.size() + scratch.size());
    inserted_before.clear();
    size_t i = 0, k = 0;
    while (i < pairs.size() || k < scratch.size()) {
      if (k == scratch.size() || (i < pairs.size() && !before(scratch[k], pairs[i]))) {
        if (k < scratch.size() && same(pairs[i], scratch[k])) ++k;
        merged.push_back(pairs[i++]);
      } else {
        inserted_before.push_back(static_cast<int>(i));
        merged.push_back(scratch[k++]);
      }
    }
    pairs.swap(merged);
    list_changed = true;
    if (!partition_stale) partition_stale = !carry_partition_over();
  }

  // After a merge: the partition of the list before it, carried over to the new pairs, if that
  // is the partition of the same runs a fresh one would make: each new pair's ends owned by no
  // thread or by the thread of its own run (a fracturing specimen adds pairs nearly every step,
  // and a fresh partition passes over every pair and particle). False where an end would become
  // shared: partition anew. No sum depends on the partition; only the threads' runs do.
  bool carry_partition_over() {
    const int threads = partition_threads, np = m.np();
    if (threads < 2) return false;  // never partitioned
    for (size_t j = 0; j < inserted_before.size(); ++j) {
      const Pair& p = pairs[static_cast<size_t>(inserted_before[j]) + j];
      const int blk = p.a / setup.tally_block;
      const uint8_t t = static_cast<uint8_t>(std::upper_bound(range_block.begin(), range_block.end() - 1, blk) -
                                             range_block.begin() - 1);
      for (const int end : {p.a, p.b < np ? p.b : -1}) {
        if (end < 0) continue;
        if (owner[end] == kNoPair) owner[end] = t;
        else if (owner[end] != t) return false;
      }
    }
    set_range_pairs(threads);
    // the shared particles' pairs, old indices to new: after every new pair inserted at or before them
    for (uint32_t& e : shared_pairs) {
      const uint32_t k = e >> 1;
      const auto shift = std::upper_bound(inserted_before.begin(), inserted_before.end(), static_cast<int>(k)) -
                         inserted_before.begin();
      e = ((k + static_cast<uint32_t>(shift)) << 1) | (e & 1u);
    }
    pair_force.resize(pairs.size());
    pair_touches.resize(pairs.size());
    return true;
  }
  void note_wall_pairs() {
    for (const Pair& p : pairs)
      if (p.b >= m.np()) wall_reported[p.a] |= uint8_t(1u << (p.b - m.np()));
  }

  // The whole list anew from the current poses; springs carried over by key. With a team, the
  // queries (the build's cost: the tree's nodes miss the cache) are shared between its threads
  // by chunks of particles, and their pairs joined in particle order: the list of one thread.
  void build(const State& s, ThreadTeam* team) {
    for (int p : active) {
      set_reference(p, s);
      const float r = skin_radius(p);
      tree.MoveProxy(proxy[p], box_around(ref_b2[p], r, r), b2Vec2(0.0f, 0.0f));
    }
    if (wall_proxy[kTop] >= 0) {
      ref_platen = s.platen_displacement;
      tree.MoveProxy(wall_proxy[kTop], wall_box(kTop), b2Vec2(0.0f, 0.0f));
    }
    for (int w = kLeft; w <= kRight; ++w)
      if (wall_proxy[w] >= 0 && plane[w].moves) {
        ref_side[w - kLeft] = s.side_advance[w - kLeft];
        tree.MoveProxy(wall_proxy[w], wall_box(w), b2Vec2(0.0f, 0.0f));
      }
    scratch.clear();
    const int threads = team && active.size() >= static_cast<size_t>(setup.threaded_min_bodies) ? team->size() : 1;
    if (threads == 1) {
      list_pairs(0, m.np(), s, found, scratch);
    } else {
      // chunks of kBuildChunk bodies, one a thread per round, their pairs joined in chunk order
      // after each round: a thread holds only one chunk's pairs aside (the list's memory)
      constexpr int kBuildChunk = 2048;
      std::vector<int> bounds = {0};
      for (int p = 0, seen = 0; p < m.np(); ++p)
        if (proxy[p] >= 0 && ++seen % kBuildChunk == 0) bounds.push_back(p + 1);
      if (bounds.back() != m.np()) bounds.push_back(m.np());
      const int chunks = static_cast<int>(bounds.size()) - 1;
      build_found.resize(threads);
      build_pairs.resize(threads);
      team->run([&](int t, int T) {
        for (int round = 0; round < chunks; round += T) {
          const int c = round + t;
          build_pairs[t].value.clear();
          if (c < chunks) list_pairs(bounds[c], bounds[c + 1], s, build_found[t].value, build_pairs[t].value);
          team->barrier();
          if (t == 0)
            for (const PerThread<std::vector<Pair>>& part : build_pairs)
              scratch.insert(scratch.end(), part.value.begin(), part.value.end());
          team->barrier();
        }
      });
    }
    // springs: both lists in key order; every pair that touched is listed again
    size_t i = 0;
    for (Pair& n : scratch) {
      while (i < pairs.size() && before(pairs[i], n)) ++i;
      if (i < pairs.size() && same(pairs[i], n)) n.xi = pairs[i].xi, n.seen = pairs[i].seen;
    }
    pairs.swap(scratch);
    partition_stale = list_changed = true;
    std::fill(wall_reported.begin(), wall_reported.end(), uint8_t(0));
    note_wall_pairs();
    list_stale = false;
  }

  // Particles that just got a proxy, and pairs just freed, into the list without a rebuild: the
  // newcomers' reference pose is now, the others' stays, so the list's promise still holds.
  void add_to_list(const State& s, const std::vector<int>& newcomers, const std::vector<BreakEvent>& events) {
    scratch.clear();
    for (int p : newcomers) {
      query(p, found);
      for (int q : found) {
        if (q == p || !listed_kind(q) || !skin_overlap(p, q)) continue;
        if (q < m.np() && bonded(p, q, s)) continue;
        const int a = std::min(p, q), b = std::max(p, q);
        scratch.push_back(new_pair(a, b));
      }
    }
    for (const BreakEvent& e : events) {
      const int a = std::min(m.b_i[e.beam], m.b_j[e.beam]), b = std::max(m.b_i[e.beam], m.b_j[e.beam]);
      if (listed_kind(b)) scratch.push_back(new_pair(a, b));
    }
    std::sort(scratch.begin(), scratch.end(), before);
    scratch.erase(std::unique(scratch.begin(), scratch.end(), same),
                  scratch.end());
    merge_new_pairs();
    note_wall_pairs();
  }
};

ContactWorld::ContactWorld(const Model& m, const State& s, const ContactSetup& setup)
    : impl_(std::make_unique<Impl>(m, setup)) {
  Impl& w = *impl_;
  for (int p = 0; p < m.np(); ++p) {
    if (!setup.lazy_bodies) {
      w.make_proxy(p, s);
      continue;
    }
    bool near_exposed = w.exposed(p, s);
    for (int k = m.adj_start[p]; k < m.adj_start[p + 1] && !near_exposed; ++k)
      near_exposed = w.exposed(m.other_end(k, p), s);
    if (near_exposed) w.make_proxy(p, s);
  }
  make_walls();
  stats_.bodies = static_cast<int>(w.active.size());
}

void ContactWorld::make_walls() {
  Impl& w = *impl_;
  const Model& m = w.m;
  const ContactSetup& setup = w.setup;
  const double width = m.right - m.left, height = m.top - m.bottom;
  const double cx = 0.5 * (m.left + m.right), cy = 0.5 * (m.bottom + m.top);
  const double thick = 2.0 * (m.p_radius.empty() ? 0.01 : m.p_radius[0]);
  if (setup.platens) {
    const double hx = width;  // reaches half a width beyond each side
    w.top_rest_x = cx;
    w.top_rest_y = m.top + thick;
    w.make_wall(kTop, b2_kinematicBody, cx, m.top + thick, hx, thick, {cx, m.top, 0, -1, true, setup.platen_mu, 1.0});
    w.make_wall(kBottom, b2_staticBody, cx, m.bottom - thick, hx, thick, {cx, m.bottom, 0, 1, false, setup.platen_mu, 1.0});
  }
  if (setup.lateral_restraint) {
    const double hy = height;
    w.make_wall(kLeft, b2_staticBody, m.left - thick, cy, thick, hy, {m.left, cy, 1, 0, setup.side_walls_move, setup.restraint_mu, setup.restraint_stiffness});
    w.make_wall(kRight, b2_staticBody, m.right + thick, cy, thick, hy, {m.right, cy, -1, 0, setup.side_walls_move, setup.restraint_mu, setup.restraint_stiffness});
  }
}

void ContactWorld::save(ByteWriter& out) const {
  const Impl& w = *impl_;
  std::vector<uint8_t> has_body(w.proxy.size());
  for (size_t p = 0; p < w.proxy.size(); ++p) has_body[p] = w.proxy[p] >= 0;
  out.put_vector(has_body);
  // the springs that count at the next step (those that touched at the last one), in key order:
  // the same state writes the same bytes, whenever the list was last built
  std::vector<uint64_t> keys;
  std::vector<double> xi;
  for (const Impl::Pair& p : w.pairs)
    if (p.seen == w.last_step) keys.push_back(w.pair_key(p.a, p.b)), xi.push_back(p.xi);
  out.put_vector(keys);
  out.put_vector(xi);
  out.put(w.last_step);
  out.put_vector(w.near_wall[0]);
  out.put_vector(w.near_wall[1]);
  out.put(stats_.pair_audits);
  out.put(stats_.full_audits);
}

void ContactWorld::restore(ByteReader& in, const State& s) {
  const Model& m = impl_->m;
  const ContactSetup setup = impl_->setup;
  const std::vector<uint8_t> has_body = in.get_vector<uint8_t>(m.np());
  const std::vector<uint64_t> keys = in.get_vector<uint64_t>();
  const std::vector<double> xi = in.get_vector<double>(static_cast<int64_t>(keys.size()));
  const int64_t last_step = in.get<int64_t>();
  std::vector<int> near[2] = {in.get_vector<int>(), in.get_vector<int>()};
  for (const auto& list : near)
    for (int p : list)
      if (p < 0 || p >= m.np()) in.fail("a particle index out of range");
  const int64_t pair_audits = in.get<int64_t>(), full_audits = in.get<int64_t>();

  // a new tree with the same proxies, the walls, and the springs; the list is built at the
  // next step (which pairs it holds beyond the touching ones changes no number)
  impl_ = std::make_unique<Impl>(m, setup);
  Impl& w = *impl_;
  for (int p = 0; p < m.np(); ++p)
    if (has_body[p]) w.make_proxy(p, s);
  make_walls();
  const uint64_t base = static_cast<uint64_t>(m.np()) + 1 + kWalls;
  for (size_t k = 0; k < keys.size(); ++k) {
    const uint64_t a1 = keys[k] / base, b1 = keys[k] % base;
    if (a1 < 1 || a1 > uint64_t(m.np()) || b1 <= a1 || b1 >= base || (k > 0 && keys[k] <= keys[k - 1]))
      in.fail("a contact spring of no pair");
    Impl::Pair p = w.new_pair(int(a1 - 1), int(b1 - 1));
    p.xi = xi[k];
    p.seen = last_step;
    w.pairs.push_back(p);
  }
  w.last_step = last_step;
  w.list_stale = true;
  w.near_wall[0] = std::move(near[0]);
  w.near_wall[1] = std::move(near[1]);
  stats_ = ContactStats{};
  stats_.pair_audits = pair_audits;
  stats_.full_audits = full_audits;
  stats_.bodies = static_cast<int>(w.active.size());
}

ContactWorld::~ContactWorld() = default;

double ContactWorld::units_per_metre() const { return impl_->scale; }

void ContactWorld::on_beams_broken(const State& s, const std::vector<BreakEvent>& events) {
  Impl& w = *impl_;
  const size_t before = w.active.size();
  for (const BreakEvent& e : events) {
    w.activate_with_neighbours(w.m.b_i[e.beam], s);
    w.activate_with_neighbours(w.m.b_j[e.beam], s);
  }
  if (!w.list_stale) {
    const std::vector<int> newcomers(w.active.begin() + static_cast<std::ptrdiff_t>(before), w.active.end());
    w.add_to_list(s, newcomers, events);
  }
  stats_.bodies = static_cast<int>(w.active.size());
}

void ContactWorld::accumulate_contact_forces(State& s, double dt, ThreadTeam* team) {
  Impl& w = *impl_;
  const Model& m = w.m;
  const int np = m.np();

  // 1. the neighbour list from Box2D's tree, when the reference poses have gone stale
  if (w.list_stale || w.moved_too_far(s, team)) w.build(s, team), ++stats_.list_builds;
  w.last_step = s.step;

  // 2. forces from the double state, over the listed pairs in key order
  s.load = s.load_bottom = 0;
  s.side_load[0] = s.side_load[1] = 0;
  s.side_contacts[0] = s.side_contacts[1] = 0;
  stats_.candidate_pairs = static_cast<int>(w.pairs.size());
  w.block_tally.resize(w.blocks());
  // a short list is not worth the threads' start (the bytes are the same either way)
  const int threads = team && w.pairs.size() >= static_cast<size_t>(w.setup.threaded_min_pairs) ? team->size() : 1;
  w.range_tally.resize(threads);
  for (PerThread<RangeTally>& r : w.range_tally) {
    RangeTally& rt = r.value;  // its wall list keeps its storage
    rt.active = 0, rt.max_overlap = 0, rt.max_a = rt.max_b = -1;
    rt.walls.clear();
  }
  if (threads > 1) {
    if (w.partition_threads != threads) {
      w.range_share.clear(), w.range_busy_s.assign(threads, {0.0}), w.lists_since_balance = 0;
      w.partition_stale = true;
    } else if (w.list_changed && ++w.lists_since_balance >= Impl::kBalanceLists) {
      w.balance(threads);
      w.partition_stale = true;  // the new shares take effect
    }
    w.list_changed = false;
    if (w.partition_stale) w.partition(threads);
    team->run([&](int t, int T) {
      const auto start = std::chrono::steady_clock::now();
      w.evaluate_blocks(s, dt, w.range_block[t], w.range_block[t + 1], w.range_pair[t], w.range_tally[t].value, true,
                        static_cast<uint8_t>(t));
      w.range_busy_s[t].value += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      team->barrier();
      int first, last;
      ThreadTeam::range(static_cast<int64_t>(w.shared.size()), t, T, first, last);
      w.gather_shared(s, first, last);
    });
  } else {
    w.evaluate_blocks(s, dt, 0, w.blocks(), 0, w.range_tally[0].value, false, 0);
  }
  // the sums: blocks in order, the ranges in list order
  stats_.elastic_energy = stats_.friction_dissipated = stats_.dashpot_dissipated = stats_.onset_energy = 0;
  for (const BlockTally& bt : w.block_tally) {
    stats_.elastic_energy += bt.elastic, stats_.friction_dissipated += bt.friction, stats_.dashpot_dissipated += bt.dashpot;
    stats_.onset_energy += bt.onset;
  }
  stats_.active_contacts = 0;
  stats_.max_overlap = 0;
  for (const PerThread<RangeTally>& r : w.range_tally) {
    const RangeTally& rt = r.value;
    stats_.active_contacts += rt.active;
    if (rt.max_overlap > stats_.max_overlap)
      stats_.max_overlap = rt.max_overlap, stats_.max_overlap_a = rt.max_a, stats_.max_overlap_b = rt.max_b;
    for (const WallTouch& wt : rt.walls) {
      const int wi = w.pairs[wt.pair].b - np;
      if (wi == kTop) s.load -= wt.fy;
      if (wi == kBottom) s.load_bottom += wt.fy;
      if (wi >= kLeft) {
        const Plane& pl = w.plane[wi];
        s.side_load[wi - kLeft] += wt.fx * pl.nx + wt.fy * pl.ny, ++s.side_contacts[wi - kLeft];
      }
    }
  }
  if (w.setup.audit_every > 0) {
    const auto t0 = std::chrono::steady_clock::now();
    stats_.missed = false;
    stats_.missed_overlap = 0;
    const bool full = s.step % w.setup.audit_every == 0;
    audit_walls(s, full);
    if (full) audit_pairs(s);
    stats_.audit_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
}

void ContactWorld::note_miss(double fraction, int a, int b, const char* wall) {
  if (fraction <= stats_.missed_overlap) return;
  stats_.missed = true;
  stats_.missed_overlap = fraction;
  stats_.missed_a = a;
  stats_.missed_b = b;
  stats_.missed_wall = wall;
}

// Every wall against the particles, in double, whether or not they are Box2D bodies: the overlap
// with the wall's plane, over the wall's face. `all`: every particle, which also lists those
// within a radius of a wall; otherwise only those listed (a particle farther away would have to
// cover a radius between two full passes to touch unseen, 25 m/s at the cube's 1 us step and
// 100 steps apart, and the next full pass would still see the overlap).
void ContactWorld::audit_walls(const State& s, bool all) {
  Impl& w = *impl_;
  const Model& m = w.m;
  const double tol = w.setup.audit_tolerance, keep = 1.0 - tol;
  const double* r = m.p_radius.data();
  const uint8_t* seen = w.wall_reported.data();
  for (int axis = 0; axis < 2; ++axis) {
    const int wa = axis == 0 ? kBottom : kLeft, wb = axis == 0 ? kTop : kRight;  // facing each other
    if (w.wall_proxy[wa] < 0) continue;
    const Plane &pa = w.plane[wa], &pb = w.plane[wb];
    const bool horizontal = axis == 0;
    const double* q0 = horizontal ? m.p_y0.data() : m.p_x0.data();  // across the planes
    const double* uq = horizontal ? s.uy.data() : s.ux.data();
    const double* a0 = horizontal ? m.p_x0.data() : m.p_y0.data();  // along them
    const double* ua = horizontal ? s.ux.data() : s.uy.data();
    const double sa = horizontal ? pa.ny : pa.nx, sb = horizontal ? pb.ny : pb.nx;
    // the planes where they are now (the top platen moved down, the side walls in)
    const double adv_a = pa.moves ? Impl::advance(wa, s) : 0.0, adv_b = pb.moves ? Impl::advance(wb, s) : 0.0;
    const double at_a = horizontal ? pa.y0 + pa.ny * adv_a : pa.x0 + pa.nx * adv_a;
    const double at_b = horizontal ? pb.y0 + pb.ny * adv_b : pb.x0 + pb.nx * adv_b;
    // overlap past the tolerance [m] of particle p with each wall
    auto over_a = [&](int p) { return keep * r[p] - sa * ((q0[p] + uq[p]) - at_a); };
    auto over_b = [&](int p) { return keep * r[p] - sb * ((q0[p] + uq[p]) - at_b); };
    auto check = [&](int p, int wi, double over) {
      const double along = a0[p] + ua[p];
      if (over > 0 && !(seen[p] >> wi & 1u) && along >= w.plane[wi].lo && along <= w.plane[wi].hi)
        note_miss(over / r[p] + tol, p, -1, kWallName[wi]);
    };
    std::vector<int>& near = w.near_wall[axis];
    if (all) {
      near.clear();
      for (int p = 0; p < m.np(); ++p) {
        const double oa = over_a(p), ob = over_b(p);
        if (std::max(oa, ob) > -r[p]) near.push_back(p);
        check(p, wa, oa);
        check(p, wb, ob);
      }
    } else {
      for (int p : near) {
        check(p, wa, over_a(p));
        check(p, wb, over_b(p));
      }
    }
  }
}

void ContactWorld::audit_pairs(const State& s) {
  Impl& w = *impl_;
  const Model& m = w.m;
  const double tol = w.setup.audit_tolerance;
  ++stats_.pair_audits;
  auto check = [&](int a, int b) {
    if (a > b) std::swap(a, b);
    const double dx = (m.p_x0[b] - m.p_x0[a]) + (s.ux[b] - s.ux[a]);
    const double dy = (m.p_y0[b] - m.p_y0[a]) + (s.uy[b] - s.uy[a]);
    const double rmin = std::min(m.p_radius[a], m.p_radius[b]);
    const double reach = m.p_radius[a] + m.p_radius[b] - tol * rmin;
    if (dx * dx + dy * dy >= reach * reach) return;
    if (w.bonded(a, b, s) || w.reported(a, b)) return;
    note_miss((m.p_radius[a] + m.p_radius[b] - std::sqrt(dx * dx + dy * dy)) / rmin, a, b, "");
  };
  // A pair no beam ever linked is min_rest_gap apart at rest; it can only touch once the spread
  // of the displacements has closed that gap. Until then only the broken beams' pairs can.
  double uxmin = INFINITY, uxmax = -INFINITY, uymin = INFINITY, uymax = -INFINITY;
  for (int p = 0; p < m.np(); ++p) {
    uxmin = std::min(uxmin, s.ux[p]), uxmax = std::max(uxmax, s.ux[p]);
    uymin = std::min(uymin, s.uy[p]), uymax = std::max(uymax, s.uy[p]);
  }
  if (m.np() > 0 && std::hypot(uxmax - uxmin, uymax - uymin) < w.min_rest_gap) {
    for (int b = 0; b < m.nb(); ++b)
      if (s.beam_status[b] != BeamStatus::intact) check(m.b_i[b], m.b_j[b]);
    return;
  }
  ++stats_.full_audits;
  w.ax.resize(m.np());
  w.ay.resize(m.np());
  for (int p = 0; p < m.np(); ++p) w.ax[p] = m.p_x0[p] + s.ux[p], w.ay[p] = m.p_y0[p] + s.uy[p];
  for_each_close_pair(w.ax, w.ay, 2 * w.r_max, w.cells, check);
}

}  // namespace bp2d
