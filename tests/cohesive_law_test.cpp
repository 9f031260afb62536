// SPDX-License-Identifier: MIT
// Tests for engine/step/cohesive_law.h and its use by the beam stage (engine/step/beams.cpp):
// failure.law "cohesive" against its closed forms (docs/model_cohesive.md). One beam pulled to
// full damage dissipates G_F A and peaks at ft A, at two beam lengths (crack band); sheared under
// several compressions it peaks at (c + mu sigma_c) A and dissipates G_II A; cycled it unloads
// along its secant, its damage never decreases and it still dissipates G_F A; compressed under
// its cap it stays undamaged, past it it is crushed. Then whole runs: a tension specimen with the
// law closes its energy budget within 1 % with the damage's own column, is resumed byte for byte,
// and the case keys are refused where they do not apply.
#include "engine/step/cohesive_law.h"

#include <signal.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>
#include <memory>
#include <filesystem>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/io/events.h"
#include "engine/io/outputs.h"
#include "engine/run/checkpoint.h"
#include "engine/setup/case.h"
#include "engine/step/beams.h"
#include "engine/step/failure.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/one_beam.h"
#include "tests/run_outputs.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

using test::concrete_beam;

using test::OneBeam;

// Pulls the beam along its axis through `targets` (elongations, in turn), in steps of at most
// `step` [m]; returns the work done on it (trapezoid) and records the peak force.
struct Pull {
  double work = 0, peak = 0, at = 0, last_force = 0;
  bool damage_decreased = false;
  void to(OneBeam& b, double target, double step) {
    const int n = std::max(1, static_cast<int>(std::ceil(std::abs(target - at) / step)));
    const double from = at;
    for (int k = 1; k <= n; ++k) {
      const double d = from + (target - from) * k / n;
      const double D0 = b.intact() ? b.D() : 1.0;
      double fx, fy;
      b.move(b.l + d, 0, fx, fy);
      const double N = -fx;  // tension pulls particle 1 back
      work += 0.5 * (N + last_force) * (d - at);
      last_force = N, at = d;
      peak = std::max(peak, N);
      if (b.intact() && b.D() < D0) damage_decreased = true;
      if (!b.intact()) return;
    }
  }
  // the tests' loading: through the peak in fine steps (to 3 delta_0 by delta_0 / 400), then on
  // to `target` by a 20000th of the softening's end
  void past_peak_to(OneBeam& b, double target, double d0, double end) {
    to(b, 3 * d0, d0 / 400);
    to(b, target, end / 20000);
  }
};

// The elongation where the softening ends: delta_0 + w_c', the law's kappa_f delta_0.
double full_damage_elongation(const Material& mat, double l) {
  const double d0 = mat.tensile_strength * l / mat.E;
  const double rho = 2 * mat.cohesive.fracture_energy / (mat.tensile_strength * d0);
  return d0 * (1 + (rho - 1) / (2 * softening_integral(mat.cohesive.softening)));
}

TEST(CohesiveLaw, SofteningCurvesStartAtOneEndAtZeroAndTheirIntegralIsHordijks) {
  for (Softening s : {Softening::hordijk, Softening::linear}) {
    EXPECT_DOUBLE_EQ(softening_curve(s, 0), 1.0);
    EXPECT_NEAR(softening_curve(s, 1), 0.0, 1e-15);
    double sum = 0, last = 1;
    const int n = 200000;
    for (int k = 1; k <= n; ++k) {
      const double h = softening_curve(s, double(k) / n);
      EXPECT_LE(h, last + 1e-15);  // decreasing
      sum += 0.5 * (h + last) / n;
      last = h;
    }
    EXPECT_NEAR(sum, softening_integral(s), 1e-9);
  }
  EXPECT_NEAR(1.0 / softening_integral(Softening::hordijk), 5.136, 0.01);  // Hordijk's w_c = 5.14 G_F / ft
}

