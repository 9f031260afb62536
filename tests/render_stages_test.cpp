// SPDX-License-Identifier: MIT
// Tests for the stages render/frame.cpp picks from the curve (choose_curve_stages) and the
// snapshots the engine adds at the load's marks (engine/run/run.cpp, RunRecord::LoadMarks), the
// velocity arrows' robust scale (arrow_scale), and the video's default length (render/render.cpp),
// on the shipped tension and cube cases.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "render/frame.h"
#include "render/render.h"
#include "render/run_files.h"
#include "render/video.h"
#include "tests/cli_runner.h"
#include "tests/test_dir.h"

namespace fs = std::filesystem;
using namespace bp2d::render;

namespace {

std::string run_case(const bp2d::test::TestDir& dir, const std::string& name, std::vector<std::string> sets = {}) {
  const std::string out = (dir.path() / name).string();
  std::vector<std::string> args = {std::string(BP2D_SOURCE_DIR) + "/cases/" + name + ".json", "--out", out, "--quiet",
                                   "--set", "output.frames=0"};
  for (const std::string& s : sets) args.push_back("--set"), args.push_back(s);
  const bp2d::test::CliRun r = bp2d::test::cli(args);
  EXPECT_EQ(r.code, 0) << r.err;
  return out;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

}  // namespace

// Before: four stages evenly over the displacement, all four past the tension crack (it forms
// between 0.008 and 0.010 mm), the cube's first already past its peak. Now one before the peak
// and one at it, from snapshots the run wrote at the load's marks.
TEST(RenderStages, DefaultStagesStraddleTheFailurePeak) {
  bp2d::test::TestDir dir("render_stages");
  for (const char* name : {"tension", "cube"}) {
    const std::string out = run_case(dir, name);
    const RunData run = load_run(out);
    const nlohmann::json s = nlohmann::json::parse(read_text(out + "/summary.json"));
    // the marks add snapshots beside output.snapshots + 1 evenly spaced ones; index.csv as before
    const int evenly = nlohmann::json::parse(read_text(out + "/case.json"))["output"]["snapshots"].get<int>();
    EXPECT_GT(static_cast<int>(run.snapshots.size()), evenly + 1) << name;
    EXPECT_EQ(read_text(out + "/snapshots/index.csv").rfind("index,step,time_s,displacement_m,load_N,broken_beams,file\n", 0), 0u);
    const int fp = failure_peak_row(run.curve);
    ASSERT_GE(fp, 0) << name;
    const CurveRow& peak = run.curve[fp];
    EXPECT_NEAR(peak.load, s["failure_peak_load_N"].get<double>(), 1e-9 * peak.load) << name;
    std::vector<std::string> names;
    const std::vector<size_t> st = choose_curve_stages(run.snapshots, run.curve, 4, &names);
    ASSERT_EQ(st.size(), 4u) << name;
    const SnapshotEntry &a = run.snapshots[st[0]], &b = run.snapshots[st[1]];
    EXPECT_EQ(names[0], "before the peak");
    EXPECT_LT(a.step, peak.step) << name;
    EXPECT_GT(a.load, 0.5 * peak.load) << name;  // a rise mark lies between 0.64 and 0.8 of it
    EXPECT_LE(a.load, 0.8 * peak.load) << name;
    EXPECT_EQ(names[1], "at the peak");
    // at the peak: the snapshot nearest it (a brittle tension specimen has lost a quarter of its
    // load a few steps past it), not one far into the softening
    EXPECT_GE(b.load, 0.5 * peak.load) << name;
    EXPECT_LE(std::abs(b.displacement - peak.displacement), 0.15 * peak.displacement + 1e-9) << name;
    EXPECT_EQ(names[2], "softening");
    EXPECT_GT(run.snapshots[st[2]].step, peak.step) << name;
    EXPECT_EQ(st.back(), run.snapshots.size() - 1);
    // --at still picks by displacement
    std::vector<std::string> notes;
    const size_t last = choose_stages(run.snapshots, 0, {run.snapshots.back().displacement}, &notes).back();
    EXPECT_EQ(run.snapshots[last].displacement, run.snapshots.back().displacement);
  }
}

// The velocity arrows' scale is the 95th percentile: one particle 100 x faster no longer shrinks
// the rest to dots. On the cube's snapshot at its peak the median bonded arrow is several pixels.
TEST(RenderStages, VelocityArrowsHaveARobustScale) {
  std::vector<double> v(100);
  for (int k = 0; k < 100; ++k) v[k] = 1 + k % 10;
  v[7] = 1000;
  EXPECT_EQ(arrow_scale(v), 10);
  EXPECT_EQ(arrow_scale({0, 0, 0, 3}), 3);  // mostly at rest: the fastest
  EXPECT_EQ(arrow_scale({}), 0);
  EXPECT_EQ(arrow_scale({NAN, 2}), 2);

  bp2d::test::TestDir dir("render_arrows");
  const std::string out = run_case(dir, "cube");
  const RunData run = load_run(out);
  const std::vector<size_t> st = choose_curve_stages(run.snapshots, run.curve, 4);
  const RunSnapshot snap = load_snapshot(run, st[1]);
  std::vector<uint8_t> bonded(run.model.np(), 0);
  for (size_t b = 0; b < run.model.nb(); ++b)
    if (!snap.beam_status[b]) bonded[run.model.beam_i[b]] = bonded[run.model.beam_j[b]] = 1;
  std::vector<double> speeds;
  for (size_t p = 0; p < run.model.np(); ++p)
    if (bonded[p]) speeds.push_back(std::abs(snap.vx[p]));
  ASSERT_GT(speeds.size(), 10u);
  std::vector<double> sorted = speeds;
  std::sort(sorted.begin(), sorted.end());
  const double median = sorted[sorted.size() / 2], largest = sorted.back();
  // the frame's arrow for a spacing: 1000 px over the cube's ~13 diameters (about 70 px)
  const Box world = world_box(run, {&snap}, 1);
  const double spacing_px = run.diameter * 1000 * 0.96 / world.width(), lmax = 0.9 * spacing_px;
  const double median_px = lmax * std::min(1.0, median / arrow_scale(speeds));
  EXPECT_GT(median_px, 4) << "median " << median << " m/s, largest " << largest;
  std::printf("cube at its peak: median arrow %.1f px (scaled by the largest it was %.1f px)\n", median_px,
              lmax * median / largest);
}

// The video is long enough to watch: each snapshot held for several frames (about 8 s), the
// curve beside the frames. Before: 13 frames at 25 fps, half a second.
TEST(RenderStages, VideoLastsSeconds) {
  if (find_on_path("ffmpeg").empty() || find_on_path("ffprobe").empty()) GTEST_SKIP() << "ffmpeg/ffprobe not on PATH";
  bp2d::test::TestDir dir("render_video");
  const std::string out = run_case(dir, "tension");
  bp2d::RenderOptions o;
  o.frames = 0, o.video = true, o.width = 320, o.quiet = true;
  ASSERT_EQ(bp2d::render_outputs(out, o), 0);
  const std::string cmd = "ffprobe -v error -count_frames -select_streams v:0 -show_entries stream=nb_read_frames,width,height "
                          "-of default=noprint_wrappers=1 '" + out + "/video.mp4'";
  FILE* p = popen(cmd.c_str(), "r");
  ASSERT_NE(p, nullptr);
  std::string text;
  char buf[256];
  while (fgets(buf, sizeof buf, p)) text += buf;
  EXPECT_EQ(pclose(p), 0);
  int frames = 0, width = 0;
  std::sscanf(text.c_str() + text.find("nb_read_frames="), "nb_read_frames=%d", &frames);
  std::sscanf(text.c_str() + text.find("width="), "width=%d", &width);
  EXPECT_GE(frames / 25.0, 5.0) << text;
  EXPECT_GE(width, 320 + 480) << text;  // the curve panel beside the frame
}
