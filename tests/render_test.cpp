// SPDX-License-Identifier: MIT
// The renderer on small hand-made runs: the test writes model.bin, the snapshots and the CSV
// files itself, byte by byte as docs/outputs.md lays them out, then renders and reads the PNGs.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "engine/io/run_format.h"
#include "render/frame.h"
#include "render/gl_context.h"
#include "render/png_io.h"
#include "render/render.h"
#include "render/render_cli.h"
#include "render/run_files.h"
#include "render/video.h"
#include "tests/test_dir.h"

namespace fs = std::filesystem;
using namespace bp2d::render;

namespace {

// ---- a tiny run: 3 x 3 particles on a square grid, 10 mm apart, 12 beams ----------------------

constexpr double kD = 0.01, kR = 0.005;

struct TinySnap {
  int64_t step = 0;
  double disp = 0, load = 0;
  std::vector<double> vx = std::vector<double>(9, 0.0), vy = std::vector<double>(9, 0.0);
  std::vector<uint8_t> status;  // per beam
};

// particle k at column k % 3, row k / 3
double px0(int k) { return kR + (k % 3) * kD; }
double py0(int k) { return kR + (k / 3) * kD; }

struct TinyRun {
  std::vector<int32_t> bi, bj;
  TinyRun() {
    for (int k = 0; k < 9; ++k) {
      if (k % 3 < 2) bi.push_back(k), bj.push_back(k + 1);
      if (k / 3 < 2) bi.push_back(k), bj.push_back(k + 3);
    }
  }
  int beam(int i, int j) const {
    for (size_t b = 0; b < bi.size(); ++b)
      if (bi[b] == i && bj[b] == j) return static_cast<int>(b);
    return -1;
  }
};

// through engine/io/run_format.h, the writer the engine uses
void write_model(const fs::path& dir, const TinyRun& t) {
  bp2d::run_format::ModelFile m;
  m.thickness = 0.05, m.left = 0, m.right = 3 * kD, m.bottom = 0, m.top = 3 * kD, m.nominal_width = 3 * kD, m.nominal_height = 3 * kD;
  for (int k = 0; k < 9; ++k) m.x0.push_back(px0(k)), m.y0.push_back(py0(k)), m.radius.push_back(kR);
  m.particle_type.assign(9, 0);
  m.beam_i = t.bi, m.beam_j = t.bj;
  m.beam_type.assign(t.bi.size(), 0);
  std::ofstream o(dir / "model.bin", std::ios::binary);
  bp2d::run_format::write_model(o, m);
}

void write_run(const fs::path& dir, const TinyRun& t, const std::vector<TinySnap>& snaps) {
  fs::create_directories(dir / "snapshots");
  // the run marker, as bp2d's run folder (engine/run/run_folder.h) writes it: render takes its lock
  std::ofstream(dir / ".bp2d-run") << "bp2d run folder (written by bp2d 0.1.0); bp2d --overwrite replaces it\n";
  write_model(dir, t);
  std::ofstream index(dir / "snapshots" / "index.csv");
  index << "index,step,time_s,displacement_m,load_N,broken_beams,file\n";
  std::ofstream curve(dir / "curve.csv");
  curve << "step,time_s,displacement_m,load_N,stress_Pa,broken_beams,kinetic_energy_J\n";
  std::ofstream cracks(dir / "cracks.csv");
  cracks << "step,time_s,displacement_m,beam,i,j,x_m,y_m,type,mode,sigma_Pa\n";
  std::vector<uint8_t> seen(t.bi.size(), 0);
  for (size_t s = 0; s < snaps.size(); ++s) {
    const TinySnap& sn = snaps[s];
    char name[64];
    std::snprintf(name, sizeof name, "snap_%04zu.bin", s);
    bp2d::run_format::SnapshotFile f;
    f.step = sn.step, f.time = sn.step * 1e-6, f.platen_displacement = sn.disp, f.load = sn.load;
    f.ux.assign(9, 0.0), f.theta.assign(9, 0.0), f.omega.assign(9, 0.0);
    for (int k = 0; k < 9; ++k) f.uy.push_back(-sn.disp * py0(k) / (3 * kD));
    f.vx = sn.vx, f.vy = sn.vy;
    for (size_t b = 0; b < t.bi.size(); ++b) f.beam_status.push_back(sn.status.empty() ? 0 : sn.status[b]);
    {
      std::ofstream o(dir / "snapshots" / name, std::ios::binary);
      bp2d::run_format::write_snapshot(o, f);
    }
    int broken = 0;
    for (size_t b = 0; b < t.bi.size(); ++b) {
      const uint8_t st = f.beam_status[b];
      broken += st != 0;
      if (st && !seen[b]) {
        seen[b] = 1;
        const int i = t.bi[b], j = t.bj[b];
        cracks << sn.step << ',' << sn.step * 1e-6 << ',' << sn.disp << ',' << b << ',' << i << ',' << j << ','
               << 0.5 * (px0(i) + px0(j)) << ',' << 0.5 * (py0(i) + py0(j)) << ",matrix,"
               << (st == 2 ? "compression" : "tension") << ",3e7\n";
      }
    }
    index << s << ',' << sn.step << ',' << sn.step * 1e-6 << ',' << sn.disp << ',' << sn.load << ',' << broken
          << ",snapshots/" << name << '\n';
    curve << sn.step << ',' << sn.step * 1e-6 << ',' << sn.disp << ',' << sn.load << ',' << sn.load / 0.0015 << ','
          << broken << ",0\n";
  }
  std::ofstream(dir / "summary.json") << "{\n  \"case\": \"tiny\",\n  \"status\": \"completed\"\n}\n";
}

// a fresh folder for each test
struct TempDir : bp2d::test::TestDir {
  TempDir() : TestDir("bp2d_render") {}
};

// three snapshots: at rest; one beam (3-4, middle row, left) broken in tension; and
// beam 4-7 broken in compression as well
std::vector<TinySnap> three_snaps(const TinyRun& t) {
  std::vector<TinySnap> s(3);
  for (int k = 0; k < 3; ++k) {
    s[k].step = 100 * k, s[k].disp = 1e-5 * k, s[k].load = 1000.0 * k;
    s[k].status.assign(t.bi.size(), 0);
  }
  s[1].status[t.beam(3, 4)] = 1;
  s[2].status[t.beam(3, 4)] = 1;
  s[2].status[t.beam(4, 7)] = 2;
  return s;
}

bool reddish(Rgb c) { return c.r > 150 && c.g < 110 && c.b < 110; }
bool bluish(Rgb c) { return c.b > 150 && c.r < 110; }
bool greyish(Rgb c) { return std::abs(c.r - c.g) < 20 && std::abs(c.g - c.b) < 20; }

std::string describe(Rgb c) {
  return "(" + std::to_string(c.r) + ", " + std::to_string(c.g) + ", " + std::to_string(c.b) + ")";
}

std::vector<char> bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int cli(std::vector<std::string> args) {
  args.insert(args.begin(), {"bp2d", "render"});
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  return bp2d::render_main(static_cast<int>(argv.size()), argv.data());
}

// the layout render_outputs used for the stage frames drawn from `snapshots` (positions)
FrameSpec layout_of(const std::string& dir, const std::vector<size_t>& snapshots, int w, int h, FrameKind kind,
                    const bp2d::RenderOptions& o = {}) {
  const RunData run = load_run(dir);
  std::vector<RunSnapshot> snaps;
  for (size_t k : snapshots) snaps.push_back(load_snapshot(run, k));
  std::vector<const RunSnapshot*> ptrs;
  for (const RunSnapshot& s : snaps) ptrs.push_back(&s);
  FrameStyle st;
  st.magnification = o.magnification;
  st.stage_colours = o.crack_colour == "stage";
  return plan_frame(run, world_box(run, ptrs, o.magnification), w, h, kind, st, true, true);
}

}  // namespace

