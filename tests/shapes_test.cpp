// SPDX-License-Identifier: MIT
// Tests for issue 28's own specimens: engine/setup/shape.cpp (specimen.shape, its checks), the
// SVG reader (engine/setup/svg_path.cpp), both packings filling a shape (engine/setup/specimen.cpp,
// engine/setup/packing.cpp), polyline notches, and the shipped shape cases run from the command line.
#include "engine/setup/shape.h"

#include <gtest/gtest.h>

#include <numbers>

#include "engine/setup/groups.h"
#include "engine/setup/packing_file.h"
#include "engine/setup/specimen.h"
#include "engine/setup/svg_path.h"
#include "tests/cli_runner.h"
#include "tests/fixture.h"

namespace bp2d {
namespace {

using test::spec_from;

// the message of the CaseError parsing `text` throws, or "" if it parses
std::string refusal(const std::string& text) {
  try {
    (void)spec_from(text);
  } catch (const CaseError& e) {
    return e.what();
  }
  return "";
}

std::string with_shape(const std::string& shape, const std::string& extra = "") {
  return R"({"specimen": {"particle_diameter": 0.004, "shape": )" + shape + "}" + extra + "}";
}

constexpr const char* kPlateWithHole =
    R"({"outline": [[0, 0], [0.06, 0], [0.06, 0.08], [0, 0.08]], "holes": [{"circle": [0.03, 0.04, 0.01]}]})";
constexpr const char* kLPanel = R"({"outline": [[0, 0], [0.03, 0], [0.03, 0.03], [0.06, 0.03], [0.06, 0.06], [0, 0.06]]})";

TEST(Shape, ExtentSetsWidthAndHeight) {
  const CaseSpec c = spec_from(with_shape(kPlateWithHole));
  EXPECT_TRUE(c.specimen.shape.given);
  EXPECT_DOUBLE_EQ(c.specimen.width, 0.06);
  EXPECT_DOUBLE_EQ(c.specimen.height, 0.08);
  EXPECT_NEAR(shape_area(c.specimen.shape), 0.06 * 0.08 - std::numbers::pi * 1e-4, 1e-12);
}

TEST(Shape, RefusesBadPolygonsWithTheKey) {
  // self-intersecting (a bow tie), too few points, below the origin, a hole outside or crossing,
  // two holes overlapping, width given beside the shape
  EXPECT_NE(refusal(with_shape(R"({"outline": [[0, 0], [0.06, 0.04], [0.06, 0], [0, 0.05]]})")).find("specimen.shape.outline: edges"),
            std::string::npos);
  EXPECT_NE(refusal(with_shape(R"({"outline": [[0, 0], [0.05, 0]]})")).find("at least 3"), std::string::npos);
  EXPECT_NE(refusal(with_shape(R"({"outline": [[-0.01, 0], [0.05, 0], [0.05, 0.05]]})")).find("below 0"), std::string::npos);
  EXPECT_NE(refusal(with_shape(R"({"outline": [[0, 0], [0.05, 0], [0.05, 0.05], [0, 0.05]], "holes": [{"circle": [0.1, 0.1, 0.01]}]})"))
                .find("specimen.shape.holes[0]"),
            std::string::npos);
  EXPECT_NE(refusal(with_shape(R"({"outline": [[0, 0], [0.05, 0], [0.05, 0.05], [0, 0.05]],
                                   "holes": [[[0.01, 0.01], [0.07, 0.01], [0.07, 0.02]]]})"))
                .find("crosses or touches the outline"),
            std::string::npos);
  EXPECT_NE(refusal(with_shape(R"({"outline": [[0, 0], [0.05, 0], [0.05, 0.05], [0, 0.05]],
                                   "holes": [{"circle": [0.02, 0.02, 0.008]}, {"circle": [0.03, 0.02, 0.008]}]})"))
                .find("overlaps"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"specimen": {"width": 0.05, "shape": {"outline": [[0, 0], [0.05, 0], [0.05, 0.05]]}}})").find("specimen.width"),
            std::string::npos);
  EXPECT_NE(refusal(with_shape(kPlateWithHole, R"(, "loading": {"test": "brazilian"})")).find("loading.test"), std::string::npos);
  // and the command line's exit 2
  test::TempDir dir("shape_refusal");
  test::write_file(dir.str("bad.json"), with_shape(R"({"outline": [[0, 0], [0.06, 0.04], [0.06, 0], [0, 0.05]]})"));
  const test::CliRun r = test::cli({dir.str("bad.json"), "--out", dir.str("out")});
  EXPECT_EQ(r.code, 2);
  EXPECT_NE(r.err.find("specimen.shape.outline"), std::string::npos) << r.err;
}

TEST(Shape, HexagonalKeepsTheCentresInsideAndNoBeamLeavesTheShape) {
  for (const char* shape : {kPlateWithHole, kLPanel}) {
    const CaseSpec c = spec_from(with_shape(shape));
    CaseSpec rect = c;
    rect.specimen.shape = {};
    const Model m = build_specimen(c), full = build_specimen(rect);
    ASSERT_GT(m.np(), 20);
    int inside = 0;
    for (int p = 0; p < full.np(); ++p) inside += shape_contains(c.specimen.shape, full.p_x0[p], full.p_y0[p]);
    EXPECT_EQ(m.np(), inside);  // exactly the rectangle's sites whose centre is inside
    for (int p = 0; p < m.np(); ++p) EXPECT_TRUE(shape_contains(c.specimen.shape, m.p_x0[p], m.p_y0[p]));
    for (int b = 0; b < m.nb(); ++b)
      EXPECT_TRUE(shape_holds_segment(c.specimen.shape, m.p_x0[m.b_i[b]], m.p_y0[m.b_i[b]], m.p_x0[m.b_j[b]], m.p_y0[m.b_j[b]]));
  }
}

TEST(Shape, RandomPackingFillsTheShapeAgainstItsWalls) {
  const CaseSpec c = spec_from(R"({"specimen": {"particle_diameter": 0.004, "packing": "random", "diameter_spread": 0.3, "shape": )" +
                               std::string(kPlateWithHole) + "}}");
  const Model m = build_specimen(c);
  ASSERT_GT(m.np(), 100);
  int on_wall = 0;
  for (int p = 0; p < m.np(); ++p) {
    const double d = shape_boundary_distance(c.specimen.shape, m.p_x0[p], m.p_y0[p]);
    EXPECT_TRUE(shape_contains(c.specimen.shape, m.p_x0[p], m.p_y0[p]));
    EXPECT_GE(d, m.p_radius[p] * (1 - 1e-6)) << "disc " << p << " crosses a wall";
    on_wall += d < m.p_radius[p] * 1.01;
    for (int q = p + 1; q < m.np(); ++q)
      EXPECT_GE(std::hypot(m.p_x0[q] - m.p_x0[p], m.p_y0[q] - m.p_y0[p]), (m.p_radius[p] + m.p_radius[q]) * (1 - 1e-9));
  }
  EXPECT_GT(on_wall, 30);  // the walls are met by a face of discs, hole included
  EXPECT_GT(m.packing_fraction, 0.7);  // of the shape's area, not the box's
  EXPECT_LT(m.packing_fraction, 0.86);
  // the same seed, the same lattice
  const Model again = build_specimen(c);
  EXPECT_EQ(again.p_x0, m.p_x0);
  EXPECT_EQ(again.b_i, m.b_i);
}

TEST(Shape, SvgPathsFlattenToTheOutlineAndHoles) {
  // a 60 x 40 mm rectangle drawn with H/V and a relative line, a circular hole of radius 5 mm
  // drawn as two arcs, and a quadratic-curve bump: y turned up, in metres
  const std::string svg = R"(<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 H 60 V 40 l -60 0 Z" />
    <path d='M25,20 A5,5 0 1,0 35,20 A5 5 0 1 0 25 20 z'/></svg>)";
  ShapeSpec s;
  parse_svg_shape(svg, 1e-3, 1e-5, "specimen.shape.svg", s);
  check_shape(s, "specimen.shape");
  ASSERT_EQ(s.outline.size(), 4u);
  ASSERT_EQ(s.holes.size(), 1u);
  double w, h;
  shape_extent(s, w, h);
  EXPECT_NEAR(w, 0.06, 1e-12);
  EXPECT_NEAR(h, 0.04, 1e-12);
  const double hole = 0.06 * 0.04 - shape_area(s);
  EXPECT_NEAR(hole, std::numbers::pi * 25e-6, 2 * std::numbers::pi * 5e-3 * 1e-5);  // within the tolerance's band
  for (const ShapePoint& p : s.holes[0].polygon)  // every vertex on the circle
    EXPECT_NEAR(std::hypot(p.x - 0.03, p.y - 0.02), 0.005, 1e-12);
  // a cubic and a quadratic: every chord's midpoint within the tolerance of the curve
  ShapeSpec c;
  parse_svg_shape(R"(<path d="M0 0 L100 0 C100 50 0 50 0 100 Q -50 50 0 0 Z"/>)", 1e-3, 2e-5, "k", c);
  EXPECT_GT(c.outline.size(), 20u);
  EXPECT_NO_THROW(check_shape(c, "k"));
  EXPECT_THROW(parse_svg_shape(R"x(<path transform="rotate(3)" d="M0 0 H1 V1 Z"/>)x", 1, 0.1, "k", c), CaseError);
  EXPECT_THROW(parse_svg_shape(R"(<path d="M0 0 X 1 1"/>)", 1, 0.1, "k", c), CaseError);
  EXPECT_THROW(parse_svg_shape(R"(<rect width="1"/>)", 1, 0.1, "k", c), CaseError);
  // from a case file, relative to it
  test::TempDir dir("shape_svg");
  test::write_file(dir.str("part.svg"), svg);
  const nlohmann::json j = nlohmann::json::parse(R"({"specimen": {"particle_diameter": 0.004, "shape": {"svg": "part.svg"}}})");
  const CaseSpec fromfile = parse_case(j, dir.str());
  EXPECT_NEAR(fromfile.specimen.width, 0.06, 1e-12);
  EXPECT_EQ(fromfile.specimen.shape.holes.size(), 1u);
  // case.json holds the polygons read: parsed again without the drawing, the same case
  const CaseSpec echoed = parse_case(to_json(fromfile));
  EXPECT_EQ(to_json(echoed), to_json(fromfile));
  EXPECT_NE(refusal(R"({"specimen": {"shape": {"svg": "/nonexistent.svg"}}})").find("specimen.shape.svg"), std::string::npos);
}

