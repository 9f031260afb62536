// SPDX-License-Identifier: MIT
#include "engine/contact_b2.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <unordered_map>

#include <box2d/box2d.h>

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
  bool moves;      // moves with the top platen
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

struct ContactWorld::Impl : public b2ContactFilter {
  const Model& m;
  const State* live = nullptr;  // the filter answers from the live broken flags
  ContactSetup setup;
  double scale;                 // Box2D units per metre: every particle is ~5 units across
  b2World world{b2Vec2(0.0f, 0.0f)};
  std::vector<b2Body*> body;    // per particle, nullptr while it cannot touch anything
  std::vector<double> synced_x, synced_y;  // pose Box2D last saw [m]
  double sync_tolerance;        // re-sync a body once it drifts this far [m]
  b2Body* wall_body[kWalls] = {nullptr, nullptr, nullptr, nullptr};
  Plane plane[kWalls];
  double synced_platen = 0;
  double top_rest_x = 0, top_rest_y = 0;  // the top platen's centre at rest, specimen frame [m]
  // tangential spring per pair, keyed by (a, b) contact ids; stale entries dropped each step
  struct History { double xi; int64_t seen; };
  std::unordered_map<uint64_t, History> history;
  // touching pairs of this step, (pair id, particle/wall ids), sorted so that forces add up in
  // one order whatever order Box2D keeps its contacts in
  struct Pair { uint64_t key; uintptr_t a, b; };
  std::vector<Pair> pairs;
  // the audit's own view: which wall pairs Box2D reported this step (bit w per particle), the
  // smallest rest gap of two particles no beam ever linked, scratch for the cell grid
  std::vector<uint8_t> wall_reported;
  std::vector<int> near_wall[2];  // particles within a radius of the platens [0], of the side walls [1]
  double r_max = 0;
  double min_rest_gap = 0;
  std::vector<std::pair<uint64_t, int>> cells;
  std::vector<double> ax, ay;

  uint64_t pair_key(int a, int b) const {  // particles a < b
    return static_cast<uint64_t>(a + 1) * (m.np() + 1 + kWalls) + static_cast<uint64_t>(b + 1);
  }
  bool reported(int a, int b) const {
    const uint64_t key = pair_key(a, b);
    auto it = std::lower_bound(pairs.begin(), pairs.end(), key, [](const Pair& p, uint64_t k) { return p.key < k; });
    return it != pairs.end() && it->key == key;
  }
  bool bonded(int i, int j, const State& s) const {
    for (int k = m.adj_start[i]; k < m.adj_start[i + 1]; ++k)
      if (m.adj_other[k] == j && s.beam_status[m.adj_beam[k]] == BeamStatus::intact) return true;
    return false;
  }
  // signed distance of particle p's centre from the plane of a wall, for the contact force
  double wall_distance(int p, const Plane& pl, const State& s) const {
    const double shift = pl.moves ? -s.platen_displacement : 0.0;
    return (m.p_x0[p] - pl.x0) * pl.nx + (m.p_y0[p] - pl.y0 - shift) * pl.ny + s.ux[p] * pl.nx + s.uy[p] * pl.ny;
  }

  Impl(const Model& model, const ContactSetup& s) : m(model), setup(s) {
    double mean_r = 0;
    for (double r : m.p_radius) mean_r += r;
    mean_r /= std::max(1, m.np());
    scale = 2.5 / mean_r;
    sync_tolerance = 0.25 * s.skin * (m.p_radius.empty() ? 0 : *std::min_element(m.p_radius.begin(), m.p_radius.end()));
    world.SetContactFilter(this);
    world.SetAllowSleeping(false);
    body.assign(m.np(), nullptr);
    synced_x.assign(m.np(), 0);
    synced_y.assign(m.np(), 0);
    wall_reported.assign(m.np(), 0);
    for (double r : m.p_radius) r_max = std::max(r_max, r);
    // rest gaps of pairs no beam links (second neighbours: (sqrt 3 - 1) d), looked for up to
    // 2 r_max; farther ones are at least that
    min_rest_gap = 2 * r_max;
    for_each_close_pair(m.p_x0, m.p_y0, 4 * r_max, cells, [&](int i, int j) {
      for (int k = m.adj_start[i]; k < m.adj_start[i + 1]; ++k)
        if (m.adj_other[k] == j) return;
      const double gap = std::hypot(m.p_x0[j] - m.p_x0[i], m.p_y0[j] - m.p_y0[i]) - m.p_radius[i] - m.p_radius[j];
      min_rest_gap = std::min(min_rest_gap, gap);
    });
  }
  ~Impl() override { world.SetContactFilter(nullptr); }