// ---- crack images -------------------------------------------------------------------------------

TEST(RenderCrack, SizeBackgroundAndCrackPixels) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  bp2d::RenderOptions o;
  o.frames = 1;  // the last snapshot
  o.width = 300, o.height = 420, o.quiet = true;
  ASSERT_EQ(bp2d::render_outputs(tmp.str(), o), 0);

  PngInfo info;
  const Image im = read_png((tmp.path() / "frames" / "crack_0002.png").string(), &info);
  EXPECT_EQ(info.width, 300);
  EXPECT_EQ(info.height, 420);
  EXPECT_EQ(info.channels, 3);
  EXPECT_EQ(info.bit_depth, 8);
  EXPECT_EQ(im.get(1, 1), kWhite);  // background
  EXPECT_EQ(im.get(im.w - 2, im.h / 2), kWhite);

  const FrameSpec f = layout_of(tmp.str(), {2}, 300, 420, FrameKind::crack);
  // broken 3-4 (tension, horizontal beam): its midpoint is red
  const double d = 1e-5 * 2, ymid = 1.5 * kD - d * 1.5 * kD / (3 * kD);
  const Rgb tension = im.get(static_cast<int>(f.px(kD)), static_cast<int>(f.py(ymid)));
  EXPECT_TRUE(reddish(tension)) << describe(tension);
  // the crack runs across the beam (vertically here), not along it
  const Rgb across = im.get(static_cast<int>(f.px(kD)), static_cast<int>(f.py(ymid) + 0.25 * kD * f.scale));
  EXPECT_TRUE(reddish(across)) << describe(across);
  const Rgb along = im.get(static_cast<int>(f.px(kD) + 0.25 * kD * f.scale), static_cast<int>(f.py(ymid)));
  EXPECT_FALSE(reddish(along)) << describe(along);
  // broken 4-7 in compression: blue at its midpoint
  const double y47 = 2 * kD - d * 2 * kD / (3 * kD);
  const Rgb comp = im.get(static_cast<int>(f.px(1.5 * kD)), static_cast<int>(f.py(y47)));
  EXPECT_TRUE(bluish(comp)) << describe(comp);
  // intact 4-5: no crack colour at its midpoint
  const Rgb intact = im.get(static_cast<int>(f.px(2 * kD)), static_cast<int>(f.py(ymid)));
  EXPECT_TRUE(greyish(intact)) << describe(intact);
  // a particle centre is matrix grey
  EXPECT_EQ(im.get(static_cast<int>(f.px(px0(0))), static_cast<int>(f.py(py0(0) - d * py0(0) / (3 * kD)))), kMatrixGrey);
  // the platens: dark bars above and below the specimen
  const Rgb top = im.get(static_cast<int>(f.px(1.5 * kD)), static_cast<int>(f.py(3 * kD - d) - 2));
  const Rgb bottom = im.get(static_cast<int>(f.px(1.5 * kD)), static_cast<int>(f.py(0) + 2));
  EXPECT_EQ(top, kPlaten);
  EXPECT_EQ(bottom, kPlaten);
}