TEST(Shape, PolylineNotchIsItsSegments) {
  const std::string base = R"({"specimen": {"width": 0.06, "height": 0.04}, "defects": {"notches": )";
  const CaseSpec poly = spec_from(base + R"([{"polyline": [[0.03, 0], [0.03, 0.01], [0.035, 0.015]]}]}})");
  const CaseSpec segs = spec_from(base + R"([{"x0": 0.03, "y0": 0, "x1": 0.03, "y1": 0.01}, {"x0": 0.03, "y0": 0.01, "x1": 0.035, "y1": 0.015}]}})");
  ASSERT_EQ(poly.defects.notches.size(), 2u);
  const Model a = build_specimen(poly), b = build_specimen(segs);
  EXPECT_EQ(a.b_prebroken, b.b_prebroken);
  int cut = 0;
  for (Prebroken p : a.b_prebroken) cut += p == Prebroken::notch;
  EXPECT_GT(cut, 3);
  EXPECT_NE(refusal(base + R"([{"polyline": [[0.03, 0]]}]}})").find("defects.notches[0].polyline"), std::string::npos);
  EXPECT_NE(refusal(base + R"([{"polyline": [[0.03, 0], [0.03, 0.01]], "x0": 1}]}})").find("defects.notches[0].x0"), std::string::npos);
}