// Mode I: pulled to full damage, the work done on the beam (all dissipated: it ends removed,
// unstressed) and the law's booked dissipation are G_F A within 1 %, the peak ft A; at 2.5 and
// 10 mm (the crack band keeps both), for Hordijk's curve and the linear one.
TEST(CohesiveLaw, PulledToFullDamageDissipatesGfTimesAreaAndPeaksAtFtTimesArea) {
  for (Softening shape : {Softening::hordijk, Softening::linear}) {
    for (double l : {0.0025, 0.01}) for (double beta : {0.0, 0.4}) {
      const Material mat = concrete_beam(shape, beta);
      OneBeam b(mat, l);
      const double d0 = mat.tensile_strength * l / mat.E, end = full_damage_elongation(mat, l);
      Pull p;
      p.past_peak_to(b, 1.5 * end, d0, end);
      ASSERT_FALSE(b.intact()) << "not removed at full damage";
      EXPECT_EQ(b.s.beam_status[0], BeamStatus::broken_tension);
      const double GA = mat.cohesive.fracture_energy * b.A();
      std::printf("  %s l = %.4g m, beta %.1f: peak %.5g of ft A, work %.5g of G_F A, booked %.5g, removed at %.4g of the end\n",
                  to_string(shape), l, beta, p.peak / (mat.tensile_strength * b.A()), p.work / GA, b.dissipated() / GA,
                  p.at / end);
      EXPECT_EQ(b.s.beam_dissipated_II[0], 0.0);  // pure mode I
      EXPECT_FALSE(removed_in_shear(b.dissipated(), b.s.beam_dissipated_II[0]));
      EXPECT_NEAR(p.peak / (mat.tensile_strength * b.A()), 1.0, 0.005);
      EXPECT_NEAR(p.work / GA, 1.0, 0.01);
      EXPECT_NEAR(b.dissipated() / GA, 1.0, 0.01);
      EXPECT_NEAR(p.at / end, 1.0, 1e-3);
      EXPECT_FALSE(p.damage_decreased);
    }
  }
}

// Mode II: compressed to sigma_c, then sheared with the chord's length held (the compression
// stays) and both rotations zero: the peak shear force is (c + mu sigma_c) A, the energy to full
// damage G_II A (the axial compression, undamaged, does no work on that path).
TEST(CohesiveLaw, ShearedUnderCompressionPeaksAtMohrCoulombAndDissipatesGiiTimesArea) {
  for (double sigma_c : {0.0, 2e6, 8e6, 20e6}) for (double beta : {0.0, 0.4}) {
    const Material mat = concrete_beam(Softening::hordijk, beta);
    const double l = 0.005;
    OneBeam b(mat, l);
    const double chord = l * (1 - sigma_c / mat.E);  // N = -sigma_c A
    double fx, fy;
    b.move(chord, 0, fx, fy);
    EXPECT_NEAR(-fx / b.A(), -sigma_c, 1e-6 * mat.E * 1e-6);
    EXPECT_EQ(b.D(), 0.0);
    const double tau_s = mat.cohesive.cohesion + mat.cohesive.friction * sigma_c;
    // slip at the envelope: Q = 12 s / ((1 + beta) L^2) * slip, about; then the whole softening
    const double slip0 = tau_s * b.A() / (12 * b.m.beam_s(0) / ((1 + b.m.beam_beta(0)) * l * l));
    const double rho = 2 * mat.cohesive.fracture_energy_shear / (tau_s * slip0);
    const double end = slip0 * (1 + (rho - 1) / (2 * softening_integral(Softening::hordijk)));
    double work = 0, peak = 0, last_q = 0, last_y = 0, D_last = 0;
    bool decreased = false;
    const int n = 60000;
    for (int k = 1; k <= n && b.intact(); ++k) {
      // fine steps over the peak, then to 1.5 x the end
      const double y = k <= 4000 ? 3 * slip0 * k / 4000 : 3 * slip0 + (1.5 * end - 3 * slip0) * (k - 4000) / (n - 4000);
      const double x = std::sqrt(chord * chord - y * y);
      b.move(x, y, fx, fy);
      const double ex = x / chord, ey = y / chord;
      const double Q = std::abs(fx * ey - fy * ex);  // the force across the chord
      // the path is a circle about particle 0: along it only the shear force works
      const double arc = chord * (std::asin(y / chord) - std::asin(last_y / chord));
      work += 0.5 * (Q + last_q) * arc;
      last_q = Q, last_y = y;
      peak = std::max(peak, Q);
      if (b.intact()) {
        decreased |= b.D() < D_last;
        D_last = b.D();
      }
    }
    ASSERT_FALSE(b.intact());
    const double GA = mat.cohesive.fracture_energy_shear * b.A();
    std::printf("  sigma_c %5.1f MPa, beta %.1f: peak %.5g of (c + mu sigma_c) A, work %.5g of G_II A, booked %.5g\n",
                sigma_c * 1e-6, beta, peak / (tau_s * b.A()), work / GA, b.dissipated() / GA);
    EXPECT_NEAR(b.s.beam_dissipated_II[0] / b.dissipated(), 1.0, 1e-9);  // pure mode II: removed in shear
    EXPECT_TRUE(removed_in_shear(b.dissipated(), b.s.beam_dissipated_II[0]));
    EXPECT_NEAR(peak / (tau_s * b.A()), 1.0, 0.005);
    EXPECT_NEAR(work / GA, 1.0, 0.01);
    EXPECT_NEAR(b.dissipated() / GA, 1.0, 0.01);
    EXPECT_FALSE(decreased);
  }
}

