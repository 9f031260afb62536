// SPDX-License-Identifier: MIT
// Tests for engine/step/failure.h and the beam stage's Eq. 7 check, and for the Box2D contact filter:
// a broken pair collides, an intact pair does not.
#include "engine/step/failure.h"

#include <gtest/gtest.h>

#include "engine/step/beams.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "engine/core/thread_team.h"
#include "engine/core/rng.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

TEST(Failure, Eq7OnHandComputedCases) {
  const double A = 1e-4, W = 1e-6;
  // N = 1000 N -> 10 MPa; |M| max = 2 N m -> 2 MPa; eta = xi = 1
  FailureCheck c = failure_check(FailureCriterion::fibre, 1000, 0.5, -2.0, A, W, 1, 1, 12e6, 100e6);
  EXPECT_NEAR(c.sigma, 12e6, 1e-6);
  EXPECT_NEAR(c.ratio, 1.0, 1e-12);
  EXPECT_EQ(c.mode, BeamStatus::broken_tension);
  // scaling factors: eta = 2, xi = 0.5 -> 20 + 1 = 21 MPa
  c = failure_check(FailureCriterion::fibre, 1000, 0.5, -2.0, A, W, 2, 0.5, 42e6, 100e6);
  EXPECT_NEAR(c.sigma, 21e6, 1e-6);
  EXPECT_NEAR(c.ratio, 0.5, 1e-12);
  // compression: N = -5000 N -> 50 MPa on the compressive fibre, plus 2 MPa bending
  c = failure_check(FailureCriterion::fibre, -5000, 2.0, 0, A, W, 1, 1, 31e6, 52e6);
  EXPECT_NEAR(c.sigma, 52e6, 1e-6);
  EXPECT_NEAR(c.ratio, 1.0, 1e-12);
  EXPECT_EQ(c.mode, BeamStatus::broken_compression);
  // fibre: a compressed beam bent hard fails on its tensile fibre: -10 + 30 = 20 MPa >= 15
  c = failure_check(FailureCriterion::fibre, -1000, 30.0, 0, A, W, 1, 1, 15e6, 250e6);
  EXPECT_EQ(c.mode, BeamStatus::broken_tension);
  EXPECT_NEAR(c.sigma, 20e6, 1e-6);
  // axial_sign: the same beam is judged in compression: (10 + 30) / 250 MPa
  c = failure_check(FailureCriterion::axial_sign, -1000, 30.0, 0, A, W, 1, 1, 15e6, 250e6);
  EXPECT_EQ(c.mode, BeamStatus::broken_compression);
  EXPECT_NEAR(c.sigma, 40e6, 1e-6);
  EXPECT_NEAR(c.ratio, 0.16, 1e-12);
  // with no bending the two criteria agree
  for (double N : {3000.0, -3000.0}) {
    const FailureCheck a = failure_check(FailureCriterion::fibre, N, 0, 0, A, W, 1, 1, 31e6, 250e6);
    const FailureCheck b = failure_check(FailureCriterion::axial_sign, N, 0, 0, A, W, 1, 1, 31e6, 250e6);
    EXPECT_EQ(a.mode, b.mode);
    EXPECT_DOUBLE_EQ(a.ratio, b.ratio);
  }
}

TEST(Failure, BeamBreaksAtItsStrengthAndIsRemovedInThatStep) {
  Material mat;
  mat.tensile_strength = 31e6;
  mat.eta = 1;  // N/A itself against the strength
  Model m = test::chain(2, 0.005, 0.3, mat);
  State s;
  s.reset(m);
  FailureSpec failure;
  // stretch so that N/A sits just below, then just above, the tensile strength
  const double N_break = mat.tensile_strength * m.beam_area(0);
  std::vector<BreakEvent> broken;
  for (double f : {0.999, 1.001}) {
    const double stretch = f * N_break / m.beam_alpha(0);
    s.ux[1] = stretch * std::cos(0.3);
    s.uy[1] = stretch * std::sin(0.3);
    s.fx.assign(2, 0);
    s.fy.assign(2, 0);
    s.tau.assign(2, 0);
    accumulate_beam_forces(m, s, failure, broken);
    if (f < 1) {
      EXPECT_TRUE(broken.empty());
      EXPECT_NEAR(s.fx[0], N_break * f * std::cos(0.3), 1e-6 * N_break);
    } else {
      ASSERT_EQ(broken.size(), 1u);
      EXPECT_EQ(broken[0].mode, BeamStatus::broken_tension);
      EXPECT_NEAR(broken[0].sigma, 1.001 * mat.tensile_strength, 1e-6 * mat.tensile_strength);
      EXPECT_EQ(s.fx[0], 0.0);  // removed in the step it fails: no force
    }
  }
  process_broken(m, s, broken);
  EXPECT_EQ(s.beam_status[0], BeamStatus::broken_tension);
  EXPECT_EQ(s.intact_beams[0], 0);
  EXPECT_EQ(s.broken_beams, 1);
}