  // the one place lengths cross into Box2D: specimen frame [m] -> Box2D units. Box2D works in
  // the specimen's frame, never the world's: a float32 position 1e4 m out (1e7 units) is good to
  // a unit, a fifth of a particle. m.origin_x/y belongs to the output files alone.
  b2Vec2 to_b2(double x, double y) const {
    return b2Vec2(float((setup.test_b2_shift_x + x) * scale), float((setup.test_b2_shift_y + y) * scale));
  }

  bool ShouldCollide(b2Fixture* a, b2Fixture* b) override {
    const uintptr_t ua = a->GetUserData().pointer, ub = b->GetUserData().pointer;
    if (ua >= kWallTag || ub >= kWallTag) return true;
    const int i = static_cast<int>(ua - 1), j = static_cast<int>(ub - 1);
    for (int k = m.adj_start[i]; k < m.adj_start[i + 1]; ++k)
      if (m.adj_other[k] == j && live->beam_status[m.adj_beam[k]] == BeamStatus::intact) return false;
    return true;
  }

  void make_body(int p, const State& s) { make_body_at(p, s.ux[p], s.uy[p]); }
  // a body at the displacement (ux, uy): where Box2D is told the particle is
  void make_body_at(int p, double ux, double uy) {
    if (body[p]) return;
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position = to_b2(m.p_x0[p] + ux, m.p_y0[p] + uy);
    def.bullet = false;
    b2Body* b = world.CreateBody(&def);
    b2CircleShape circle;
    circle.m_radius = float(m.p_radius[p] * (1.0 + setup.skin) * scale);
    b2FixtureDef fd;
    fd.shape = &circle;
    fd.density = 1.0f;
    fd.friction = 0.0f;     // Box2D's own response is never used
    fd.restitution = 0.0f;
    fd.userData.pointer = static_cast<uintptr_t>(p) + 1;
    b->CreateFixture(&fd);
    body[p] = b;
    synced_x[p] = ux;
    synced_y[p] = uy;
  }

  bool exposed(int p, const State& s) const {
    return s.intact_beams[p] < m.enclosing_beams(p);
  }
  void activate_with_neighbours(int p, const State& s) {
    make_body(p, s);
    for (int k = m.adj_start[p]; k < m.adj_start[p + 1]; ++k) make_body(m.adj_other[k], s);
  }

  void make_wall(Wall w, b2BodyType type, double cx, double cy, double hx, double hy, Plane pl) {
    b2BodyDef def;
    def.type = type;
    def.position = to_b2(cx, cy);
    wall_body[w] = world.CreateBody(&def);
    b2PolygonShape box;
    box.SetAsBox(float(hx * scale), float(hy * scale));
    b2FixtureDef fd;
    fd.shape = &box;
    fd.userData.pointer = kWallTag + w;
    wall_body[w]->CreateFixture(&fd);
    plane[w] = pl;
    plane[w].lo = pl.nx == 0 ? cx - hx : cy - hy;
    plane[w].hi = pl.nx == 0 ? cx + hx : cy + hy;
  }
};

ContactWorld::ContactWorld(const Model& m, const State& s, const ContactSetup& setup)
    : impl_(std::make_unique<Impl>(m, setup)) {
  Impl& w = *impl_;
  w.live = &s;
  for (int p = 0; p < m.np(); ++p) {
    if (!setup.lazy_bodies) {
      w.make_body(p, s);
      continue;
    }
    bool near_exposed = w.exposed(p, s);
    for (int k = m.adj_start[p]; k < m.adj_start[p + 1] && !near_exposed; ++k)
      near_exposed = w.exposed(m.adj_other[k], s);
    if (near_exposed) w.make_body(p, s);
  }
  make_walls();
  stats_.bodies = w.world.GetBodyCount() - (setup.platens ? 2 : 0) - (setup.lateral_restraint ? 2 : 0);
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
    w.make_wall(kLeft, b2_staticBody, m.left - thick, cy, thick, hy, {m.left, cy, 1, 0, false, setup.restraint_mu, setup.restraint_stiffness});
    w.make_wall(kRight, b2_staticBody, m.right + thick, cy, thick, hy, {m.right, cy, -1, 0, false, setup.restraint_mu, setup.restraint_stiffness});
  }
}