// Cycled in tension past the peak: each unloading is secant (N / elongation = (1 - D) EA/l down
// to zero, D fixed), the damage never decreases, the reloading is elastic up to the envelope,
// and to full damage the beam still dissipates G_F A.
TEST(CohesiveLaw, CycledUnloadsAlongItsSecantAndStillDissipatesGfTimesArea) {
  const Material mat = concrete_beam();
  const double l = 0.005;
  OneBeam b(mat, l);
  const double d0 = mat.tensile_strength * l / mat.E, end = full_damage_elongation(mat, l);
  Pull p;
  double fx, fy;
  for (double f : {0.02, 0.08, 0.2, 0.4}) {
    p.past_peak_to(b, f * end, d0, end);
    ASSERT_TRUE(b.intact());
    const double D = b.D();
    EXPECT_GT(D, 0.0);
    for (double back : {0.7, 0.3, 0.0}) {  // unload: on the secant, D fixed
      const double d = back * f * end;
      b.move(l + d, 0, fx, fy);
      EXPECT_EQ(b.D(), D);
      if (d > 0) {
        EXPECT_NEAR(-fx / d, (1 - D) * b.m.beam_alpha(0), 1e-9 * b.m.beam_alpha(0));
      }
    }
    // the work of the excursion's unloading leg, then back to where it left
    p.work += 0.5 * p.last_force * (0 - p.at);
    p.at = 0, p.last_force = 0;
    b.move(l - 0.5 * d0, 0, fx, fy);  // a little compression: the closed crack carries it whole
    EXPECT_NEAR(fx, 0.5 * d0 * b.m.beam_alpha(0), 1e-9 * d0 * b.m.beam_alpha(0));
    EXPECT_EQ(b.D(), D);
  }
  p.to(b, 1.5 * end, end / 20000);
  ASSERT_FALSE(b.intact());
  const double GA = mat.cohesive.fracture_energy * b.A();
  std::printf("  cycled: work %.5g of G_F A, booked %.5g\n", p.work / GA, b.dissipated() / GA);
  EXPECT_NEAR(p.work / GA, 1.0, 0.01);
  EXPECT_NEAR(b.dissipated() / GA, 1.0, 0.01);
  EXPECT_FALSE(p.damage_decreased);
}

