// SPDX-License-Identifier: MIT
// Tests for engine/step/energy.cpp: the energy budget closes. Work of the platens (grips) against
// the beams' and contacts' elastic energy, kinetic, local damping, friction, dashpots and the
// breaks' release, on the shipped cases at their shipped step, and its order in the step.
#include "engine/step/energy.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/step/simulation.h"
#include "engine/setup/specimen.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"
#include "tests/test_dir.h"

namespace bp2d {
namespace {

// Without breaks (failure off, the cube pressed to 0.3 mm) every term is a smooth function of
// time and the residual is the booking's discretisation: it must halve with the step (first
// order: the platen's work and the contacts' energy are booked a half step apart), and be far
// under 1e-3 of the work.
TEST(Energy, ResidualWithoutBreaksIsFirstOrderInTheStep) {
  double residual[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    CaseSpec c = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/cube.json"));
    c.failure.enabled = false;
    c.loading.max_displacement = 1.5e-4;
    c.solver.dt = k == 0 ? 1e-6 : 0.5e-6;
    Simulation sim(build_specimen(c), c);
    while (sim.state().platen_displacement < c.loading.max_displacement) sim.step();
    const EnergyRow e = sim.energy();
    residual[k] = e.residual() / e.work;
    std::printf("  dt = %.2g s: work %.4f J, beams %.4f J, contacts %.4f J, residual %.3g of the work\n", c.solver.dt,
                e.work, e.beam_elastic, e.contact_elastic, residual[k]);
    EXPECT_GT(e.contact_elastic, 0.1 * e.work);  // the platens' contacts hold a good part
    EXPECT_LT(std::abs(residual[k]), 1e-3);
  }
  EXPECT_NEAR(residual[0] / residual[1], 2.0, 0.2);  // first order
}

// The shipped cases through the command line: energy.csv is written with every curve row that
// has one, and summary.json's energy_residual is under 1 % (measured: cube +0.009 %, tension
// -0.015 %, brazilian -0.019 %, cyclic -0.24 %, bending -0.004 %). Every dissipation is positive, and the breaks'
// release is booked, the part of it that went straight into contacts less than the whole.
TEST(Energy, ShippedCasesCloseTheirBudgetUnderOnePerCent) {
  test::TestDir dir("energy");
  for (const char* name : {"cube", "tension", "brazilian", "cyclic", "bending", "biaxial"}) {
    const std::string out = dir.str() + "/" + name;
    const test::CliRun r = test::cli({std::string(BP2D_SOURCE_DIR) + "/cases/" + name + ".json", "--out", out,
                                      "--quiet", "--set", "output.frames=0"});
    ASSERT_EQ(r.code, 0) << r.err;
    const nlohmann::json s = nlohmann::json::parse(test::read_file(out + "/summary.json"));
    const nlohmann::json& e = s["energy_J"];
    std::printf("  %-10s work %.3f J, residual %+.4f %%\n", name, e["work"].get<double>(),
                100 * s["energy_residual"].get<double>());
    EXPECT_LT(std::abs(s["energy_residual"].get<double>()), 0.01) << name;
    EXPECT_GT(e["work"].get<double>(), 0) << name;
    for (const char* term : {"damping", "released"}) EXPECT_GT(e[term].get<double>(), 0) << name << " " << term;
    for (const char* term : {"friction", "dashpot", "released_into_contacts", "kinetic"})
      EXPECT_GE(e[term].get<double>(), -1e-12) << name << " " << term;
    EXPECT_LT(e["released_into_contacts"].get<double>(), e["released"].get<double>()) << name;
    // energy.csv: a header and a row per regular curve row, the last the summary's
    const std::string csv = test::read_file(out + "/energy.csv");
    EXPECT_EQ(csv.rfind("step,time_s,work_J,beam_elastic_J,contact_elastic_J,kinetic_J,damping_J,friction_J,dashpot_J,"
                        "released_J,released_into_contacts_J,residual_J\n", 0), 0u);
    EXPECT_GT(std::count(csv.begin(), csv.end(), '\n'), 100) << name;
  }
}

// A run's peak row takes its energy a step late (engine/run/dynamic_run.cpp): between the next
// step's force pass and its motion, from the budget's mark. That must be energy() of the peak's
// step to the bit, on steps that break beams too (they count as intact then). The meso concrete
// through its first breaks, on every step; fails if the beams broken since are left out (or
// counted twice) or if the budget's sums are taken after the force pass.
TEST(Energy, EnergyTakenAStepLateIsTheStepsToTheBit) {
  CaseSpec c = parse_case(read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/concrete_meso.json"));
  Simulation sim(build_specimen(c), c);
  int steps_with_breaks = 0;
  for (int k = 0; k < 6000 && steps_with_breaks < 20; ++k) {
    const EnergyRow then = sim.energy();
    const Simulation::EnergyMark mark = sim.energy_mark();
    sim.step_forces();
    const EnergyRow late = sim.energy_before_forces(mark);
    steps_with_breaks += !sim.breaks().empty();
    for (auto field : {&EnergyRow::work, &EnergyRow::beam_elastic, &EnergyRow::contact_elastic, &EnergyRow::kinetic,
                       &EnergyRow::damping, &EnergyRow::friction, &EnergyRow::dashpot, &EnergyRow::released,
                       &EnergyRow::into_contacts})
      ASSERT_EQ(std::bit_cast<uint64_t>(then.*field), std::bit_cast<uint64_t>(late.*field))
          << "step " << sim.state().step << ", " << sim.breaks().size() << " breaks";
    sim.step_motion();
  }
  EXPECT_EQ(steps_with_breaks, 20);
}

}  // namespace
}  // namespace bp2d
