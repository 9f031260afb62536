// SPDX-License-Identifier: MIT
// engine/io/run_format.h (the binary files of a run folder) against the golden run committed in
// tests/data/golden_run: read by the renderer's reader, written again by the engine byte for
// byte; engine/io/write_atomic.h; the renderer's reading of case.json (render/run_files.cpp).
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "cli_runner.h"
#include "engine/io/outputs.h"
#include "engine/io/run_format.h"
#include "engine/io/write_atomic.h"
#include "render/run_files.h"
#include "test_dir.h"

namespace fs = std::filesystem;
using namespace bp2d;

namespace {

const fs::path kGolden = fs::path(BP2D_SOURCE_DIR) / "tests/data/golden_run";

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

nlohmann::json expected() { return nlohmann::json::parse(bytes_of(kGolden / "expected.json")); }

// checks v[k] for every "k": value of want
template <class T>
void expect_at(const std::vector<T>& v, const nlohmann::json& want, const char* name) {
  for (const auto& item : want.items()) {
    const size_t at = std::stoul(item.key());
    const double x = item.value();
    ASSERT_LT(at, v.size()) << name;
    EXPECT_EQ(static_cast<double>(v[at]), x) << name << "[" << item.key() << "]";
  }
}

}  // namespace

TEST(RunFormat, SizesAreTheLayouts) {
  namespace rf = run_format;
  // the layout in docs/outputs.md, counted by hand
  EXPECT_EQ(rf::model_bytes(0, 0, 0), 8u + 8 + 56 + 4);
  EXPECT_EQ(rf::model_bytes(2, 1, 1), 8u + 8 + 56 + 2 * 25 + 9 + 4 + 24);
  EXPECT_EQ(rf::snapshot_bytes(2, 3), 8u + 8 + 24 + 8 + 2 * 48 + 3);
  const nlohmann::json m = expected()["model"];
  EXPECT_EQ(fs::file_size(kGolden / "model.bin"), rf::model_bytes(m["np"], m["nb"], m["nvoids"]));
  EXPECT_EQ(fs::file_size(kGolden / "snapshots/snap_0006.bin"), rf::snapshot_bytes(m["np"], m["nb"]));
}

// what write_model writes is what read_model reads, every field
TEST(RunFormat, WriterAndReaderAgreeFieldByField) {
  run_format::ModelFile m;
  m.thickness = 0.05, m.left = -1, m.right = 2, m.bottom = -3, m.top = 4, m.nominal_width = 3, m.nominal_height = 7;
  m.x0 = {0.5, 1.5}, m.y0 = {0.25, 0.75}, m.radius = {0.4, 0.3}, m.particle_type = {0, 1};
  m.beam_i = {0}, m.beam_j = {1}, m.beam_type = {2};
  m.void_x = {0.1}, m.void_y = {0.2}, m.void_r = {0.05};
  test::TestDir dir("run_format");
  {
    std::ofstream o(dir.path() / "model.bin", std::ios::binary);
    run_format::write_model(o, m);
  }
  const render::RunModel r = render::read_model((dir.path() / "model.bin").string());
  EXPECT_EQ(fs::file_size(dir.path() / "model.bin"), run_format::model_bytes(2, 1, 1));
  EXPECT_EQ(r.right, 2);
  EXPECT_EQ(r.nominal_height, 7);
  EXPECT_EQ(r.y0, m.y0);
  EXPECT_EQ(r.particle_type, m.particle_type);
  EXPECT_EQ(r.beam_type, m.beam_type);
  EXPECT_EQ(r.void_r, m.void_r);
  run_format::SnapshotFile s;
  s.step = 7, s.time = 1e-3, s.platen_displacement = 2e-6, s.load = 9;
  s.ux = {1, 2}, s.uy = {3, 4}, s.theta = {5, 6}, s.vx = {7, 8}, s.vy = {9, 10}, s.omega = {11, 12}, s.beam_status = {3};
  {
    std::ofstream o(dir.path() / "snap.bin", std::ios::binary);
    run_format::write_snapshot(o, s);
  }
  const render::RunSnapshot t = render::read_snapshot((dir.path() / "snap.bin").string(), r);
  EXPECT_EQ(t.step, 7);
  EXPECT_EQ(t.load, 9);
  EXPECT_EQ(t.vy, s.vy);
  EXPECT_EQ(t.omega, s.omega);
  EXPECT_EQ(t.beam_status, s.beam_status);
}