void ContactWorld::save(ByteWriter& out) const {
  const Impl& w = *impl_;
  std::vector<uint8_t> has_body(w.body.size());
  for (size_t p = 0; p < w.body.size(); ++p) has_body[p] = w.body[p] != nullptr;
  out.put_vector(has_body);
  out.put_vector(w.synced_x);
  out.put_vector(w.synced_y);
  out.put(w.synced_platen);
  // the springs in key order: the same state writes the same bytes
  std::vector<std::pair<uint64_t, Impl::History>> springs(w.history.begin(), w.history.end());
  std::sort(springs.begin(), springs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<uint64_t> keys(springs.size());
  std::vector<double> xi(springs.size());
  std::vector<int64_t> seen(springs.size());
  for (size_t k = 0; k < springs.size(); ++k) keys[k] = springs[k].first, xi[k] = springs[k].second.xi, seen[k] = springs[k].second.seen;
  out.put_vector(keys);
  out.put_vector(xi);
  out.put_vector(seen);
  out.put_vector(w.near_wall[0]);
  out.put_vector(w.near_wall[1]);
  out.put(stats_.pair_audits);
  out.put(stats_.full_audits);
}

void ContactWorld::restore(ByteReader& in, const State& s) {
  const Model& m = impl_->m;
  const ContactSetup setup = impl_->setup;
  const std::vector<uint8_t> has_body = in.get_vector<uint8_t>(m.np());
  const std::vector<double> sx = in.get_vector<double>(m.np()), sy = in.get_vector<double>(m.np());
  const double synced_platen = in.get<double>();
  const std::vector<uint64_t> keys = in.get_vector<uint64_t>();
  const std::vector<double> xi = in.get_vector<double>(static_cast<int64_t>(keys.size()));
  const std::vector<int64_t> seen = in.get_vector<int64_t>(static_cast<int64_t>(keys.size()));
  std::vector<int> near[2] = {in.get_vector<int>(), in.get_vector<int>()};
  for (const auto& list : near)
    for (int p : list)
      if (p < 0 || p >= m.np()) in.fail("a particle index out of range");
  const int64_t pair_audits = in.get<int64_t>(), full_audits = in.get<int64_t>();

  // a new world: the bodies where Box2D last saw them, then the walls, then the platen's pose
  impl_ = std::make_unique<Impl>(m, setup);
  Impl& w = *impl_;
  w.live = &s;
  for (int p = 0; p < m.np(); ++p)
    if (has_body[p]) w.make_body_at(p, sx[p], sy[p]);
  make_walls();
  if (w.wall_body[kTop] && synced_platen != 0)
    w.wall_body[kTop]->SetTransform(w.to_b2(w.top_rest_x, w.top_rest_y - synced_platen), 0.0f);
  w.synced_platen = synced_platen;
  for (size_t k = 0; k < keys.size(); ++k) w.history[keys[k]] = {xi[k], seen[k]};
  w.near_wall[0] = std::move(near[0]);
  w.near_wall[1] = std::move(near[1]);
  stats_ = ContactStats{};
  stats_.pair_audits = pair_audits;
  stats_.full_audits = full_audits;
  for (b2Body* b : w.body) stats_.bodies += b != nullptr;
}

ContactWorld::~ContactWorld() = default;

double ContactWorld::units_per_metre() const { return impl_->scale; }

void ContactWorld::on_beams_broken(const State& s, const std::vector<BreakEvent>& events) {
  Impl& w = *impl_;
  for (const BreakEvent& e : events) {
    const int i = w.m.b_i[e.beam], j = w.m.b_j[e.beam];
    w.activate_with_neighbours(i, s);
    w.activate_with_neighbours(j, s);
    // the filter rejected this pair while bonded: ask Box2D to re-ask it, and make it look
    // for new pairs at the next update (SetTransform raises Box2D's new-contacts flag)
    b2Body* b = w.body[i];
    b->GetFixtureList()->Refilter();
    b->SetTransform(b->GetPosition(), 0.0f);
  }
  stats_.bodies = 0;
  for (b2Body* b : w.body) stats_.bodies += b != nullptr;
}

void ContactWorld::accumulate_contact_forces(State& s, double dt) {
  Impl& w = *impl_;
  const Model& m = w.m;
  w.live = &s;

  // 1. sync Box2D with the double state where it drifted past the tolerance
  const double tol2 = w.sync_tolerance * w.sync_tolerance;
  for (int p = 0; p < m.np(); ++p) {
    b2Body* b = w.body[p];
    if (!b) continue;
    const double ddx = s.ux[p] - w.synced_x[p], ddy = s.uy[p] - w.synced_y[p];
    if (ddx * ddx + ddy * ddy > tol2) {
      b->SetTransform(w.to_b2(m.p_x0[p] + s.ux[p], m.p_y0[p] + s.uy[p]), 0.0f);
      w.synced_x[p] = s.ux[p];
      w.synced_y[p] = s.uy[p];
    }
  }
  if (w.wall_body[kTop] && std::abs(s.platen_displacement - w.synced_platen) > w.sync_tolerance) {
    // absolute pose, from the rest centre and the travel in double, one cast: nothing accumulates
    w.wall_body[kTop]->SetTransform(w.to_b2(w.top_rest_x, w.top_rest_y - s.platen_displacement), 0.0f);
    w.synced_platen = s.platen_displacement;
  }

  // 2. pairs and manifolds only: dt = 0 skips Box2D's solver and integrator
  w.world.Step(0.0f, 0, 0);

  // 3. the pairs Box2D reports touching (skin included), in pair-id order
  w.pairs.clear();
  for (b2Contact* c = w.world.GetContactList(); c; c = c->GetNext()) {
    if (!c->IsTouching()) continue;
    uintptr_t ua = c->GetFixtureA()->GetUserData().pointer, ub = c->GetFixtureB()->GetUserData().pointer;
    if (ua > ub) std::swap(ua, ub);  // particles first, walls last; i < j
    if (ua >= kWallTag) continue;  // wall against wall
    if ((w.setup.test_drop_pairs == 1 && ub >= kWallTag) || (w.setup.test_drop_pairs == 2 && ub < kWallTag)) continue;
    if (ub >= kWallTag) w.wall_reported[ua - 1] |= uint8_t(1u << (ub - kWallTag));
    // pair id: particles are 1..np, walls np+1..np+4
    const uint64_t idb = ub >= kWallTag ? m.np() + 1 + (ub - kWallTag) : ub;
    w.pairs.push_back({static_cast<uint64_t>(ua) * (m.np() + 1 + kWalls) + idb, ua, ub});
  }
  std::sort(w.pairs.begin(), w.pairs.end(), [](const Impl::Pair& x, const Impl::Pair& y) { return x.key < y.key; });

  // 4. forces from the double state
  s.load = s.load_bottom = 0;
  stats_.candidate_pairs = static_cast<int>(w.pairs.size());
  stats_.active_contacts = 0;
  stats_.max_overlap = 0;
  stats_.elastic_energy = stats_.friction_dissipated = stats_.dashpot_dissipated = stats_.onset_energy = 0;
  auto book = [&](const ContactEnergy& e) {
    stats_.elastic_energy += e.elastic, stats_.friction_dissipated += e.friction, stats_.dashpot_dissipated += e.dashpot;
  };
  auto note_overlap = [&](double fraction, int a, int b) {
    if (fraction > stats_.max_overlap) stats_.max_overlap = fraction, stats_.max_overlap_a = a, stats_.max_overlap_b = b;
  };
  for (const Impl::Pair& pair : w.pairs) {
    const uint64_t key = pair.key;
    const uintptr_t ua = pair.a, ub = pair.b;
    const int j = static_cast<int>(ua - 1);  // the particle (body B)
    if (ub >= kWallTag) {
      const int wi = static_cast<int>(ub - kWallTag);
      const Plane& pl = w.plane[wi];
      const double dist = w.wall_distance(j, pl, s);  // the top platen moves down
      const double delta = m.p_radius[j] - dist;
      if (delta <= 0) continue;
      ++stats_.active_contacts;
      note_overlap(delta / m.p_radius[j], j, -1);
      const double tx = -pl.ny, ty = pl.nx;
      const double vpx = 0, vpy = pl.moves ? -s.platen_velocity : 0.0;
      const double rvx = s.vx[j] - s.omega[j] * m.p_radius[j] * tx - vpx;
      const double rvy = s.vy[j] - s.omega[j] * m.p_radius[j] * ty - vpy;
      auto& h = w.history[key];
      const bool fresh = h.seen != s.step - 1 && h.seen != s.step;
      if (fresh) h.xi = 0;  // a new touch starts unstretched
      h.seen = s.step;
      ContactLaw law = w.setup.particle;
      law.mu = pl.mu;
      law.kn *= pl.stiffness;
      law.kt *= pl.stiffness;
      const double vn = rvx * pl.nx + rvy * pl.ny, vt = rvx * tx + rvy * ty, xi_trial = h.xi + vt * dt;
      const ContactForce f = contact_force(law, delta, vn, vt, m.p_mass[j], dt, h.xi);
      book(contact_energy(law, delta, vn, dt, xi_trial, h.xi, f));
      if (fresh) stats_.onset_energy += 0.5 * law.kn * delta * delta;
      const double fx = f.fn * pl.nx + f.ft * tx, fy = f.fn * pl.ny + f.ft * ty;
      s.fx[j] += fx;
      s.fy[j] += fy;
      s.tau[j] -= m.p_radius[j] * f.ft;
      if (wi == kTop) s.load -= fy;
      if (wi == kBottom) s.load_bottom += fy;
      continue;
    }
    const int a = static_cast<int>(ua - 1), b = static_cast<int>(ub - 1);  // A = a, B = b
    const double dx = (m.p_x0[b] - m.p_x0[a]) + (s.ux[b] - s.ux[a]);
    const double dy = (m.p_y0[b] - m.p_y0[a]) + (s.uy[b] - s.uy[a]);
    const double dist = std::sqrt(dx * dx + dy * dy);
    const double ra = m.p_radius[a], rb = m.p_radius[b];
    const double delta = ra + rb - dist;
    if (delta <= 0 || dist == 0) continue;
    ++stats_.active_contacts;
    note_overlap(delta / std::min(ra, rb), a, b);
    const double nx = dx / dist, ny = dy / dist, tx = -ny, ty = nx;
    const double rvx = (s.vx[b] - s.omega[b] * rb * tx) - (s.vx[a] + s.omega[a] * ra * tx);
    const double rvy = (s.vy[b] - s.omega[b] * rb * ty) - (s.vy[a] + s.omega[a] * ra * ty);
    auto& h = w.history[key];
    const bool fresh = h.seen != s.step - 1 && h.seen != s.step;
    if (fresh) h.xi = 0;
    h.seen = s.step;
    const double m_eff = m.p_mass[a] * m.p_mass[b] / (m.p_mass[a] + m.p_mass[b]);
    const double vn = rvx * nx + rvy * ny, vt = rvx * tx + rvy * ty, xi_trial = h.xi + vt * dt;
    const ContactForce f = contact_force(w.setup.particle, delta, vn, vt, m_eff, dt, h.xi);
    book(contact_energy(w.setup.particle, delta, vn, dt, xi_trial, h.xi, f));
    if (fresh) stats_.onset_energy += 0.5 * w.setup.particle.kn * delta * delta;
    const double fx = f.fn * nx + f.ft * tx, fy = f.fn * ny + f.ft * ty;
    s.fx[b] += fx;
    s.fy[b] += fy;
    s.fx[a] -= fx;
    s.fy[a] -= fy;
    s.tau[a] -= ra * f.ft;
    s.tau[b] -= rb * f.ft;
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
  for (const Impl::Pair& pair : w.pairs)
    if (pair.b >= kWallTag) w.wall_reported[pair.a - 1] = 0;

  // drop the springs of pairs that no longer touch (map order does not touch any number)
  if (w.history.size() > 2 * static_cast<size_t>(stats_.active_contacts) + 64) {
    for (auto it = w.history.begin(); it != w.history.end();)
      it = it->second.seen < s.step ? w.history.erase(it) : std::next(it);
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
    if (!w.wall_body[wa]) continue;
    const Plane &pa = w.plane[wa], &pb = w.plane[wb];
    const bool horizontal = axis == 0;
    const double* q0 = horizontal ? m.p_y0.data() : m.p_x0.data();  // across the planes
    const double* uq = horizontal ? s.uy.data() : s.ux.data();
    const double* a0 = horizontal ? m.p_x0.data() : m.p_y0.data();  // along them
    const double* ua = horizontal ? s.ux.data() : s.uy.data();
    const double sa = horizontal ? pa.ny : pa.nx, sb = horizontal ? pb.ny : pb.nx;
    const double at_a = (horizontal ? pa.y0 : pa.x0) - (pa.moves ? s.platen_displacement : 0.0);
    const double at_b = (horizontal ? pb.y0 : pb.x0) - (pb.moves ? s.platen_displacement : 0.0);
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