// The beam stage runs beams side by side in vector lanes with the chord rotation's series
// (engine/step/beams.cpp BeamRun): every force, torque and break must be the bits of the one-beam
// kernel, beam_forces with libm's atan2 and beam_breaks, applied beam by beam. Deformed and
// partly broken specimens of the shipped cases (three materials with scattered strengths on a
// hexagonal lattice; a random packing, whose sections go by the radii; the cube, one material
// with scatter, and without), both Eq. 7 criteria, failure off, some particles turned past pi
// (the wrap) and some chords turned past the series' range (libm); the cube also weak in
// compression, so that the lanes' screen of each fibre is tested against beam_breaks in both; the
// cube and the random packing also with a section per beam (Model::unshare_sections).
TEST(Failure, BeamStageInLanesIsTheOneBeamKernelBitForBit) {
  for (const std::string name :
       {"concrete_meso", "cube_random", "cube", "cube without scatter", "cube weak in compression",
        "cube a section per beam", "cube_random a section per beam"}) {
    nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/" + name.substr(0, name.find(' ')) + ".json");
    if (name == "cube without scatter") j["materials"]["matrix"].erase("strength_scatter");
    if (name == "cube weak in compression") j["materials"]["matrix"]["compressive_strength"] = 40e6;
    const CaseSpec spec = parse_case(j);
    Model m = build_specimen(spec);
    if (name.ends_with("a section per beam")) m.unshare_sections();  // what too many distinct sections give
    State s;
    s.reset(m);
    Rng rng(12345);
    auto uniform = [&rng] { return rng.uniform(-1.0, 1.0); };
    const double d = m.diameter();
    for (int p = 0; p < m.np(); ++p) {
      // strains of 1e-6 to 1e-3, rotations to match; every 97th particle turned 7 rad, every
      // 89th moved a tenth of a diameter (its chords turn past 2^-8)
      const double scale = d * std::pow(10.0, -6 + 3 * (0.5 + 0.5 * uniform()));
      s.ux[p] = scale * uniform(), s.uy[p] = scale * uniform(), s.theta[p] = scale / d * uniform();
      if (p % 97 == 0) s.theta[p] += 7.0;
      if (p % 89 == 0) s.ux[p] += 0.1 * d;
    }
    for (int b = 0; b < m.nb(); b += 7) s.beam_status[b] = BeamStatus::broken_tension;
    for (int b = 0; b < 64 && b < m.nb(); ++b) s.beam_status[b] = BeamStatus::broken_tension;  // a whole run
    for (FailureCriterion criterion : {FailureCriterion::fibre, FailureCriterion::axial_sign})
      for (bool enabled : {true, false}) {
        FailureSpec failure;
        failure.enabled = enabled;
        failure.criterion = criterion;
        State lanes = s;
        lanes.fx.assign(m.np(), 0), lanes.fy.assign(m.np(), 0), lanes.tau.assign(m.np(), 0);
        std::vector<BreakEvent> broken;
        accumulate_beam_forces(m, lanes, failure, broken);
        // the reference: one beam at a time
        std::vector<double> fx(m.np(), 0), fy(m.np(), 0), tau(m.np(), 0);
        std::vector<BreakEvent> expected;
        for (int b = 0; b < m.nb(); ++b) {
          if (s.beam_status[b] != BeamStatus::intact) continue;
          const int i = m.b_i[b], k = m.b_j[b];
          const BeamForces f = beam_forces(beam_constants(m, b), s.ux[k] - s.ux[i], s.uy[k] - s.uy[i], s.theta[i], s.theta[k]);
          FailureCheck c;
          if (enabled && beam_breaks(criterion, f.N, f.M_i, f.M_j, m.beam_area(b), m.beam_modulus(b), m.beam_eta(b),
                                     m.beam_xi(b), m.beam_tensile(b), m.beam_compressive(b), c)) {
            expected.push_back({b, c.sigma, c.mode});
            continue;
          }
          fx[i] += f.fx, fy[i] += f.fy, fx[k] -= f.fx, fy[k] -= f.fy, tau[i] += f.tau_i, tau[k] += f.tau_j;
        }
        const std::string what = name + (enabled ? " failure on, " : " failure off, ") +
                                 (criterion == FailureCriterion::fibre ? "fibre" : "axial_sign");
        EXPECT_EQ(lanes.fx, fx) << what;
        EXPECT_EQ(lanes.fy, fy) << what;
        EXPECT_EQ(lanes.tau, tau) << what;
        ASSERT_EQ(broken.size(), expected.size()) << what;
        for (size_t e = 0; e < broken.size(); ++e) {
          EXPECT_EQ(broken[e].beam, expected[e].beam) << what;
          EXPECT_EQ(broken[e].sigma, expected[e].sigma) << what;
          EXPECT_EQ(broken[e].mode, expected[e].mode) << what;
        }
        if (enabled) {
          EXPECT_GT(broken.size(), 10u) << what;  // the verdict was exercised
          if (name == "cube weak in compression") {
            EXPECT_GT(std::count_if(broken.begin(), broken.end(),
                                    [](const BreakEvent& e) { return e.mode == BeamStatus::broken_compression; }),
                      10)
                << what;
          }
        }
      }
  }
}

