// SPDX-License-Identifier: MIT
// Measures what Box2D 2.4.1's float32 state can and cannot resolve at bp2d's scales, the reason
// the authoritative state is double and Box2D is given the specimen's frame (docs/model.md "Box2D
// coupling"). Prints one line per measurement.
//   build/box2d_precision
#include <box2d/box2d.h>

#include <cmath>
#include <cstdio>
#include <initializer_list>

namespace {

constexpr double kUnitsPerMetre = 1000;  // bp2d's scaling for 5 mm particles: 5 units across
constexpr double kD = 0.005;             // particle diameter [m]

b2Body* disc(b2World& w, double x, double y, b2BodyType type) {
  b2BodyDef def;
  def.type = type;
  def.position.Set(float(x * kUnitsPerMetre), float(y * kUnitsPerMetre));
  b2Body* b = w.CreateBody(&def);
  b2CircleShape c;
  c.m_radius = float(0.5 * kD * kUnitsPerMetre);
  b->CreateFixture(&c, 1.0f);
  return b;
}

// Relative error of a beam strain taken from float positions, for a pair at `at` diameters.
void strain_error(double at, double strain) {
  const double x0 = at * kD, x1 = x0 + kD * (1 + strain);
  const float f0 = float(x0 * kUnitsPerMetre), f1 = float(x1 * kUnitsPerMetre);
  const double from_float = (double(f1) - double(f0)) / (kD * kUnitsPerMetre) - 1.0;
  std::printf("strain %.0e of a beam at %6.0f diameters from the origin: from float positions %.6e, error %.1e relative\n",
              strain, at, from_float, std::abs(from_float - strain) / strain);
}

// Does a body moving `per_step` diameters per step at `at` diameters move in Box2D's float state?
void creeping_body(double at, double per_step, b2BodyType type) {
  b2World w(b2Vec2(0, 0));
  b2Body* b = disc(w, at * kD, 0, type);
  const float dt = 1e-6f;
  const float v = float(per_step * kD * kUnitsPerMetre / 1e-6);
  b->SetLinearVelocity(b2Vec2(v, 0));
  const float start = b->GetPosition().x;
  const int steps = 1000;
  for (int k = 0; k < steps; ++k) w.Step(dt, 8, 3);
  const double moved = (double(b->GetPosition().x) - start) / (kD * kUnitsPerMetre);
  std::printf("%s body at %4.0f diameters, %.1e diameters per step: after %d steps moved %.3e diameters (expected %.3e)\n",
              type == b2_kinematicBody ? "kinematic" : "dynamic  ", at, per_step, steps, moved, per_step * steps);
}

// bp2d gives Box2D the specimen's own frame, so a particle sits at most the specimen's size from
// Box2D's origin. Two particles just touching in double, each drifted the quarter skin bp2d
// allows away from the other since Box2D last saw it, must still be found by Box2D's circles
// (enlarged by the skin): how often are they, `at` diameters from Box2D's origin?
void detection_at(double at) {
  const double skin = 0.05, r = 0.5 * kD, u = kUnitsPerMetre;
  b2CircleShape c;
  c.m_radius = float(r * (1 + skin) * u);
  const int pairs = 1000;
  int found = 0;
  for (int k = 0; k < pairs; ++k) {
    const double angle = 2 * 3.141592653589793 * k / pairs;
    const double x0 = at * kD + 0.37 * k * kD / pairs, y0 = at * kD * 0.5 + 0.61 * k * kD / pairs;
    const double gap = 2 * r + 2 * 0.25 * skin * r;  // touching, plus both drifts
    b2Transform a, b;
    a.Set(b2Vec2(float(x0 * u), float(y0 * u)), 0);
    b.Set(b2Vec2(float((x0 + gap * std::cos(angle)) * u), float((y0 + gap * std::sin(angle)) * u)), 0);
    b2Manifold mf;
    b2CollideCircles(&mf, &c, a, &c, b);
    found += mf.pointCount > 0;
  }
  std::printf("touching pair drifted the most bp2d allows, %.0e diameters from Box2D's origin: found %d of %d\n", at,
              found, pairs);
}

}  // namespace

int main() {
  for (double at : {0.0, 100.0, 1000.0}) strain_error(at, 1e-4);
  creeping_body(1, 1e-5, b2_dynamicBody);
  creeping_body(100, 1e-5, b2_dynamicBody);
  creeping_body(100, 2.3e-7, b2_kinematicBody);
  for (double at : {1e3, 1e5, 2e5, 5e5, 1e6, 1e7}) detection_at(at);
  std::printf("(1 diameter = %.0f Box2D units; loading at 0.05 m/s with dt = 1 us moves the platen 1e-5 diameters per step)\n",
              kD * kUnitsPerMetre);
  return 0;
}