// With a plastic part beta: cycled in tension past the peak, each unloading is straight with the
// stiffness (1 - D) EA/l, 1 - D = (1 - D0) / (1 - beta D0), down to zero force at the permanent
// elongation beta D0 delta (D0 = 1 - h(x) / kappa the secant damage at the excursion's largest
// elongation delta, kappa = delta / delta_0): beta of the inelastic elongation delta - N / (EA/l).
// Below it the closed crack carries compression whole; reloaded, the beam meets its envelope where
// it left it; to full damage it still dissipates G_F A.
TEST(CohesiveLaw, PlasticPartKeepsBetaOfTheInelasticElongationAndStillDissipatesGfTimesArea) {
  for (double beta : {0.2, 0.5}) {
    const Material mat = concrete_beam(Softening::hordijk, beta);
    const double l = 0.005;
    OneBeam b(mat, l);
    const double alpha = b.m.beam_alpha(0), d0 = mat.tensile_strength * l / mat.E, end = full_damage_elongation(mat, l);
    const double rho = 2 * mat.cohesive.fracture_energy / (mat.tensile_strength * d0), I = softening_integral(Softening::hordijk);
    Pull p;
    double fx, fy;
    for (double f : {0.02, 0.08, 0.2, 0.4}) {
      p.past_peak_to(b, f * end, d0, end);
      ASSERT_TRUE(b.intact());
      const double delta = p.at, N_top = p.last_force, kappa = delta / d0;
      const double D0 = 1 - softening_curve(Softening::hordijk, (kappa - 1) * 2 * I / (rho - 1)) / kappa;
      const double permanent = beta * D0 * delta;
      EXPECT_NEAR(permanent, beta * (delta - N_top / alpha), 1e-6 * delta);  // beta of the inelastic part
      const double D = b.D();
      EXPECT_NEAR(1 - D, (1 - D0) / (1 - beta * D0), 1e-9);
      // unloading: straight, at (1 - D) EA/l, to zero force at the permanent elongation
      for (double back : {0.7, 0.3}) {
        const double d = permanent + back * (delta - permanent);
        b.move(l + d, 0, fx, fy);
        EXPECT_EQ(b.D(), D);
        EXPECT_NEAR(-fx, (1 - D) * alpha * (d - permanent), 1e-6 * N_top);
      }
      p.to(b, permanent, delta / 2000);
      std::printf("  beta %.1f: unloaded from %.4g delta_0 to zero force at %.5g delta_0 (closed form %.5g), D0 %.4f, D %.4f\n",
                  beta, kappa, p.at / d0, permanent / d0, D0, D);
      EXPECT_NEAR(p.last_force, 0.0, 1e-6 * N_top);
      EXPECT_NEAR(b.s.beam_plastic_N[0] / alpha, permanent, 1e-6 * delta);
      p.to(b, 0, delta / 2000);  // past it, closed: compression, undamaged
      EXPECT_NEAR(p.last_force, -alpha * permanent, 1e-6 * N_top);
      EXPECT_EQ(b.D(), D);
      p.to(b, delta, delta / 2000);  // reloaded: elastic up to the envelope, where it left it
      EXPECT_NEAR(p.last_force, N_top, 1e-6 * N_top);
      EXPECT_EQ(b.D(), D);
    }
    p.to(b, 1.5 * end, end / 20000);
    ASSERT_FALSE(b.intact());
    const double GA = mat.cohesive.fracture_energy * b.A();
    std::printf("  beta %.1f cycled: work %.5g of G_F A, booked %.5g\n", beta, p.work / GA, b.dissipated() / GA);
    EXPECT_NEAR(p.work / GA, 1.0, 0.01);
    EXPECT_NEAR(b.dissipated() / GA, 1.0, 0.01);
    EXPECT_FALSE(p.damage_decreased);
  }
}

// Pure compression under the cap leaves the beam undamaged; past it the beam is crushed
// (removed as a compressive break), as Eq. 7's compression.
TEST(CohesiveLaw, CompressionUnderTheCapIsUndamagedPastItCrushes) {
  const Material mat = concrete_beam();
  const double l = 0.005;
  OneBeam b(mat, l);
  double fx, fy;
  for (double f : {0.2, 0.5, 0.9, 0.99, 0.5}) {
    b.move(l * (1 - f * mat.compressive_strength / mat.E), 0, fx, fy);
    EXPECT_TRUE(b.intact());
    EXPECT_EQ(b.D(), 0.0);
    EXPECT_NEAR(fx / b.A(), f * mat.compressive_strength, 1e-6 * mat.compressive_strength);
  }
  b.move(l * (1 - 1.01 * mat.compressive_strength / mat.E), 0, fx, fy);
  EXPECT_FALSE(b.intact());
  EXPECT_EQ(b.s.beam_status[0], BeamStatus::broken_compression);
  EXPECT_EQ(b.dissipated(), 0.0);
}

// The kernel's mixed mode: at a fixed direction between tension and shear the energy to full
// damage is the mode weight's mix of G_F and G_II (cohesive_update alone, a linear path).
TEST(CohesiveLaw, MixedModeDissipatesTheWeightedEnergy) {
  CohesiveRecord r{3e6, 6e6, 0.6, 60e6, 100, 400, Softening::hordijk, softening_integral(Softening::hordijk)};
  const double A = 1e-4, W = A * 0.003 / 6, alpha = 6e8, ks = 2e8;
  for (double share : {0.25, 0.5, 0.75}) {  // the mode I weight a^2 / r^2 on this path
    // N = alpha u cos, Q = ks u sin with a / b fixed
    const double a_per = std::sqrt(share), b_per = std::sqrt(1 - share);
    const double N1 = a_per * r.ft * A, Q1 = b_per * r.c * A;  // at the envelope (r = 1) for u = 1
    double D = 0, kappa = 0, dissipated = 0, work = 0, last = 0;
    const double e1 = 0.5 * N1 * N1 / alpha + 0.5 * Q1 * Q1 / ks;  // the energy at the envelope
    for (int k = 1; k <= 400000 && D < 1; ++k) {
      const double u = k * 0.001;
      const EffectiveForces f{N1 * u, Q1 * u, 0, 0, 0.5 * N1 * N1 * u * u / alpha, 0.5 * Q1 * Q1 * u * u / ks};
      // the axial part is damageable in tension: energy_bending carries the shear's here
      const CohesiveStep st = cohesive_update(r, A, W, f, D, kappa);
      ASSERT_FALSE(st.crushed);
      D = st.D, kappa = st.kappa, dissipated += st.dissipated;
      const double force_norm = (1 - D) * u * 2 * e1;  // the generalised force along the path
      work += 0.5 * (force_norm + last) * 0.001;
      last = force_norm;
    }
    const double G = share * r.GF + (1 - share) * r.GII;
    EXPECT_EQ(D, 1.0);
    EXPECT_NEAR(dissipated / (G * A), 1.0, 0.01) << share;
    EXPECT_NEAR(work / (G * A), 1.0, 0.01) << share;
  }
}