// The beam stage adds each particle's beams in beam order whatever that order is: the lattices
// bp2d builds go by the lower end, but a Model built through its API need not, and the threaded
// stage's running sums of a beam's lower end (ScatterToEnds) must then take a later beam whose
// upper end is the particle they hold. The shipped cube with its beams added in a shuffled
// order, deformed: every force and torque of the serial and the two-thread stage equal to the
// bit, and to the one-beam kernel's, summed per particle in beam order.
TEST(Failure, BeamStageSumsInBeamOrderWhateverTheOrder) {
  const CaseSpec spec = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/cube.json"));
  const Model built = build_specimen(spec);
  std::vector<int> order(built.nb());
  for (int b = 0; b < built.nb(); ++b) order[b] = b;
  Rng rng(7);
  for (int b = built.nb() - 1; b > 0; --b) std::swap(order[b], order[static_cast<int>(rng.uniform() * (b + 1)) % (b + 1)]);
  Model m = built;
  m.b_i.clear(), m.b_j.clear(), m.b_type.clear(), m.b_strength.clear(), m.b_prebroken.clear(), m.b_section.clear();
  m.sections.clear(), m.b_strength_factor.clear();
  for (int b : order) m.add_beam(built.b_i[b], built.b_j[b], built.b_type[b], spec.materials[0]);
  m.finish();
  State s;
  s.reset(m);
  const double d = m.diameter();
  for (int p = 0; p < m.np(); ++p) {
    const double scale = 1e-5 * d;
    s.ux[p] = scale * rng.uniform(-1.0, 1.0), s.uy[p] = scale * rng.uniform(-1.0, 1.0), s.theta[p] = 1e-5 * rng.uniform(-1.0, 1.0);
  }
  FailureSpec failure;
  failure.enabled = false;
  State serial = s;
  serial.fx.assign(m.np(), 0), serial.fy.assign(m.np(), 0), serial.tau.assign(m.np(), 0);
  std::vector<BreakEvent> broken;
  accumulate_beam_forces(m, serial, failure, broken);
  State threaded = s;  // the threaded stage starts each particle from its external load: 0
  ThreadTeam team(2);
  BeamPass pass;
  accumulate_beam_forces_threaded(m, threaded, failure, broken, pass, team);
  std::vector<double> fx(m.np(), 0), fy(m.np(), 0), tau(m.np(), 0);
  for (int b = 0; b < m.nb(); ++b) {
    const int i = m.b_i[b], k = m.b_j[b];
    const BeamForces f = beam_forces(beam_constants(m, b), s.ux[k] - s.ux[i], s.uy[k] - s.uy[i], s.theta[i], s.theta[k]);
    fx[i] += f.fx, fy[i] += f.fy, fx[k] -= f.fx, fy[k] -= f.fy, tau[i] += f.tau_i, tau[k] += f.tau_j;
  }
  EXPECT_EQ(serial.fx, fx);
  EXPECT_EQ(serial.fy, fy);
  EXPECT_EQ(serial.tau, tau);
  EXPECT_EQ(threaded.fx, fx);
  EXPECT_EQ(threaded.fy, fy);
  EXPECT_EQ(threaded.tau, tau);
}

