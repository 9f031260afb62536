// SPDX-License-Identifier: MIT
#include "engine/contact_b2.h"

#include <algorithm>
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

struct Plane {
  double x0, y0;   // a point of the plane at rest [m]
  double nx, ny;   // unit normal pointing to the particles' side
  bool moves;      // moves with the top platen
  double mu;
  double stiffness;  // fraction of the particle law's kn, kt
};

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

  void make_body(int p, const State& s) {
    if (body[p]) return;
    b2BodyDef def;
    def.type = b2_dynamicBody;
    def.position = to_b2(m.p_x0[p] + s.ux[p], m.p_y0[p] + s.uy[p]);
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
    synced_x[p] = s.ux[p];
    synced_y[p] = s.uy[p];
  }

  bool exposed(int p, const State& s) const {
    return s.intact_beams[p] < m.lattice_neighbours;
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
  stats_.bodies = w.world.GetBodyCount() - (setup.platens ? 2 : 0) - (setup.lateral_restraint ? 2 : 0);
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
      const double shift = pl.moves ? -s.platen_displacement : 0.0;  // the top platen moves down
      const double dist = (m.p_x0[j] - pl.x0) * pl.nx + (m.p_y0[j] - pl.y0 - shift) * pl.ny +
                          s.ux[j] * pl.nx + s.uy[j] * pl.ny;
      const double delta = m.p_radius[j] - dist;
      if (delta <= 0) continue;
      ++stats_.active_contacts;
      note_overlap(delta / m.p_radius[j], j, -1);
      const double tx = -pl.ny, ty = pl.nx;
      const double vpx = 0, vpy = pl.moves ? -s.platen_velocity : 0.0;
      const double rvx = s.vx[j] - s.omega[j] * m.p_radius[j] * tx - vpx;
      const double rvy = s.vy[j] - s.omega[j] * m.p_radius[j] * ty - vpy;
      auto& h = w.history[key];
      if (h.seen != s.step - 1 && h.seen != s.step) h.xi = 0;  // a new touch starts unstretched
      h.seen = s.step;
      ContactLaw law = w.setup.particle;
      law.mu = pl.mu;
      law.kn *= pl.stiffness;
      law.kt *= pl.stiffness;
      const ContactForce f = contact_force(law, delta, rvx * pl.nx + rvy * pl.ny, rvx * tx + rvy * ty,
                                           m.p_mass[j], dt, h.xi);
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
    if (h.seen != s.step - 1 && h.seen != s.step) h.xi = 0;
    h.seen = s.step;
    const double m_eff = m.p_mass[a] * m.p_mass[b] / (m.p_mass[a] + m.p_mass[b]);
    const ContactForce f = contact_force(w.setup.particle, delta, rvx * nx + rvy * ny, rvx * tx + rvy * ty,
                                         m_eff, dt, h.xi);
    const double fx = f.fn * nx + f.ft * tx, fy = f.fn * ny + f.ft * ty;
    s.fx[b] += fx;
    s.fy[b] += fy;
    s.fx[a] -= fx;
    s.fy[a] -= fy;
    s.tau[a] -= ra * f.ft;
    s.tau[b] -= rb * f.ft;
  }
  // drop the springs of pairs that no longer touch (map order does not touch any number)
  if (w.history.size() > 2 * static_cast<size_t>(stats_.active_contacts) + 64) {
    for (auto it = w.history.begin(); it != w.history.end();)
      it = it->second.seen < s.step ? w.history.erase(it) : std::next(it);
  }
}

}  // namespace bp2d