TEST(RunFormat, RendererReadsTheGoldenRun) {
  const nlohmann::json want = expected();
  const nlohmann::json& wm = want["model"];
  const render::RunModel m = render::read_model((kGolden / "model.bin").string());
  ASSERT_EQ(m.np(), wm["np"].get<size_t>());
  ASSERT_EQ(m.nb(), wm["nb"].get<size_t>());
  ASSERT_EQ(m.void_x.size(), wm["nvoids"].get<size_t>());
  for (const char* k : {"thickness", "left", "right", "bottom", "top", "nominal_width", "nominal_height"}) {
    const double got = std::string(k) == "thickness" ? m.thickness : std::string(k) == "left" ? m.left
                       : std::string(k) == "right"   ? m.right     : std::string(k) == "bottom" ? m.bottom
                       : std::string(k) == "top"     ? m.top       : std::string(k) == "nominal_width" ? m.nominal_width
                                                                                                   : m.nominal_height;
    EXPECT_EQ(got, wm[k].get<double>()) << k;
  }
  expect_at(m.x0, wm["x0"], "x0");
  expect_at(m.y0, wm["y0"], "y0");
  expect_at(m.beam_i, wm["beam_i"], "beam_i");
  expect_at(m.beam_j, wm["beam_j"], "beam_j");
  for (double r : m.radius) EXPECT_EQ(r, wm["radius"].get<double>());
  EXPECT_EQ(m.void_x[0], wm["void_x"].get<double>());
  EXPECT_EQ(m.void_y[0], wm["void_y"].get<double>());
  EXPECT_EQ(m.void_r[0], wm["void_r"].get<double>());

  const nlohmann::json& ws = want["snapshot"];
  const render::RunSnapshot s = render::read_snapshot((kGolden / "snapshots/snap_0006.bin").string(), m);
  // the header as the same run wrote it in text
  bool found = false;
  for (const render::SnapshotEntry& e : render::read_snapshot_index((kGolden / "snapshots/index.csv").string())) {
    if (e.index != ws["index"].get<int>()) continue;
    found = true;
    EXPECT_EQ(s.step, e.step);
    EXPECT_EQ(s.step, ws["step"].get<int64_t>());
    EXPECT_EQ(s.time, e.time);
    EXPECT_EQ(s.platen_displacement, e.displacement);
    EXPECT_EQ(s.load, e.load);
    int broken = 0;
    for (uint8_t b : s.beam_status) broken += b == 1 || b == 2;
    EXPECT_EQ(broken, e.broken_beams);
  }
  EXPECT_TRUE(found);
  for (const char* k : {"ux", "uy", "theta", "vx", "vy", "omega"}) {
    const std::vector<double>& v = std::string(k) == "ux" ? s.ux : std::string(k) == "uy" ? s.uy : std::string(k) == "theta" ? s.theta
                                   : std::string(k) == "vx" ? s.vx : std::string(k) == "vy" ? s.vy : s.omega;
    ASSERT_EQ(v.size(), m.np()) << k;
    expect_at(v, ws[k], k);
  }
  std::vector<int> counts(4, 0);
  for (uint8_t b : s.beam_status) ++counts.at(b);
  EXPECT_EQ(nlohmann::json(counts), ws["beam_status_counts"]);
  // every beam cracks.csv lists as broken by then: its particles and mode
  const auto cracks = render::read_cracks((kGolden / "cracks.csv").string());
  EXPECT_EQ(static_cast<int>(cracks.size()), counts[1] + counts[2]);
  for (const render::CrackRow& c : cracks) {
    EXPECT_EQ(m.beam_i[c.beam], c.i) << c.beam;
    EXPECT_EQ(m.beam_j[c.beam], c.j) << c.beam;
    EXPECT_EQ(s.beam_status[c.beam], c.mode == "tension" ? 1 : 2) << c.beam;
  }
}

