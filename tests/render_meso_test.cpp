// SPDX-License-Identifier: MIT
// The renderer on meso-structured runs (issue 9): reinforcing particles, matrix / reinforcing /
// bond beams, and pre-broken beams (beam_status 3, defects broken before the run). A tiny run is
// written byte by byte as docs/outputs.md lays it out; then real runs of cases/cube_meso.json
// and cases/concrete_meso.json, shortened, render through the command line.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "engine/io/run_format.h"
#include "render/frame.h"
#include "render/png_io.h"
#include "render/render.h"
#include "render/render_cli.h"
#include "render/run_files.h"
#include "render/video.h"
#include "tests/cli_runner.h"
#include "tests/test_dir.h"

namespace fs = std::filesystem;
using namespace bp2d::render;

namespace {

// ---- a tiny meso run: 3 x 3 particles 10 mm apart, the top-right 2 x 2 block an aggregate -------

constexpr double kD = 0.01, kR = 0.005;
constexpr int kNp = 9;

double px0(int k) { return kR + (k % 3) * kD; }
double py0(int k) { return kR + (k / 3) * kD; }
bool reinforcing(int k) { return k == 4 || k == 5 || k == 7 || k == 8; }

struct Beam {
  int i, j;
  uint8_t type;  // 0 matrix, 1 reinforcing, 2 bond
};

std::vector<Beam> beams() {
  std::vector<Beam> b;
  for (int k = 0; k < kNp; ++k) {
    for (int n : {k % 3 < 2 ? k + 1 : -1, k / 3 < 2 ? k + 3 : -1}) {
      if (n < 0) continue;
      const int r = reinforcing(k) + reinforcing(n);
      b.push_back({k, n, static_cast<uint8_t>(r == 2 ? 1 : r == 1 ? 2 : 0)});
    }
  }
  return b;
}
int beam(int i, int j) {
  const auto b = beams();
  for (size_t k = 0; k < b.size(); ++k)
    if (b[k].i == i && b[k].j == j) return static_cast<int>(k);
  return -1;
}

// the beams pre-broken (status 3) in every snapshot, and those the loading broke
constexpr int kPre[] = {0, 1};                       // matrix beam 0-1 (a defect)
struct Break {
  int i, j, snap;
  uint8_t status;
};
const std::vector<Break> kBreaks = {{3, 4, 1, 1},   // bond, in tension, from snapshot 1
                                    {4, 5, 2, 1},   // reinforcing (through the aggregate)
                                    {0, 3, 2, 2}};  // matrix, in compression

// with_defect false: no pre-broken beam (a run of a case without defects)
void write_meso_run(const fs::path& dir, bool with_defect = true) {
  fs::create_directories(dir / "snapshots");
  // the run marker, as bp2d's run folder (engine/run/run_folder.h) writes it: render takes its lock
  std::ofstream(dir / ".bp2d-run") << "bp2d run folder (written by bp2d 0.1.0); bp2d --overwrite replaces it\n";
  const auto b = beams();
  {
    // through engine/io/run_format.h, the writer the engine uses
    bp2d::run_format::ModelFile m;
    m.thickness = 0.05, m.left = 0, m.right = 3 * kD, m.bottom = 0, m.top = 3 * kD, m.nominal_width = 3 * kD, m.nominal_height = 3 * kD;
    for (int k = 0; k < kNp; ++k)
      m.x0.push_back(px0(k)), m.y0.push_back(py0(k)), m.radius.push_back(kR), m.particle_type.push_back(reinforcing(k));
    for (const Beam& x : b) m.beam_i.push_back(x.i), m.beam_j.push_back(x.j), m.beam_type.push_back(x.type);
    std::ofstream o(dir / "model.bin", std::ios::binary);
    bp2d::run_format::write_model(o, m);
  }
  std::ofstream index(dir / "snapshots" / "index.csv"), curve(dir / "curve.csv"), cracks(dir / "cracks.csv");
  index << "index,step,time_s,displacement_m,load_N,broken_beams,file\n";
  curve << "step,time_s,displacement_m,load_N,stress_Pa,broken_beams,kinetic_energy_J\n";
  cracks << "step,time_s,displacement_m,beam,i,j,x_m,y_m,type,mode,sigma_Pa\n";
  const char* type_name[] = {"matrix", "reinforcing", "bond"};
  for (int s = 0; s < 3; ++s) {
    std::vector<uint8_t> status(b.size(), 0);
    if (with_defect) status[beam(kPre[0], kPre[1])] = 3;
    int broken = 0;
    for (const Break& x : kBreaks)
      if (s >= x.snap) status[beam(x.i, x.j)] = x.status, ++broken;
    char name[64];
    std::snprintf(name, sizeof name, "snap_%04d.bin", s);
    {
      bp2d::run_format::SnapshotFile f;
      f.step = 100 * s, f.time = s * 1e-4, f.platen_displacement = 1e-5 * s, f.load = 1000.0 * s;
      for (auto* v : {&f.ux, &f.uy, &f.theta, &f.vx, &f.vy, &f.omega}) v->assign(kNp, 0.0);  // at rest: the pixels below are the rest positions
      f.beam_status = status;
      std::ofstream o(dir / "snapshots" / name, std::ios::binary);
      bp2d::run_format::write_snapshot(o, f);
    }
    index << s << ',' << 100 * s << ',' << s * 1e-4 << ',' << 1e-5 * s << ',' << 1000.0 * s << ',' << broken
          << ",snapshots/" << name << '\n';
    curve << 100 * s << ',' << s * 1e-4 << ',' << 1e-5 * s << ',' << 1000.0 * s << ',' << 1000.0 * s / 0.0015 << ','
          << broken << ",0\n";
    for (const Break& x : kBreaks)  // only the beams the loading broke: no pre-broken one
      if (s == x.snap)
        cracks << 100 * s << ',' << s * 1e-4 << ',' << 1e-5 * s << ',' << beam(x.i, x.j) << ',' << x.i << ',' << x.j << ','
               << 0.5 * (px0(x.i) + px0(x.j)) << ',' << 0.5 * (py0(x.i) + py0(x.j)) << ','
               << type_name[b[beam(x.i, x.j)].type] << ',' << (x.status == 2 ? "compression" : "tension") << ",3e7\n";
  }
  std::ofstream(dir / "summary.json") << "{\n  \"case\": \"tiny_meso\",\n  \"status\": \"completed\"\n}\n";
}

// a fresh folder for each test
struct TempDir : bp2d::test::TestDir {
  TempDir() : TestDir("bp2d_render_meso") {}
};

std::string describe(Rgb c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

int render_cli(std::vector<std::string> args) {
  args.insert(args.begin(), {"bp2d", "render"});
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  return bp2d::render_main(static_cast<int>(argv.size()), argv.data());
}

// the crack frame's layout render_outputs uses for the last snapshot at 300 x 420
FrameSpec layout(const std::string& dir, const bp2d::RenderOptions& o) {
  const RunData run = load_run(dir);
  const RunSnapshot s = load_snapshot(run, 2);
  FrameStyle st;
  st.stage_colours = o.crack_colour == "stage";
  st.type_colours = o.crack_colour == "type";
  st.defects = has_defects(s);
  return plan_frame(run, world_box(run, {&s}, 1), 300, 420, FrameKind::crack, st, true, true);
}

// the colour at the midpoint of beam i-j (the particles are at rest)
Rgb at_midpoint(const Image& im, const FrameSpec& f, int i, int j) {
  return im.get(static_cast<int>(f.px(0.5 * (px0(i) + px0(j)))), static_cast<int>(f.py(0.5 * (py0(i) + py0(j)))));
}

int count_px(const Image& im, Rgb c, int y0 = 0, int y1 = -1) {
  int n = 0;
  for (int y = y0; y < (y1 < 0 ? im.h : y1); ++y)
    for (int x = 0; x < im.w; ++x) n += im.get(x, y) == c;
  return n;
}

Image render_last(const TempDir& tmp, const std::string& colour, FrameSpec* f) {
  bp2d::RenderOptions o;
  o.frames = 1, o.width = 300, o.height = 420, o.quiet = true, o.crack_colour = colour;
  EXPECT_EQ(bp2d::render_outputs(tmp.str(), o), 0);
  *f = layout(tmp.str(), o);
  return read_png((tmp.path() / "frames" / "crack_0002.png").string());
}

}  // namespace

// ---- the readers -------------------------------------------------------------------------------------

TEST(RenderMeso, PreBrokenStatusIsReadAndFourIsRefused) {
  TempDir tmp;
  write_meso_run(tmp.path());
  const RunData run = load_run(tmp.str());
  EXPECT_EQ(run.model.particle_type[4], 1);
  EXPECT_EQ(run.model.beam_type[beam(3, 4)], 2);
  EXPECT_EQ(run.model.beam_type[beam(4, 5)], 1);
  const RunSnapshot s = load_snapshot(run, 0);
  EXPECT_EQ(s.beam_status[beam(0, 1)], 3);
  EXPECT_TRUE(has_defects(s));
  EXPECT_EQ(run.break_step[beam(0, 1)], -1);  // not in cracks.csv
  EXPECT_EQ(run.break_step[beam(3, 4)], 100);
  // status 4 is no status: refused, naming the file and the beam
  {
    std::fstream f(tmp.path() / "snapshots" / "snap_0001.bin", std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(bp2d::run_format::snapshot_bytes(kNp, 0)) + beam(1, 2));  // its beam_status
    f.put(4);
  }
  try {
    load_snapshot(run, 1);
    ADD_FAILURE() << "status 4 was read";
  } catch (const RunFileError& e) {
    EXPECT_NE(std::string(e.what()).find("snap_0001.bin: beam " + std::to_string(beam(1, 2)) + " has status 4"),
              std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("3 pre-broken"), std::string::npos) << e.what();
  }
  testing::internal::CaptureStderr();
  EXPECT_EQ(render_cli({tmp.str(), "--at", "0.01", "--quiet"}), 1);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("has status 4"), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

// ---- frames --------------------------------------------------------------------------------------------

TEST(RenderMeso, PreBrokenBeamIsDrawnInTheDefectColour) {
  TempDir tmp;
  write_meso_run(tmp.path());
  for (const char* colour : {"mode", "stage", "type"}) {
    FrameSpec f;
    const Image im = render_last(tmp, colour, &f);
    // beam 0-1 is horizontal: a thin grey line across it (vertical), not along it
    const Rgb mid = at_midpoint(im, f, 0, 1);
    EXPECT_EQ(mid, kDefect) << colour << ": " << describe(mid);
    const double y = f.py(py0(0)), x = f.px(kD);
    EXPECT_EQ(im.get(static_cast<int>(x), static_cast<int>(y + 0.25 * kD * f.scale)), kDefect) << colour;
    EXPECT_EQ(im.get(static_cast<int>(x + 0.25 * kD * f.scale), static_cast<int>(y)), kMatrixGrey) << colour;
    // thinner than a crack: a third of a crack's width off the line is particle again
    EXPECT_EQ(im.get(static_cast<int>(x + 0.08 * kD * f.scale), static_cast<int>(y)), kMatrixGrey) << colour;
    // the legend has its swatch
    EXPECT_GT(count_px(im, kDefect, f.h - f.footer_h), 0) << colour;
  }
  // and the crack history's panels and legend
  const Image sheet = read_png((tmp.path() / "crack_history.png").string());
  EXPECT_GT(count_px(sheet, kDefect), 0);
}

TEST(RenderMeso, NoDefectsNoPreBrokenSwatch) {
  TempDir tmp;
  write_meso_run(tmp.path(), false);
  FrameSpec f;
  const Image im = render_last(tmp, "mode", &f);
  // none in the drawing area (text, anti-aliased, may pass through any grey)
  EXPECT_EQ(count_px(im, kDefect, f.header_h, f.h - f.footer_h), 0);
  const Rgb mid = at_midpoint(im, f, 0, 1);  // two discs' anti-aliased edges: a light grey
  EXPECT_TRUE(mid.r == mid.g && mid.g == mid.b && mid.r > 150) << describe(mid);
}

TEST(RenderMeso, ReinforcingParticlesInTheAggregateShade) {
  TempDir tmp;
  write_meso_run(tmp.path());
  FrameSpec f;
  const Image im = render_last(tmp, "mode", &f);
  for (int k = 0; k < kNp; ++k) {
    const Rgb c = im.get(static_cast<int>(f.px(px0(k))), static_cast<int>(f.py(py0(k))));
    EXPECT_EQ(c, reinforcing(k) ? kReinforcingGrey : kMatrixGrey) << "particle " << k << ": " << describe(c);
  }
  // the velocity image: the aggregate paler, but still darker than the matrix
  const Image v = read_png((tmp.path() / "frames" / "velocity_0002.png").string());
  const Rgb agg = v.get(static_cast<int>(f.px(px0(8))), static_cast<int>(f.py(py0(8))));
  const Rgb mat = v.get(static_cast<int>(f.px(px0(6))), static_cast<int>(f.py(py0(6))));
  EXPECT_LT(agg.r, mat.r) << describe(agg) << " " << describe(mat);
}

TEST(RenderMeso, TypeColoursGiveTheBeamTypeThatBroke) {
  TempDir tmp;
  write_meso_run(tmp.path());
  FrameSpec f;
  const Image type = render_last(tmp, "type", &f);
  EXPECT_EQ(at_midpoint(type, f, 3, 4), kBondCrack) << describe(at_midpoint(type, f, 3, 4));
  EXPECT_EQ(at_midpoint(type, f, 4, 5), kReinforcingCrack) << describe(at_midpoint(type, f, 4, 5));
  EXPECT_EQ(at_midpoint(type, f, 0, 3), kMatrixCrack) << describe(at_midpoint(type, f, 0, 3));
  const Rgb intact = at_midpoint(type, f, 1, 2);  // the discs' anti-aliased edges meet there: a grey
  EXPECT_TRUE(intact.r == intact.g && intact.g == intact.b) << describe(intact);
  // the legend: a swatch of each type
  for (Rgb c : {kMatrixCrack, kReinforcingCrack, kBondCrack}) EXPECT_GT(count_px(type, c, f.h - f.footer_h), 0) << describe(c);
  // mode colours for the same beams: tension and compression
  const Image mode = render_last(tmp, "mode", &f);
  EXPECT_EQ(at_midpoint(mode, f, 3, 4), kTension);
  EXPECT_EQ(at_midpoint(mode, f, 4, 5), kTension);
  EXPECT_EQ(at_midpoint(mode, f, 0, 3), kCompression);
  EXPECT_EQ(count_px(mode, kBondCrack), 0);
  EXPECT_EQ(count_px(mode, kReinforcingCrack), 0);
  // the crack history in type colours
  render_last(tmp, "type", &f);
  const Image sheet = read_png((tmp.path() / "crack_history.png").string());
  EXPECT_GT(count_px(sheet, kBondCrack), 0);
}

TEST(RenderMeso, CommandLineTakesTypeColours) {
  TempDir tmp;
  write_meso_run(tmp.path());
  EXPECT_EQ(render_cli({tmp.str(), "--frames", "2", "--width", "240", "--crack-colour", "type", "--quiet"}), 0);
  EXPECT_EQ(render_cli({tmp.str(), "--frames", "1", "--width", "240", "--crack-color=type", "--quiet"}), 0);
  testing::internal::CaptureStderr();
  EXPECT_EQ(render_cli({tmp.str(), "--crack-colour", "types"}), 2);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("mode, stage or type"), std::string::npos) << err;
  bp2d::RenderOptions o;
  o.crack_colour = "bond";
  testing::internal::CaptureStderr();
  EXPECT_EQ(bp2d::render_outputs(tmp.str(), o), 2);
  testing::internal::GetCapturedStderr();
}

TEST(RenderMeso, VideoDrawsTheDefects) {
  if (find_on_path("ffmpeg").empty()) GTEST_SKIP() << "ffmpeg not on PATH";
  TempDir tmp;
  write_meso_run(tmp.path());
  bp2d::RenderOptions o;
  o.frames = 0, o.video = true, o.width = 240, o.quiet = true, o.crack_colour = "type";
  ASSERT_EQ(bp2d::render_outputs(tmp.str(), o), 0);
  EXPECT_GT(fs::file_size(tmp.path() / "video.mp4"), 0u);
}

// ---- real runs -------------------------------------------------------------------------------------------

// cases/cube_meso.json, to 0.3 mm, drawn after the run in its own colours (output.crack_colour
// "type"): exit 0, two stages, aggregates and interface cracks in the images
TEST(RenderMeso, RealCubeMesoRunRenders) {
  TempDir tmp;
  const std::string out = (tmp.path() / "run").string();
  const auto r = bp2d::test::cli({std::string(BP2D_SOURCE_DIR) + "/cases/cube_meso.json", "--out", out, "--set",
                                  "loading.max_displacement=3e-4", "--frames", "2", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  int frames = 0;
  for (const auto& e : fs::directory_iterator(fs::path(out) / "frames")) frames += e.path().filename().string().rfind("crack_", 0) == 0;
  EXPECT_EQ(frames, 2);
  const Image sheet = read_png(out + "/crack_history.png");
  EXPECT_GT(count_px(sheet, kReinforcingGrey), 0);  // the aggregates
  EXPECT_GT(count_px(sheet, kBondCrack), 0);        // interface cracks
  EXPECT_GT(count_px(sheet, kMatrixCrack), 0);
  // and again from the command line, in mode colours
  EXPECT_EQ(render_cli({out, "--frames", "2", "--width", "400", "--quiet"}), 0);
}

// cases/concrete_meso.json has 5 % of its bond beams pre-broken: status 3 in every snapshot
TEST(RenderMeso, RealConcreteMesoRunRendersItsDefects) {
  TempDir tmp;
  const std::string out = (tmp.path() / "run").string();
  const auto r = bp2d::test::cli({std::string(BP2D_SOURCE_DIR) + "/cases/concrete_meso.json", "--out", out, "--set",
                                  "loading.max_displacement=1.5e-4", "--frames", "1", "--quiet"});
  ASSERT_EQ(r.code, 0) << r.err;
  const RunData run = load_run(out);
  EXPECT_TRUE(has_defects(load_snapshot(run, 0)));
  const Image sheet = read_png(out + "/crack_history.png");
  EXPECT_GT(count_px(sheet, kDefect), 0);
}