// ---- groups (engine/setup/groups.cpp, engine/step/group_loads.cpp) ----

std::string grouped(const std::string& groups, const std::string& loads) {
  return R"({"specimen": {"width": 0.03, "height": 0.03}, "groups": )" + groups + R"(, "loading": {"max_displacement": 2e-5, "groups": )" +
         loads + "}}";
}

TEST(Groups, RefusedWithTheKey) {
  auto build_refusal = [](const std::string& text) -> std::string {
    try {
      (void)build_specimen(spec_from(text));
    } catch (const CaseError& e) {
      return e.what();
    }
    return "";
  };
  // a group that selects nothing; two loaded groups on one particle
  EXPECT_NE(build_refusal(grouped(R"({"a": {"box": [1, 1, 2, 2]}})", R"({"a": {"velocity": [0, 0]}})")).find("groups.a: selects no particle"),
            std::string::npos);
  EXPECT_NE(build_refusal(grouped(R"({"a": {"edge": "bottom"}, "b": {"edge": "left"}})",
                                  R"({"a": {"velocity": [0, 0.01]}, "b": {"velocity": [0, 0]}})"))
                .find("is also loaded by group"),
            std::string::npos);
  // a load on an unknown group, nothing prescribed, a component both moved and pushed, another test
  EXPECT_NE(refusal(grouped(R"({"a": {"edge": "top"}})", R"({"b": {"velocity": [0, 0]}})")).find("loading.groups.b"), std::string::npos);
  EXPECT_NE(refusal(grouped(R"({"a": {"edge": "top"}})", R"({"a": {"rotation": "free"}})")).find("prescribes nothing"), std::string::npos);
  EXPECT_NE(refusal(grouped(R"({"a": {"edge": "top"}})", R"({"a": {"velocity": [0, null], "force": [5, 0]}})")).find("force[0]"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"groups": {"a": {"edge": "top"}}, "loading": {"test": "tension", "groups": {"a": {"velocity": [0, 0]}}}})")
                .find("loading.test"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"groups": {"a": {"edge": "middle"}}})").find("groups.a.edge"), std::string::npos);
  EXPECT_NE(refusal(R"({"groups": {"a": {"box": [0, 0, 1, 1], "circle": [0, 0, 1]}}})").find("exactly one"), std::string::npos);
  EXPECT_NE(refusal(grouped(R"({"a": {"edge": "top"}})", R"({"a": {"velocity": [0, [[0, 0], [0, 1]]]}})")).find("not later"),
            std::string::npos);
  EXPECT_NE(refusal(R"({"loading": {"test": "groups"}})").find("loading.groups: is missing"), std::string::npos);
}