TEST(RenderCrack, NoCrackBeforeAnyBeamBreaks) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  bp2d::RenderOptions o;
  o.at_displacements_m = {0};
  o.width = 300, o.height = 420, o.quiet = true, o.velocity = false;
  ASSERT_EQ(bp2d::render_outputs(tmp.str(), o), 0);
  const Image im = read_png((tmp.path() / "frames" / "crack_0000.png").string());
  const FrameSpec fc = layout_of(tmp.str(), {0}, 300, 420, FrameKind::crack);
  // no pixel of the drawing area has a crack colour
  int coloured = 0;
  for (int y = static_cast<int>(fc.py(3 * kD)); y < static_cast<int>(fc.py(0)); ++y)
    for (int x = static_cast<int>(fc.px(0)); x < static_cast<int>(fc.px(3 * kD)); ++x)
      coloured += reddish(im.get(x, y)) || bluish(im.get(x, y));
  EXPECT_EQ(coloured, 0);
  EXPECT_FALSE(fs::exists(tmp.path() / "frames" / "velocity_0000.png"));
}

TEST(RenderCrack, StageColoursComeFromTheRamp) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  bp2d::RenderOptions o;
  o.frames = 1, o.width = 300, o.height = 420, o.quiet = true, o.crack_colour = "stage";
  ASSERT_EQ(bp2d::render_outputs(tmp.str(), o), 0);
  const Image im = read_png((tmp.path() / "frames" / "crack_0002.png").string());
  const FrameSpec f = layout_of(tmp.str(), {2}, 300, 420, FrameKind::crack, o);
  const double d = 2e-5;
  // beam 3-4 broke at step 100, the first break: the ramp's start (dark blue); 4-7 at step 200,
  // the last step: the ramp's end (orange)
  const Rgb first = im.get(static_cast<int>(f.px(kD)), static_cast<int>(f.py(1.5 * kD - d * 0.5)));
  const Rgb last = im.get(static_cast<int>(f.px(1.5 * kD)), static_cast<int>(f.py(2 * kD - d * 2.0 / 3)));
  EXPECT_EQ(first, stage_ramp(0)) << describe(first);
  EXPECT_EQ(last, stage_ramp(1)) << describe(last);
}