// the engine writes exactly the committed bytes: a change of the layout (or of the physics) must
// update tests/data/golden_run deliberately (its README says how)
TEST(RunFormat, EngineStillWritesTheGoldenBytes) {
  test::TestDir dir("run_format");
  const std::string out = (dir.path() / "run").string();
  const auto r = test::cli({(kGolden / "case.json").string(), "--out", out, "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  for (const char* f : {"model.bin", "snapshots/snap_0006.bin", "snapshots/index.csv"})
    EXPECT_TRUE(bytes_of(fs::path(out) / f) == bytes_of(kGolden / f)) << f << " differs from tests/data/golden_run/" << f;
  const std::string cracks = bytes_of(fs::path(out) / "cracks.csv"), golden = bytes_of(kGolden / "cracks.csv");
  EXPECT_EQ(cracks.substr(0, golden.size()), golden);
}

// the renderer reads case.json as JSON: the first "test" in the text (nested in a comment
// object, or a value) is not loading.test
TEST(RunFiles, CaseJsonIsReadByItsStructure) {
  test::TestDir dir("run_format");
  const fs::path run = dir.path();
  auto write = [&](const std::string& text) { std::ofstream(run / "case.json") << text; };
  write(R"({"name": "n", "notes": {"test": "tension", "span": 9, "lateral_restraint": true},
            "loading": {"span": 0.05, "test": "bending", "lateral_restraint": false}})");
  EXPECT_EQ(render::read_test_type(run.string()), "bending");
  EXPECT_EQ(render::read_span(run.string()), 0.05);
  EXPECT_FALSE(render::read_lateral_restraint(run.string()));
  write(R"({"$comment": "\"test\": \"tension\"", "specimen": {"test": "brazilian"}, "loading": {"lateral_restraint": true}})");
  EXPECT_EQ(render::read_test_type(run.string()), "compression");  // no loading.test: a run from before the key
  EXPECT_EQ(render::read_span(run.string()), 0);
  EXPECT_TRUE(render::read_lateral_restraint(run.string()));
  // the case name: summary.json's "case", else case.json's top-level "name"
  write(R"({"specimen": {"name": "inner"}, "name": "outer"})");
  EXPECT_EQ(render::read_case_name(run.string()), "outer");
  std::ofstream(run / "summary.json") << R"({"provenance": {"case": "x"}, "case": "from_summary"})";
  EXPECT_EQ(render::read_case_name(run.string()), "from_summary");
}

TEST(RunFiles, CaseJsonThatIsNotJsonIsRefusedNamingIt) {
  test::TestDir dir("run_format");
  std::ofstream(dir.path() / "case.json") << R"({"loading": {"test": "tension")";
  try {
    render::read_test_type(dir.str());
    FAIL() << "a cut case.json was read";
  } catch (const render::RunFileError& e) {
    EXPECT_NE(std::string(e.what()).find("case.json"), std::string::npos) << e.what();
  }
}

TEST(WriteAtomic, WritesWholeReplacesAndLeavesNoTemporary) {
  test::TestDir dir("run_format");
  const std::string p = (dir.path() / "f.txt").string();
  write_atomic(p, "first\n");
  EXPECT_EQ(bytes_of(p), "first\n");
  write_atomic(p, [](std::ostream& o) { o << "second " << 2 << '\n'; });
  EXPECT_EQ(bytes_of(p), "second 2\n");
  EXPECT_FALSE(fs::exists(p + ".tmp"));
}

TEST(WriteAtomic, RefusesALinkUnderTheTemporaryNameAndSaysWhy) {
  test::TestDir dir("run_format");
  const fs::path victim = dir.path() / "victim";
  std::ofstream(victim) << "keep";
  const std::string p = (dir.path() / "f.txt").string();
  fs::create_symlink(victim, p + ".tmp");
  // a planted link is removed, never written through
  write_atomic(p, "new");
  EXPECT_EQ(bytes_of(victim), "keep");
  EXPECT_EQ(bytes_of(p), "new");
  EXPECT_FALSE(fs::exists(fs::symlink_status(p + ".tmp")));
  // a folder that cannot be written: "<file>: <strerror>"
  const std::string q = (dir.path() / "no_such_folder" / "f.txt").string();
  try {
    write_atomic(q, "x");
    FAIL();
  } catch (const OutputError& e) {
    EXPECT_EQ(std::string(e.what()), q + ": " + std::strerror(ENOENT));
  }
}

TEST(WriteAtomic, AFailedWriterLeavesTheOldFile) {
  test::TestDir dir("run_format");
  const std::string p = (dir.path() / "f.txt").string();
  write_atomic(p, "old");
  EXPECT_THROW(write_atomic(p, [](std::ostream& o) {
                 o << "half";
                 throw std::runtime_error("stopped");
               }),
               std::runtime_error);
  EXPECT_EQ(bytes_of(p), "old");
  EXPECT_FALSE(fs::exists(p + ".tmp"));
}