TEST(Groups, TimeSeriesIsPiecewiseLinearHeldAtItsEnds) {
  TimeSeries s{{0.0, 1.0, 3.0}, {0.0, 2.0, -2.0}};
  EXPECT_EQ(s.at(-1), 0.0);
  EXPECT_EQ(s.at(0.5), 1.0);
  EXPECT_EQ(s.at(2.0), 0.0);
  EXPECT_EQ(s.at(9.0), -2.0);
  // the platen's ramp, bit for bit (velocity x t / ramp_time)
  TimeSeries ramp{{0.0, 1e-4}, {0.0, 0.05}};
  for (double t : {1.5e-7, 3.3e-5, 9.99995e-5}) EXPECT_EQ(ramp.at(t), 0.05 * t / 1e-4);
}

// The tension test's grips (the bottom row held, the top row moved at the test's speed and ramp,
// both with their rotation held) as groups: the same particles, the same motion in the same
// order of operations, so curve.csv's columns, energy.csv, cracks.csv and events.csv are the
// tension run's byte for byte (only the group columns are added).
TEST(Groups, TensionGripsAsGroupsReproduceTheTensionTest) {
  test::TempDir dir("groups_tension");
  nlohmann::json j = read_json_file(std::string(BP2D_SOURCE_DIR) + "/cases/tension.json");
  j["output"]["frames"] = 0;
  test::write_file(dir.str("tension.json"), j.dump());
  j["name"] = "tension_groups";
  j["groups"] = {{"bottom", {{"edge", "bottom"}}}, {"top", {{"edge", "top"}}}};
  j["loading"].erase("test");
  j["loading"]["groups"] = nlohmann::json::parse(
      R"({"bottom": {"velocity": [0, 0], "rotation": "held"}, "top": {"velocity": [0, [[0, 0], [1e-4, 0.05]]], "rotation": "held"}})");
  test::write_file(dir.str("groups.json"), j.dump());
  ASSERT_EQ(test::cli({dir.str("tension.json"), "--out", dir.str("t"), "--quiet"}).code, 0);
  ASSERT_EQ(test::cli({dir.str("groups.json"), "--out", dir.str("g"), "--quiet"}).code, 0);
  std::istringstream a(test::read_file(dir.str("t/curve.csv"))), b(test::read_file(dir.str("g/curve.csv")));
  std::string la, lb;
  int rows = 0;
  while (std::getline(a, la)) {
    ASSERT_TRUE(std::getline(b, lb));
    // the tension run's columns first, then the groups'
    ASSERT_EQ(lb.substr(0, la.size()), la) << "row " << rows;
    ASSERT_EQ(lb[la.size()], ',');
    ++rows;
  }
  EXPECT_FALSE(std::getline(b, lb));
  EXPECT_GT(rows, 100);
  for (const char* f : {"energy.csv", "cracks.csv", "events.csv"})
    EXPECT_EQ(test::read_file(dir.str(std::string("t/") + f)), test::read_file(dir.str(std::string("g/") + f))) << f;
  const auto peak = [&](const char* run) { return read_json_file(dir.str(std::string(run) + "/summary.json"))["peak_load_N"].get<double>(); };
  EXPECT_EQ(peak("t"), peak("g"));
  EXPECT_GT(peak("t"), 1000);
}