// ---- whole runs ----

// A tension specimen of the law (12 x 12 particles): pulled well past its peak, the energy
// budget closes within 1 % with the damage's dissipation in its own energy.csv column.
const char* kTension = R"({"name": "coh_tension", "seed": 3,
  "specimen": {"width": 0.03, "height": 0.03, "particle_diameter": 0.0025},
  "materials": {"matrix": {"E": 30e9, "G": 12.5e9, "tensile_strength": 4e6, "compressive_strength": 80e6,
                           "cohesion": 8e6, "friction_coefficient": 0.6, "fracture_energy": 60,
                           "fracture_energy_shear": 600, "strength_scatter": 0.2}},
  "loading": {"test": "tension", "velocity": 0.05, "ramp_time": 1e-4, "max_displacement": 1.2e-4},
  "failure": {"law": "cohesive"},
  "output": {"curve_every": 20, "snapshots": 4}})";

TEST(CohesiveRun, TensionRunClosesItsEnergyBudgetWithTheDamageColumn) {
  test::TempDir dir("cohesive_run");
  test::write_file(dir.str("c.json"), kTension);
  const test::CliRun r = test::cli({dir.str("c.json"), "--out", dir.str("out"), "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(test::read_file(dir.str("out/summary.json")));
  const nlohmann::json& e = s["energy_J"];
  const double work = e["work"].get<double>(), damage = e["damage"].get<double>();
  std::printf("  work %.4g J, damage %.4g J (%.1f %%), released %.4g J, residual %+.4f %% of the work, %d beams broken\n",
              work, damage, 100 * damage / work, e["released"].get<double>(), 100 * s["energy_residual"].get<double>(),
              s["broken_beams"].get<int>());
  EXPECT_LT(std::abs(s["energy_residual"].get<double>()), 0.01);
  EXPECT_GT(damage, 0.2 * work);  // the cracks' energy is most of what the pull spent
  EXPECT_GT(s["broken_beams"].get<int>(), 5);
  const std::string csv = test::read_file(dir.str("out/energy.csv"));
  EXPECT_EQ(csv.rfind("step,time_s,work_J,beam_elastic_J,contact_elastic_J,kinetic_J,damping_J,friction_J,dashpot_J,"
                      "released_J,released_into_contacts_J,damage_J,residual_J\n", 0), 0u);
  // the effective case runs again as it is, the same
  const nlohmann::json echoed = nlohmann::json::parse(test::read_file(dir.str("out/case.json")));
  EXPECT_EQ(echoed["failure"]["law"], "cohesive");
  EXPECT_FALSE(echoed["materials"]["matrix"].contains("eta"));
  EXPECT_NO_THROW(parse_case(echoed));
}

// The damage is part of the state a checkpoint carries: stopped mid-softening and resumed, the
// run writes every output as the run never stopped (the ParaView files' damage array too).
TEST(CohesiveRun, ResumedMidSofteningWritesTheSameBytes) {
  for (double beta : {0.0, 0.3}) {
  SCOPED_TRACE(beta);
  test::TempDir dir("cohesive_resume");
  nlohmann::json j = nlohmann::json::parse(kTension);
  if (beta > 0) j["materials"]["matrix"]["plastic_fraction"] = beta;  // and the permanent deformations
  j["output"]["checkpoint_every_steps"] = 150;
  j["output"]["vtk"] = true;  // with the damage array, which the resumed run must write the same too
  test::write_file(dir.str("c.json"), j.dump());
  ASSERT_EQ(test::wait_exit(test::spawn_bp2d({dir.str("c.json"), "--out", dir.str("ref"), "--quiet"})), 0);
  // past the peak load, where the beams soften
  int64_t peak_step = 0, last_step = 0;
  {
    std::istringstream in(test::read_file(dir.str("ref/curve.csv")));
    std::string line;
    std::getline(in, line);
    double peak = -1;
    while (std::getline(in, line)) {
      std::istringstream row(line);
      std::string field[4];
      for (std::string& f : field) std::getline(row, f, ',');
      last_step = std::stoll(field[0]);
      if (std::stod(field[3]) > peak) peak = std::stod(field[3]), peak_step = last_step;
    }
  }
  const int64_t kill_step = peak_step + (last_step - peak_step) / 5;
  ASSERT_GT(kill_step, peak_step + 150);
  const std::string softening = std::to_string(SIGKILL) + "@" + std::to_string(kill_step);
  ASSERT_EQ(test::wait_exit(test::spawn_bp2d({dir.str("c.json"), "--out", dir.str("cut"), "--quiet", "--test-signal",
                                              softening})),
            128 + SIGKILL);
  ASSERT_EQ(test::wait_exit(test::spawn_bp2d({"--resume", dir.str("cut"), "--quiet"})), 0);
  test::expect_same_files(dir.str("ref"), dir.str("cut"), "resumed");
  EXPECT_NE(test::read_file(dir.str("ref/vtk/state_0003.vtp")).find("Name=\"damage\""), std::string::npos);
  }
}

// Two threads give one thread's bits: the tension specimen stepped side by side on 1 and 2 threads
// through its peak into the softening, every force, damage, history and dissipation equal.
TEST(CohesiveRun, TwoThreadsGiveOneThreadsBits) {
  std::vector<std::unique_ptr<Simulation>> sims;
  for (int threads : {1, 2}) {
    CaseSpec c = test::spec_from(kTension);
    c.solver.threads = threads;
    sims.push_back(std::make_unique<Simulation>(build_specimen(c), c));
  }
  auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
  };
  int damaged = 0;
  for (int k = 0; k < 1200; ++k) {
    for (auto& sim : sims) sim->step();
    const State &a = sims[0]->state(), &b = sims[1]->state();
    ASSERT_TRUE(same(a.fx, b.fx) && same(a.fy, b.fy) && same(a.tau, b.tau) && same(a.ux, b.ux)) << k;
    ASSERT_TRUE(same(a.beam_damage, b.beam_damage) && same(a.beam_kappa, b.beam_kappa) &&
                same(a.beam_dissipated, b.beam_dissipated) && a.beam_status == b.beam_status)
        << k;
  }
  for (double D : sims[0]->state().beam_damage) damaged += D > 0;
  EXPECT_GT(damaged, 20);  // past the peak: the process zone softening
  const EnergyRow ea = sims[0]->energy(), eb = sims[1]->energy();
  EXPECT_TRUE(std::memcmp(&ea.damage, &eb.damage, sizeof(double)) == 0);
}

// The shipped concrete cube (cases/concrete/compression.json) through its peak: cracks.csv and
// events.csv name the removals mostly by mode II `shear` (and only the three kinds), each shear
// row's beam more than half mode II; curve.csv's damage columns count damaged and softened
// beams, and its two damage energies add up to energy.csv's damage_J.
TEST(CohesiveRun, ShearRemovalsAreLabelledAndTheCurveCountsTheDamage) {
  test::TempDir dir("cohesive_shear");
  const test::CliRun r = test::cli({std::string(BP2D_SOURCE_DIR) + "/cases/concrete/compression.json", "--out",
                                    dir.str("out"), "--quiet", "--set", "output.frames=0", "--set", "output.snapshots=2"});
  ASSERT_EQ(r.code, 0) << r.err;
  auto rows = [&](const char* name) {
    std::vector<std::vector<std::string>> out;
    std::istringstream in(test::read_file(dir.str(std::string("out/") + name)));
    std::string line;
    while (std::getline(in, line)) {
      std::vector<std::string> f;
      std::istringstream row(line);
      std::string cell;
      while (std::getline(row, cell, ',')) f.push_back(cell);
      out.push_back(f);
    }
    return out;
  };
  const auto cracks = rows("cracks.csv"), events = rows("events.csv"), curve = rows("curve.csv"), energy = rows("energy.csv");
  ASSERT_EQ(cracks[0][9], "mode");
  std::map<std::string, int> kinds, event_kinds;
  for (size_t k = 1; k < cracks.size(); ++k) ++kinds[cracks[k][9]];
  for (size_t k = 1; k < events.size(); ++k) ++event_kinds[events[k][9]];
  std::printf("  cracks: %d tension, %d shear, %d compression; events: %d, %d, %d\n", kinds["tension"], kinds["shear"],
              kinds["compression"], event_kinds["tension"], event_kinds["shear"], event_kinds["compression"]);
  EXPECT_GT(kinds["shear"], 0);
  EXPECT_GT(kinds["tension"], 0);
  EXPECT_EQ(kinds.size(), 3u);
  EXPECT_GT(event_kinds["shear"], 0);
  for (const auto& [kind, n] : event_kinds) EXPECT_TRUE(kind == "tension" || kind == "shear" || kind == "compression") << kind;
  const std::vector<std::string> head(curve[0].end() - 5, curve[0].end());
  EXPECT_EQ(head, (std::vector<std::string>{"beams_damaged", "beams_softened", "damage_I_J", "damage_II_J",
                                            "beams_damaged_shear"}));
  const auto& last = curve.back();
  const size_t n = last.size() - 1;  // the damage energies' columns end at n - 1
  EXPECT_GT(std::stoi(last[n - 4]), 0);
  EXPECT_GE(std::stoi(last[n - 4]), std::stoi(last[n - 3]));
  EXPECT_GT(std::stod(last[n - 1]), 0.0);  // some mode II dissipation
  EXPECT_GT(std::stoi(last[n]), 0);        // and beams damaged mostly by it
  EXPECT_LE(std::stoi(last[n]), std::stoi(last[n - 4]));
  // the last energy row is the last regular curve row's: mode I + mode II = damage_J
  ASSERT_EQ(energy[0][11], "damage_J");
  const auto& e = energy.back();
  for (auto it = curve.rbegin(); it != curve.rend(); ++it)
    if ((*it)[0] == e[0]) {
      EXPECT_NEAR(std::stod((*it)[n - 2]) + std::stod((*it)[n - 1]), std::stod(e[11]), 1e-9 * std::stod(e[11]));
      break;
    }
}

// curve.csv's counts from the state: an intact beam with D > 0 is damaged, with D >= 0.5 softened,
// and damaged in shear where more than half its dissipation is mode II; a removed beam is in none
// of them, but its energy is in the two sums.
TEST(CohesiveCurve, TheDamageCountsFollowTheBeamsStates) {
  State s;
  s.beam_status = {BeamStatus::intact, BeamStatus::intact, BeamStatus::intact, BeamStatus::intact,
                   BeamStatus::broken_tension};
  s.beam_damage = {0.0, 0.2, 0.7, 0.4, 1.0};
  s.beam_dissipated = {0.0, 1.0, 4.0, 2.0, 8.0};
  s.beam_dissipated_II = {0.0, 0.6, 1.0, 1.0, 8.0};  // beam 1 mostly mode II, beam 3 exactly half: not
  CurveRow row;
  with_damage(s, row);
  EXPECT_TRUE(row.damage);
  EXPECT_EQ(row.beams_damaged, 3);
  EXPECT_EQ(row.beams_softened, 1);
  EXPECT_EQ(row.beams_damaged_shear, 1);
  EXPECT_DOUBLE_EQ(row.damage_I_J, 0.4 + 3.0 + 1.0);
  EXPECT_DOUBLE_EQ(row.damage_II_J, 0.6 + 1.0 + 1.0 + 8.0);
}

// events.csv's kind: the most of its breaks, a tie to tension then compression; an open event's
// shear breaks survive a checkpoint, and an event without any is saved in the format it always had.
TEST(CohesiveEvents, ShearBreaksDecideTheKindAndSurviveACheckpoint) {
  AeEvent e;
  e.breaks = 3, e.tension_breaks = 1, e.shear_breaks = 1;
  EXPECT_STREQ(e.mode(), "tension");  // a three-way tie
  e.shear_breaks = 2, e.tension_breaks = 1;
  EXPECT_STREQ(e.mode(), "shear");
  e.shear_breaks = 0, e.tension_breaks = 1;
  EXPECT_STREQ(e.mode(), "compression");
  for (bool shear : {false, true}) {
    EventClusterer a(0.005);
    a.add({Break{10, 0.01, 0.01, 1e-6, true, 0, 0, 0, shear}, Break{11, 0.011, 0.01, 1e-6, true}}, 1e-5);
    ByteWriter w;
    a.save(w);
    // next id, count, 3 ids, 7 doubles, breaks, tension breaks, two empty vectors: 120 bytes; with
    // shear breaks their count, 4 more
    EXPECT_EQ(w.bytes().size(), shear ? 124u : 120u);
    EventClusterer b(0.005);
    ByteReader r(w.bytes().data(), w.bytes().size(), "test");
    b.restore(r);
    const std::vector<AeEvent> closed = b.close_all();
    ASSERT_EQ(closed.size(), 1u);
    EXPECT_EQ(closed[0].breaks, 2);
    EXPECT_EQ(closed[0].shear_breaks, shear ? 1 : 0);
    EXPECT_EQ(closed[0].tension_breaks, shear ? 1 : 2);
  }
}

// bp2d calibrate on a case of the law: its strength knob moves the law's strengths (Eq. 7's eta
// and xi are refused with it), and the calibrated case it writes runs as it is.
TEST(CohesiveRun, CalibrateRunsWithTheLaw) {
  test::TempDir dir("cohesive_calibrate");
  test::write_file(dir.str("c.json"), R"({"name": "cal", "specimen": {"width": 0.02, "height": 0.02},
      "failure": {"law": "cohesive"}, "loading": {"max_displacement": 6e-4}, "solver": {"dt": 1e-6}})");
  const test::CliRun r = test::cli({"calibrate", dir.str("c.json"), "--target-strength", "30e6", "--max-runs", "3",
                                    "--out", dir.str("cal")});
  ASSERT_TRUE(r.code == 0 || r.code == 1) << r.err;  // matched, or the closest point within 3 runs
  const nlohmann::json j = nlohmann::json::parse(test::read_file(dir.str("cal/calibrated.json")));
  EXPECT_FALSE(j["materials"]["matrix"].contains("eta"));
  EXPECT_NE(j["materials"]["matrix"]["tensile_strength"].get<double>(), 31e6);  // the knob moved it
  const CaseSpec c = parse_case(j);
  EXPECT_TRUE(c.failure.cohesive());
  EXPECT_DOUBLE_EQ(c.materials[0].cohesive.cohesion / c.materials[0].tensile_strength, 2.0);  // scaled together
}