TEST(RenderCrack, TriangleDiscsMatchPointSprites) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  const RunData run = load_run(tmp.str());
  const RunSnapshot s = load_snapshot(run, 2);
  const FrameSpec f = plan_frame(run, world_box(run, {&s}, 1), 240, 0, FrameKind::crack, {}, true, true);
  GlContext gl;
  const Image sprites = draw_frame(gl, run, s, 2, "(a)", f, FrameKind::crack, {});
  gl.force_triangle_discs(true);
  const Image tris = draw_frame(gl, run, s, 2, "(a)", f, FrameKind::crack, {});
  ASSERT_EQ(sprites.w, tris.w);
  ASSERT_EQ(sprites.h, tris.h);
  int differ = 0;
  for (int y = 0; y < f.h; ++y)
    for (int x = 0; x < f.w; ++x) {
      const Rgb a = sprites.get(x, y), b = tris.get(x, y);
      differ += std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b) > 90;
    }
  // only disc edges may differ (polygon versus circle)
  EXPECT_LT(differ, f.w * f.h / 100);
  for (int k = 0; k < 9; ++k) {
    const int x = static_cast<int>(f.px(px0(k))), y = static_cast<int>(f.py(py0(k) - 2e-5 * py0(k) / (3 * kD)));
    EXPECT_EQ(tris.get(x, y), kMatrixGrey);
  }
}

// ---- velocity images ----------------------------------------------------------------------------

TEST(RenderVelocity, ArrowPointsTheWayTheParticleMoves) {
  TempDir tmp;
  const TinyRun t;
  std::vector<TinySnap> s(2);
  s[0].status.assign(t.bi.size(), 0), s[1].status.assign(t.bi.size(), 0);
  s[1].step = 100, s[1].disp = 1e-5, s[1].load = 500;
  s[0].vx[4] = 0.5;   // the centre particle moves right in snapshot 0 ...
  s[1].vx[4] = -0.5;  // ... and left in snapshot 1
  write_run(tmp.path(), t, s);
  bp2d::RenderOptions o;
  o.at_displacements_m = {0, 1e-5};
  o.width = 300, o.height = 420, o.quiet = true;
  ASSERT_EQ(bp2d::render_outputs(tmp.str(), o), 0);
  const FrameSpec f = layout_of(tmp.str(), {0, 1}, 300, 420, FrameKind::velocity);
  const double arrow = 0.9 * kD * f.scale;  // the fastest particle's arrow: 0.9 particle spacings
  for (int k = 0; k < 2; ++k) {
    const Image im = read_png((tmp.path() / "frames" / ("velocity_000" + std::to_string(k) + ".png")).string());
    const double cx = f.px(px0(4)), cy = f.py(py0(4) - s[k].disp * py0(4) / (3 * kD));
    const double ahead = k == 0 ? 1 : -1;
    const Rgb front = im.get(static_cast<int>(cx + ahead * 0.5 * arrow), static_cast<int>(cy));
    const Rgb tip = im.get(static_cast<int>(cx + ahead * 0.85 * arrow), static_cast<int>(cy));
    const Rgb behind = im.get(static_cast<int>(cx - ahead * 0.5 * arrow), static_cast<int>(cy));
    const Rgb want = k == 0 ? kRightward : kLeftward;
    EXPECT_EQ(front, want) << "snapshot " << k << ": " << describe(front);
    EXPECT_EQ(tip, want) << "snapshot " << k << ": " << describe(tip);
    EXPECT_TRUE(greyish(behind)) << "snapshot " << k << ": " << describe(behind);
    // still particles have no arrow: their centres are pale grey
    const Rgb still = im.get(static_cast<int>(f.px(px0(0))), static_cast<int>(f.py(py0(0) - s[k].disp * py0(0) / (3 * kD))));
    EXPECT_TRUE(greyish(still)) << describe(still);
  }
}