// Two bonded discs pressed into each other by 1% of a diameter.
struct PressedPair {
  CaseSpec spec;
  Model model;
  PressedPair(double compressive_strength) {
    spec.loading.velocity = 0;
    spec.solver.damping_kind = DampingKind::none;
    Material mat;
    mat.compressive_strength = compressive_strength;
    mat.tensile_strength = 1e12;  // the rebound must not break it in tension
    model = test::chain(2, 0.005, 0.0, mat);
  }
};

TEST(Failure, IntactPairNeverCollidesBrokenPairDoes) {
  SimulationOptions free;
  free.platens = false;
  {
    PressedPair p(1e12);  // cannot break
    Simulation sim(p.model, p.spec, free);
    sim.state().ux[1] = -5e-5;
    for (int k = 0; k < 10; ++k) sim.step();
    EXPECT_EQ(sim.state().broken_beams, 0);
    EXPECT_EQ(sim.contact_stats().active_contacts, 0);  // overlapping, but bonded
    EXPECT_EQ(sim.contact_stats().candidate_pairs, 0);
  }
  {
    PressedPair p(1e6);  // breaks in compression at once
    Simulation sim(p.model, p.spec, free);
    sim.state().ux[1] = -5e-5;
    sim.step();
    EXPECT_EQ(sim.state().broken_beams, 1);
    EXPECT_EQ(sim.state().beam_status[0], BeamStatus::broken_compression);
    EXPECT_EQ(sim.contact_stats().active_contacts, 1);  // the freed pair touches in the same step
    // the contact pushes them apart: j moves away from i
    EXPECT_GT(sim.state().vx[1], 0.0);
    EXPECT_LT(sim.state().vx[0], 0.0);
    // 5e-5 m overlap at 260 kN/mm: 13 kN
    EXPECT_NEAR(sim.state().fx[1], 2.6e8 * 5e-5, 0.05 * 2.6e8 * 5e-5);
  }
}

// A compressed pair whose beam breaks hands over to the softer contact spring: the contact may
// not inject energy (there is no position correction; the contact stores less than the beam did).
TEST(Failure, BreakingUnderCompressionInjectsNoEnergy) {
  SimulationOptions free;
  free.platens = false;
  PressedPair p(1e6);
  Simulation sim(p.model, p.spec, free);
  sim.state().ux[1] = -5e-5;
  const double stored = beam_energy_total(sim.model(), sim.state());  // before the step
  double worst = 0;
  for (int k = 0; k < 2000; ++k) {
    sim.step();
    const State& s = sim.state();
    const double overlap = std::max(0.0, 0.005 - (0.005 + s.ux[1] - s.ux[0]));
    const double contact = 0.5 * 2.6e8 * overlap * overlap;
    worst = std::max(worst, s.kinetic_energy(sim.model()) + contact);
  }
  EXPECT_EQ(sim.state().broken_beams, 1);
  std::printf("  stored in the beam %.4g J, largest kinetic + contact energy after the break %.4g J\n", stored, worst);
  EXPECT_LE(worst, stored);
}

}  // namespace
}  // namespace bp2d