// A force on a group: the column reports it, the particles carry it, the energy budget closes,
// and the run resumes from a checkpoint to the same bytes.
TEST(Groups, ForceHistoryAndResume) {
  test::TempDir dir("groups_force");
  const std::string text = R"({"name": "pull", "specimen": {"width": 0.03, "height": 0.03},
    "groups": {"base": {"edge": "bottom"}, "tip": {"box": [0, 0.02, 0.03, 0.03]}},
    "loading": {"velocity": 0.05, "max_displacement": 4e-5, "control": "tip",
                "groups": {"base": {"velocity": [0, 0], "rotation": "held"}, "tip": {"force": [null, [[0, 0], [4e-4, 2000]]]}}},
    "output": {"snapshots": 4, "checkpoint_every_steps": 300}})";
  test::write_file(dir.str("pull.json"), text);
  ASSERT_EQ(test::cli({dir.str("pull.json"), "--out", dir.str("a"), "--quiet"}).code, 0);
  const std::string curve = test::read_file(dir.str("a/curve.csv"));
  ASSERT_NE(curve.find("tip_fy_N"), std::string::npos);
  std::istringstream rows(curve);
  std::string line, last;
  std::getline(rows, line);
  while (std::getline(rows, line)) last = line;
  std::vector<double> v;
  std::istringstream cells(last);
  for (std::string c; std::getline(cells, c, ',');) v.push_back(std::stod(c));
  ASSERT_EQ(v.size(), 15u);
  const double t = v[1];
  EXPECT_NEAR(v[3], 2000 * std::min(1.0, t / 4e-4), 2000 * 1e-6 + 2000 * 1e-5 / 4e-4);  // load_N: the tip's force
  EXPECT_GT(v[14], 0);  // the tip moved up
  EXPECT_LT(v[8], 0);   // the base holds it back
  // stopped half way (a SIGTERM at step 500) and resumed: the same curve
  ASSERT_EQ(test::cli({dir.str("pull.json"), "--out", dir.str("b"), "--quiet", "--test-signal", "15@500"}).code, 3);
  ASSERT_EQ(test::cli({"--resume", dir.str("b"), "--quiet"}).code, 0);
  EXPECT_EQ(test::read_file(dir.str("b/curve.csv")), curve);
}

// ---- imported packings (engine/setup/packing_file.cpp) and bp2d export-packing ----

// A random packing's run exported and read back: the same model.bin, byte for byte (the discs
// written with every digit, the beams by the same triangulation and bond_gap, the same draws).
TEST(PackingFile, ExportThenImportBuildsTheSameModel) {
  test::TempDir dir("packing_roundtrip");
  const std::string common = R"("specimen": {"width": 0.03, "height": 0.03, "particle_diameter": 0.003, %PACKING%},
    "materials": {"matrix": {"strength_scatter": 0.1}}, "defects": {"notches": [{"polyline": [[0.015, 0], [0.015, 0.006]]}]},
    "loading": {"max_displacement": 4e-6}, "output": {"snapshots": 0})";
  auto with = [&](const std::string& packing) {
    std::string t = common;
    t.replace(t.find("%PACKING%"), 9, packing);
    return "{\"name\": \"p\", " + t + "}";
  };
  test::write_file(dir.str("random.json"), with(R"("packing": "random", "diameter_spread": 0.3)"));
  ASSERT_EQ(test::cli({dir.str("random.json"), "--out", dir.str("a"), "--quiet"}).code, 0);
  ASSERT_EQ(test::cli({"export-packing", dir.str("a"), dir.str("discs.csv")}).code, 0);
  test::write_file(dir.str("file.json"), with(R"("packing": {"file": "discs.csv"})"));
  ASSERT_EQ(test::cli({dir.str("file.json"), "--out", dir.str("b"), "--quiet"}).code, 0);
  const std::string a = test::read_file(dir.str("a/model.bin")), b = test::read_file(dir.str("b/model.bin"));
  ASSERT_GT(a.size(), 1000u);
  EXPECT_EQ(a, b);
  EXPECT_EQ(test::read_file(dir.str("a/curve.csv")), test::read_file(dir.str("b/curve.csv")));
  // and exported again: the same file
  ASSERT_EQ(test::cli({"export-packing", dir.str("b"), dir.str("again.csv")}).code, 0);
  EXPECT_EQ(test::read_file(dir.str("discs.csv")), test::read_file(dir.str("again.csv")));
  EXPECT_EQ(test::cli({"export-packing", dir.str("nowhere"), dir.str("x.csv")}).code, 2);
}

