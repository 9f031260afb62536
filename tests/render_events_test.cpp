// SPDX-License-Identifier: MIT
// The renderer's acoustic emission (render/magnitude_plot.cpp, the events on the crack frames in
// render/frame.cpp): magnitude_frequency.png of the shipped cube's events with its
// Gutenberg-Richter line, the empty-but-valid plot of a run without events, no line under 10
// events; events drawn as circles only when asked (render --events, output.events_on_frames), only
// those up to the frame's step, and frames byte-identical to a render without events.csv when off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/frame.h"
#include "render/magnitude_plot.h"
#include "render/png_io.h"
#include "render/render.h"
#include "render/render_cli.h"
#include "render/run_files.h"
#include "tests/cli_runner.h"
#include "tests/test_dir.h"

namespace fs = std::filesystem;
using namespace bp2d::render;

namespace {

constexpr Rgb kPointBlue{31, 78, 160}, kFitRed{214, 39, 40};

int count_px(const Image& im, Rgb c) {
  int n = 0;
  for (int y = 0; y < im.h; ++y)
    for (int x = 0; x < im.w; ++x) n += im.get(x, y) == c;
  return n;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int render_cli(std::vector<std::string> args) {
  args.insert(args.begin(), {"bp2d", "render"});
  std::vector<const char*> argv;
  for (const std::string& a : args) argv.push_back(a.c_str());
  return bp2d::render_main(static_cast<int>(argv.size()), argv.data());
}

// the shipped cube without images (about a second)
std::string run_cube(const bp2d::test::TestDir& dir, const std::string& name, std::vector<std::string> sets = {}) {
  const std::string out = (dir.path() / name).string();
  std::vector<std::string> args = {std::string(BP2D_SOURCE_DIR) + "/cases/cube.json", "--out", out, "--quiet", "--set",
                                   "output.frames=0"};
  for (const std::string& s : sets) args.push_back("--set"), args.push_back(s);
  const bp2d::test::CliRun r = bp2d::test::cli(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return out;
}

}  // namespace

// magnitude_frequency.png of the cube: the points, the fitted line, and Aki's b the summary has
TEST(RenderEvents, MagnitudePlotOfTheCube) {
  bp2d::test::TestDir dir("render_events");
  const std::string out = run_cube(dir, "cube");
  bp2d::RenderOptions o;
  o.frames = 0, o.quiet = true;
  ASSERT_EQ(bp2d::render_outputs(out, o), 0);
  PngInfo info;
  const Image im = read_png(out + "/magnitude_frequency.png", &info);
  EXPECT_EQ(info.width, 1000);
  EXPECT_EQ(info.height, 750);
  EXPECT_GT(count_px(im, kPointBlue), 100);
  EXPECT_GT(count_px(im, kFitRed), 100);
  bool missing = true;
  std::vector<double> mw;
  for (const EventRow& e : read_events(out, &missing)) mw.push_back(e.moment_magnitude);
  ASSERT_FALSE(missing);
  const nlohmann::json s = nlohmann::json::parse(read_text(fs::path(out) / "summary.json"));
  EXPECT_EQ(static_cast<int>(mw.size()), s["events"].get<int>());
  EXPECT_NEAR(bp2d::b_value(mw), s["b_value"].get<double>(), 1e-12);
}

// a run that ends before its first break: events.csv has its header only, and the plot is the
// frame and a line saying there are no events (and no point, no line)
TEST(RenderEvents, NoEventsGivesAnEmptyButValidPlot) {
  bp2d::test::TestDir dir("render_events");
  const std::string out = run_cube(dir, "early", {"loading.max_displacement=5e-5"});
  bool missing = true;
  EXPECT_TRUE(read_events(out, &missing).empty());
  EXPECT_FALSE(missing);
  ASSERT_EQ(render_cli({out, "--frames", "0", "--quiet"}), 0);
  PngInfo info;
  const Image im = read_png(out + "/magnitude_frequency.png", &info);
  EXPECT_EQ(info.width, 1000);
  EXPECT_EQ(count_px(im, kPointBlue), 0);
  EXPECT_EQ(count_px(im, kFitRed), 0);
  // the message: ink in the middle band of the plot
  int ink = 0;
  for (int y = im.h / 2 - 20; y < im.h / 2 + 10; ++y)
    for (int x = im.w / 4; x < 3 * im.w / 4; ++x) ink += im.get(x, y).r < 100;
  EXPECT_GT(ink, 50);
}

// under 10 events there is no b-value: the points, no line
TEST(RenderEvents, FewEventsHaveNoLine) {
  const Image few = draw_magnitude_plot("few", {-6.0, -5.5, -5.2, -5.0, -4.9}, 600);
  EXPECT_EQ(few.w, 600);
  EXPECT_GT(count_px(few, kPointBlue), 0);
  EXPECT_EQ(count_px(few, kFitRed), 0);
  EXPECT_EQ(bp2d::b_value({-6.0, -5.5, -5.2, -5.0, -4.9}), 0.0);
  std::vector<double> many;
  for (int k = 0; k < 20; ++k) many.push_back(-6.0 + 0.1 * k);
  EXPECT_GT(count_px(draw_magnitude_plot("many", many, 600), kFitRed), 0);
}

// The events on the frames: off, the frames do not depend on events.csv (byte for byte as with no
// events.csv); on, circles where the events are, none on a frame before the first break
TEST(RenderEvents, CirclesOnlyWhenAskedAndOnlyUpToTheFrame) {
  bp2d::test::TestDir dir("render_events");
  const std::string out = run_cube(dir, "cube");
  const std::string bare = (dir.path() / "bare").string();
  fs::copy(out, bare, fs::copy_options::recursive);
  fs::remove(fs::path(bare) / "events.csv");
  fs::remove(fs::path(bare) / "manifest.json");  // a run of a bp2d before events.csv had no manifest either
  // the snapshot at 0.05 mm (step 1000) is before the first break; 0.6 mm is after the last
  // event (their numbers: the run adds snapshots at the load's marks, docs/outputs.md)
  const RunData run = load_run(out);
  auto frame_at = [&](double mm) {
    std::vector<std::string> notes;
    char name[64];
    std::snprintf(name, sizeof name, "frames/crack_%04d.png", run.snapshots[choose_stages(run.snapshots, 0, {mm * 1e-3}, &notes)[0]].index);
    return std::string(name);
  };
  const std::string early = frame_at(0.05), late_png = frame_at(0.6);
  for (const std::string& d : {out, bare}) ASSERT_EQ(render_cli({d, "--at", "0.05,0.6", "--no-velocity", "--quiet"}), 0);
  for (const std::string& f : {early, late_png, std::string("crack_history.png")})
    EXPECT_EQ(read_text(fs::path(out) / f), read_text(fs::path(bare) / f)) << f;
  EXPECT_EQ(count_px(read_png(out + "/" + late_png), kEventRing), 0);

  ASSERT_EQ(render_cli({out, "--at", "0.05,0.6", "--no-velocity", "--events", "--quiet"}), 0);
  EXPECT_EQ(count_px(read_png(out + "/" + early), kEventRing), 0);
  const Image late = read_png(out + "/" + late_png);
  EXPECT_GT(count_px(late, kEventRing), 1000);
  // every ring pixel lies on a circle of at most 2 diameters across about an event's centroid
  bool missing = true;
  const std::vector<EventRow> events = read_events(out, &missing);
  ASSERT_FALSE(events.empty());
  std::vector<std::string> notes;
  const std::vector<size_t> two = choose_stages(run.snapshots, 0, {0.05e-3, 0.6e-3}, &notes);
  const RunSnapshot s1 = load_snapshot(run, two[0]), s12 = load_snapshot(run, two[1]);
  const FrameSpec f = plan_frame(run, world_box(run, {&s1, &s12}, 1), 1000, 0, FrameKind::crack, FrameStyle{}, true, true);
  ASSERT_EQ(f.h, late.h);
  const double d = run.diameter * f.scale;
  int stray = 0;
  for (int y = 0; y < late.h; ++y)
    for (int x = 0; x < late.w; ++x) {
      if (late.get(x, y) != kEventRing) continue;
      double nearest = INFINITY;
      for (const EventRow& e : events) nearest = std::min(nearest, std::hypot(x + 0.5 - f.px(e.x), y + 0.5 - f.py(e.y)));
      stray += nearest > 1.0 * d + 0.06 * d;
    }
  EXPECT_EQ(stray, 0);
  EXPECT_NE(read_text(fs::path(out) / late_png), read_text(fs::path(bare) / late_png));
  // --events and no events.csv: a warning, and the frames as without the option
  testing::internal::CaptureStderr();
  EXPECT_EQ(render_cli({bare, "--at", "0.6", "--no-velocity", "--events", "--quiet"}), 0);
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("events.csv not found"), std::string::npos) << err;
  EXPECT_EQ(render_cli({bare, "--events=1"}), 2);
}

// output.events_on_frames: the run's own render draws them; off by default
TEST(RenderEvents, CaseKeyDrawsThemAfterTheRun) {
  bp2d::test::TestDir dir("render_events");
  const std::string on = run_cube(dir, "on", {"output.frames=1", "output.events_on_frames=true"});
  const std::string off = run_cube(dir, "off", {"output.frames=1"});
  // the one stage is the last snapshot
  const std::string last = "/frames/crack_" + [&] {
    char n[16];
    std::snprintf(n, sizeof n, "%04d", load_run(on).snapshots.back().index);
    return std::string(n);
  }() + ".png";
  EXPECT_GT(count_px(read_png(on + last), kEventRing), 1000);
  EXPECT_EQ(count_px(read_png(off + last), kEventRing), 0);
  EXPECT_TRUE(fs::exists(fs::path(off) / "magnitude_frequency.png"));
  const nlohmann::json c = nlohmann::json::parse(read_text(fs::path(on) / "case.json"));
  EXPECT_EQ(c["output"]["events_on_frames"], true);
  const bp2d::test::CliRun bad = bp2d::test::cli({std::string(BP2D_SOURCE_DIR) + "/cases/cube.json", "--out",
                                                  (dir.path() / "bad").string(), "--set", "output.events_on_frames=3"});
  EXPECT_EQ(bad.code, 2);
  EXPECT_NE(bad.err.find("output.events_on_frames"), std::string::npos) << bad.err;
}