TEST(RenderVelocity, FullVelocityArrowPointsUp) {
  TempDir tmp;
  const TinyRun t;
  std::vector<TinySnap> s(1);
  s[0].status.assign(t.bi.size(), 0);
  s[0].vy[4] = 0.3;  // straight up: vx = 0 draws nothing, (vx, vy) an upward arrow
  write_run(tmp.path(), t, s);
  bp2d::RenderOptions o;
  o.frames = 1, o.width = 300, o.height = 420, o.quiet = true, o.full_velocity = true;
  ASSERT_EQ(bp2d::render_outputs(tmp.str(), o), 0);
  const Image im = read_png((tmp.path() / "frames" / "velocity_0000.png").string());
  const FrameSpec f = layout_of(tmp.str(), {0}, 300, 420, FrameKind::velocity);
  const double cx = f.px(px0(4)), cy = f.py(py0(4)), arrow = 0.9 * kD * f.scale;
  EXPECT_EQ(im.get(static_cast<int>(cx), static_cast<int>(cy - 0.5 * arrow)), kRightward);  // vx = 0 counts as >= 0
  EXPECT_TRUE(greyish(im.get(static_cast<int>(cx), static_cast<int>(cy + 0.5 * arrow))));
}

// ---- the other images, determinism, the CLI ---------------------------------------------------

TEST(RenderOutputs, WritesEveryImageAndTheSameBytesTwice) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path() / "a", t, three_snaps(t));
  write_run(tmp.path() / "b", t, three_snaps(t));
  bp2d::RenderOptions o;
  o.frames = 2, o.width = 320, o.quiet = true;
  ASSERT_EQ(bp2d::render_outputs((tmp.path() / "a").string(), o), 0);
  ASSERT_EQ(bp2d::render_outputs((tmp.path() / "b").string(), o), 0);
  for (const char* f : {"curve.png", "crack_history.png", "frames/crack_0001.png", "frames/crack_0002.png",
                        "frames/velocity_0001.png", "frames/velocity_0002.png"}) {
    ASSERT_TRUE(fs::exists(tmp.path() / "a" / f)) << f;
    PngInfo info;
    read_png((tmp.path() / "a" / f).string(), &info);
    EXPECT_EQ(info.channels, 3) << f;
    EXPECT_EQ(bytes(tmp.path() / "a" / f), bytes(tmp.path() / "b" / f)) << f << " differs between two renders";
  }
  PngInfo curve;
  read_png((tmp.path() / "a" / "curve.png").string(), &curve);
  EXPECT_EQ(curve.width, 480);  // never narrower than 480
  EXPECT_EQ(curve.height, 298);
  PngInfo crack, vel;
  read_png((tmp.path() / "a" / "frames" / "crack_0001.png").string(), &crack);
  read_png((tmp.path() / "a" / "frames" / "velocity_0001.png").string(), &vel);
  EXPECT_EQ(crack.width, 320);
  EXPECT_EQ(crack.height, vel.height);  // a stage's two images share a size
  EXPECT_GT(crack.height, crack.width);  // the specimen's aspect (square) plus header and legend
}