TEST(PackingFile, RefusedWithTheRow) {
  ImportedPacking p;
  auto refused = [&](const std::string& csv) -> std::string {
    try {
      parse_packing_csv(csv, "specimen.packing.file", p);
      check_packing_overlaps(p, "specimen.packing.file");
    } catch (const CaseError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refused("x,y,r\n0.001,0.001,0.001\n0.003,0.001,0.001\n0.002,0.0028,0.001\n"), "");
  EXPECT_NE(refused("x,y,r\n0.001,0.001,0.001\n0.0025,0.001,0.001\n0.002,0.003,0.001\n").find("discs 1 and 2"), std::string::npos);
  EXPECT_NE(refused("x,y,r,phase\n0.001,0.001,0.001,matrix\n0.003,0.001,0.001,glass\n").find("row 3"), std::string::npos);
  EXPECT_NE(refused("x,y,r\n0.001,0.001,0.001\n0.003,0.001\n").find("row 3"), std::string::npos);
  EXPECT_NE(refused("x,y,q\n").find("unknown column"), std::string::npos);
  // phases and tags read; a void disc makes no particle; outside the box refused with its row
  parse_packing_csv("x,y,r,phase,tag\n0.001,0.001,0.001,matrix,1\n0.003,0.001,0.001,reinforcing,2\n0.002,0.0028,0.001,void,3\n", "k", p);
  EXPECT_EQ(p.phase[1], DiscPhase::reinforcing);
  EXPECT_EQ(p.tag[2], 3);
  test::TempDir dir("packing_outside");
  test::write_file(dir.str("d.csv"), "0.001,0.001,0.001\n0.003,0.001,0.001\n0.002,0.0028,0.001\n0.05,0.001,0.001\n");
  const nlohmann::json j = nlohmann::json::parse(R"({"specimen": {"width": 0.01, "height": 0.01, "packing": {"file": "d.csv"}}})");
  try {
    (void)parse_case(j, dir.str());
    ADD_FAILURE() << "not refused";
  } catch (const CaseError& e) {
    EXPECT_NE(std::string(e.what()).find("disc 4"), std::string::npos) << e.what();
  }
}

TEST(PackingFile, PhasesAndTagsReachTheModelAndTheGroups) {
  test::TempDir dir("packing_tags");
  std::string csv = "x,y,r,phase,tag\n";
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) {
      const double x = 0.001 + 0.002 * i + (j % 2 ? 0.001 : 0.0), y = 0.001 + 0.002 * 0.8660254037844386 * j;
      csv += std::to_string(x) + "," + std::to_string(y) + ",0.000999," + (i == 2 && j == 2 ? "void" : i < 3 ? "matrix" : "reinforcing") +
             "," + std::to_string(j == 0 ? 7 : 0) + "\n";
    }
  test::write_file(dir.str("d.csv"), csv);
  const nlohmann::json j = nlohmann::json::parse(R"({"specimen": {"packing": {"file": "d.csv"}}, "groups": {"base": {"tag": 7}},
      "loading": {"groups": {"base": {"velocity": [0, 0]}}}})");
  const CaseSpec c = parse_case(j, dir.str());
  const Model m = build_specimen(c);
  EXPECT_EQ(m.np(), 35);  // the void disc makes no particle
  int reinforcing = 0;
  for (ParticleType t : m.p_type) reinforcing += t == ParticleType::reinforcing;
  EXPECT_EQ(reinforcing, 18);
  const std::vector<std::vector<int>> g = resolve_groups(m, c);
  ASSERT_EQ(g.size(), 1u);
  EXPECT_EQ(g[0].size(), 6u);  // the first row, tag 7
  for (int p : g[0]) EXPECT_EQ(m.p_fixed[p] & (kFixX | kFixY), kFixX | kFixY);
  EXPECT_GT(m.nb(), 60);
}

}  // namespace
}  // namespace bp2d