// The law's keys where they apply, and only there: one line naming the key.
TEST(CohesiveCase, KeysAreRefusedWhereTheyDoNotApply) {
  auto error = [](const std::string& text) {
    try {
      test::spec_from(text);
    } catch (const CaseError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error(R"({"materials": {"matrix": {"fracture_energy": 100}}})").find("materials.matrix.fracture_energy"),
            std::string::npos);
  EXPECT_NE(error(R"({"failure": {"law": "cohesive"}, "materials": {"bond": {"eta": 2}}})").find("materials.bond.eta"),
            std::string::npos);
  EXPECT_NE(error(R"({"failure": {"law": "cohesive", "criterion": "fibre"}})").find("failure.criterion"), std::string::npos);
  EXPECT_NE(error(R"({"failure": {"law": "plastic"}})").find("failure.law"), std::string::npos);
  EXPECT_NE(error(R"({"failure": {"law": "cohesive"}, "materials": {"matrix": {"fracture_energy": 0.01}}})")
                .find("materials.matrix.fracture_energy"),
            std::string::npos);
  EXPECT_NE(error(R"({"failure": {"law": "cohesive"}, "materials": {"matrix": {"softening": "cubic"}}})")
                .find("materials.matrix.softening"),
            std::string::npos);
  // per material: the phases differ, and a record is told apart by its law's values
  const CaseSpec c = test::spec_from(R"({"failure": {"law": "cohesive"},
      "materials": {"matrix": {"cohesion": 5e6}, "bond": {"cohesion": 2e6, "fracture_energy": 120}}})");
  EXPECT_TRUE(c.failure.cohesive());
  EXPECT_EQ(c.materials[0].cohesive.cohesion, 5e6);
  EXPECT_EQ(c.materials[2].cohesive.cohesion, 2e6);
  EXPECT_EQ(c.materials[2].cohesive.fracture_energy, 120);
  EXPECT_TRUE(c.materials[1].cohesive.enabled);
  Model m;
  m.add_particle(0, 0, 0.0025, 7845, ParticleType::matrix);
  m.add_particle(0.005, 0, 0.0025, 7845, ParticleType::matrix);
  m.add_beam(0, 1, BeamType::matrix, c.materials[0]);
  m.add_beam(0, 1, BeamType::bond, c.materials[2]);
  EXPECT_NE(m.b_strength[0], m.b_strength[1]);
  EXPECT_EQ(m.beam_cohesive(1).fracture_energy, 120);
}

}  // namespace
}  // namespace bp2d