TEST(RenderOutputs, NoStagesMeansNoGlContext) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  const int before = gl_contexts_created();
  EXPECT_EQ(cli({tmp.str(), "--frames", "0", "--quiet"}), 0);
  EXPECT_EQ(gl_contexts_created(), before);
  EXPECT_TRUE(fs::exists(tmp.path() / "curve.png"));
  EXPECT_FALSE(fs::exists(tmp.path() / "frames"));
  EXPECT_FALSE(fs::exists(tmp.path() / "crack_history.png"));
  // and a render with images makes exactly one
  EXPECT_EQ(cli({tmp.str(), "--frames", "1", "--quiet"}), 0);
  EXPECT_EQ(gl_contexts_created(), before + 1);
}

TEST(RenderOutputs, StagesAreTheSnapshotsNearestToEvenDisplacements) {
  std::vector<SnapshotEntry> idx;
  for (int k = 0; k <= 10; ++k) idx.push_back({k, 100 * k, 0.0, 1e-5 * k, 0.0, 0, ""});
  std::vector<std::string> notes;
  EXPECT_EQ(choose_stages(idx, 5, {}, &notes), (std::vector<size_t>{2, 4, 6, 8, 10}));
  EXPECT_EQ(choose_stages(idx, 2, {}, &notes), (std::vector<size_t>{5, 10}));
  EXPECT_EQ(choose_stages(idx, 0, {3.1e-5, 0.0}, &notes), (std::vector<size_t>{0, 3}));
  EXPECT_TRUE(notes.empty());
  EXPECT_EQ(choose_stages(idx, 0, {1e-3}, &notes), (std::vector<size_t>{10}));
  EXPECT_EQ(notes.size(), 1u);  // beyond the run's end
  notes.clear();
  EXPECT_EQ(choose_stages(idx, 40, {}, &notes).size(), 11u);  // 0.25, 0.5, ... x 1e-5: only 11 distinct snapshots
  EXPECT_EQ(notes.size(), 1u);
}

TEST(RenderCli, BadArgumentsAndFoldersGiveExit2AndOneLine) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path() / "run", t, three_snaps(t));
  fs::create_directories(tmp.path() / "empty");
  const std::string run = (tmp.path() / "run").string();
  const std::vector<std::vector<std::string>> bad = {
      {},
      {run, "--frames", "x"},
      {run, "--frames", "-1"},
      {run, "--width", "10"},
      {run, "--magnify", "0"},
      {run, "--crack-colour", "rainbow"},
      {run, "--at", "0.1,abc"},
      {run, "--fps", "0"},
      {run, "--bogus"},
      {run, run},
      {(tmp.path() / "empty").string()},
      {(tmp.path() / "missing").string()},
  };
  for (const auto& args : bad) {
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    const int rc = cli(args);
    const std::string err = testing::internal::GetCapturedStderr();
    testing::internal::GetCapturedStdout();
    std::string joined;
    for (const std::string& a : args) joined += " " + a;
    EXPECT_EQ(rc, 2) << joined;
    EXPECT_EQ(err.rfind("bp2d: error: ", 0), 0u) << joined << ": " << err;
    EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << joined << ": " << err;
  }
  testing::internal::CaptureStdout();
  EXPECT_EQ(cli({"--help"}), 0);
  EXPECT_NE(testing::internal::GetCapturedStdout().find("usage: bp2d render OUTDIR"), std::string::npos);
  // a damaged file is not bad input: exit 1
  std::ofstream(tmp.path() / "run" / "snapshots" / "snap_0001.bin", std::ios::trunc) << "BP2DSNP1";
  testing::internal::CaptureStderr();
  EXPECT_EQ(cli({run, "--at", "0.01", "--quiet"}), 1);  // 0.01 mm: snapshot 1
  EXPECT_NE(testing::internal::GetCapturedStderr().find("truncated"), std::string::npos);
}

TEST(RenderCli, ReportsWhatItWrote) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  testing::internal::CaptureStdout();
  EXPECT_EQ(cli({tmp.str(), "--frames", "2", "--width", "200", "--no-velocity", "--crack-colour=stage", "--magnify", "5"}), 0);
  const std::string out = testing::internal::GetCapturedStdout();
  EXPECT_NE(out.find("crack_history.png"), std::string::npos) << out;
  EXPECT_NE(out.find("(a)"), std::string::npos) << out;
  EXPECT_FALSE(fs::exists(tmp.path() / "frames" / "velocity_0001.png"));
  EXPECT_TRUE(fs::exists(tmp.path() / "frames" / "crack_0001.png"));
}

// ---- video --------------------------------------------------------------------------------------

TEST(RenderVideo, EverySnapshotIsAFrame) {
  if (find_on_path("ffmpeg").empty() || find_on_path("ffprobe").empty()) GTEST_SKIP() << "ffmpeg/ffprobe not on PATH";
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  bp2d::RenderOptions o;
  o.frames = 0, o.video = true, o.width = 241, o.quiet = true;  // odd width: padded to even for H.264
  o.video_seconds = 0;  // one frame a snapshot (by default each is held for several)
  ASSERT_EQ(bp2d::render_outputs(tmp.str(), o), 0);
  const fs::path video = tmp.path() / "video.mp4";
  ASSERT_TRUE(fs::exists(video));
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,codec_name "
                          "-of default=noprint_wrappers=1 '" + video.string() + "'";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string out;
  char buf[256];
  while (fgets(buf, sizeof buf, p)) out += buf;
  EXPECT_EQ(pclose(p), 0);
  EXPECT_NE(out.find("codec_name=h264"), std::string::npos) << out;
  EXPECT_NE(out.find("nb_read_frames=3"), std::string::npos) << out;
}

TEST(RenderVideo, WithoutFfmpegWarnsAndSucceeds) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path() / "run", t, three_snaps(t));
  fs::create_directories(tmp.path() / "bin");  // a PATH with no ffmpeg in it
  const char* old = std::getenv("PATH");
  const std::string saved = old ? old : "";
  setenv("PATH", (tmp.path() / "bin").c_str(), 1);
  testing::internal::CaptureStderr();
  bp2d::RenderOptions o;
  o.frames = 1, o.video = true, o.width = 200, o.quiet = true;
  const int rc = bp2d::render_outputs((tmp.path() / "run").string(), o);
  const std::string err = testing::internal::GetCapturedStderr();
  setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(rc, 0);
  EXPECT_EQ(err.rfind("bp2d: warning: ffmpeg not found on PATH", 0), 0u) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
  EXPECT_FALSE(fs::exists(tmp.path() / "run" / "video.mp4"));
  EXPECT_TRUE(fs::exists(tmp.path() / "run" / "frames" / "crack_0002.png"));
  EXPECT_TRUE(fs::exists(tmp.path() / "run" / "crack_history.png"));
}

// ---- readers ------------------------------------------------------------------------------------

TEST(RunFiles, ReadsTheDocumentedLayout) {
  TempDir tmp;
  const TinyRun t;
  write_run(tmp.path(), t, three_snaps(t));
  const RunData run = load_run(tmp.str());
  EXPECT_EQ(run.name, "tiny");
  ASSERT_EQ(run.model.np(), 9u);
  EXPECT_EQ(run.model.nb(), 12u);
  EXPECT_DOUBLE_EQ(run.model.x0[5], px0(5));
  EXPECT_DOUBLE_EQ(run.model.top, 3 * kD);
  ASSERT_EQ(run.snapshots.size(), 3u);
  EXPECT_EQ(run.snapshots[2].step, 200);
  EXPECT_EQ(run.curve.size(), 3u);
  ASSERT_EQ(run.cracks.size(), 2u);
  EXPECT_EQ(run.cracks[1].mode, "compression");
  EXPECT_EQ(run.break_step[t.beam(3, 4)], 100);
  EXPECT_EQ(run.break_step[t.beam(4, 7)], 200);
  EXPECT_EQ(run.break_step[t.beam(0, 1)], -1);
  const RunSnapshot s = load_snapshot(run, 2);
  EXPECT_EQ(s.beam_status[t.beam(4, 7)], 2);
  EXPECT_DOUBLE_EQ(s.platen_displacement, 2e-5);
  // a model.bin of another kind is not a run
  std::ofstream(tmp.path() / "model.bin", std::ios::trunc) << "NOTAMODEL";
  EXPECT_THROW(load_run(tmp.str()), NotARunError);
}
