// SPDX-License-Identifier: MIT
#include "render/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <stdexcept>

#include "render/format.h"
#include "render/fractal_plot.h"
#include "render/frame.h"
#include "render/magnitude_plot.h"
#include "render/gl_context.h"
#include "render/plot.h"
#include "render/png_io.h"
#include "render/run_files.h"
#include "render/sheet.h"
#include "render/video.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;
using namespace bp2d::render;

int error(int code, const std::string& msg) {
  std::fprintf(stderr, "bp2d: error: %s\n", msg.c_str());
  return code;
}

std::string check(const RenderOptions& o) {
  if (o.frames < 0 || o.frames > 1000) return "frames " + std::to_string(o.frames) + " is out of range; give 0 to 1000";
  if (o.width < 64 || o.width > 16384) return "width " + std::to_string(o.width) + " px is out of range; give 64 to 16384";
  if (o.height != 0 && (o.height < 64 || o.height > 16384))
    return "height " + std::to_string(o.height) + " px is out of range; give 64 to 16384, or 0 for the specimen's aspect";
  if (!(o.magnification > 0) || !std::isfinite(o.magnification) || o.magnification > 1e9)
    return "magnification " + sig(o.magnification, 4) + " is not a positive number; give e.g. 1 or 20";
  if (o.crack_colour != "mode" && o.crack_colour != "stage" && o.crack_colour != "type")
    return "crack colour \"" + o.crack_colour + "\" is unknown; give mode, stage or type";
  if (o.video_fps < 1 || o.video_fps > 240) return "video fps " + std::to_string(o.video_fps) + " is out of range; give 1 to 240";
  if (o.at_displacements_m.size() > 1000)
    return std::to_string(o.at_displacements_m.size()) + " displacements for --at; give at most 1000";
  for (double d : o.at_displacements_m)
    if (!std::isfinite(d) || d < 0) return "displacement " + sig(d * 1e3, 4) + " mm is not a displacement of the run; give values >= 0";
  return {};
}

Box unite(const Box& a, const Box& b) {
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

void save(const Image& im, const std::string& path) { write_png(path, im); }

int run_render(const std::string& dir, const RenderOptions& o) {
  RunData run;
  try {
    run = load_run(dir);
  } catch (const NotARunError& e) {
    return error(2, e.what());
  }
  FrameStyle st;
  st.magnification = o.magnification;
  st.stage_colours = o.crack_colour == "stage";
  st.type_colours = o.crack_colour == "type";
  st.full_velocity = o.full_velocity;

  std::vector<std::string> notes;
  const std::vector<size_t> stages =
      o.frames > 0 || !o.at_displacements_m.empty() ? choose_stages(run.snapshots, o.frames, o.at_displacements_m, &notes)
                                                     : std::vector<size_t>{};
  for (const std::string& n : notes) std::fprintf(stderr, "bp2d: warning: %s\n", n.c_str());
  std::vector<std::string> wrote;

  if (o.curve && !run.curve.empty()) {
    std::vector<PlotMark> marks;
    for (size_t k = 0; k < stages.size(); ++k) {
      const SnapshotEntry& e = run.snapshots[stages[k]];
      marks.push_back({e.displacement, e.load, stage_tag(static_cast<int>(k))});
    }
    save(draw_curve_plot(run, marks, std::max(o.width, 480)), dir + "/curve.png");
    wrote.push_back("curve.png");
  }

  // fractal.png (Fig. 9): the box counts of the frame stages and of the peak, when the run has them
  if (o.curve) {
    const auto counts = read_fractal_boxes(dir);
    std::vector<FractalSeries> series;
    const int dec = mm_decimals(run.snapshots.empty() ? 1e-3 : run.snapshots.back().displacement);
    for (size_t k = 0; k < stages.size(); ++k)
      for (const auto& [stage, fs] : counts)
        if (stage == std::to_string(stages[k])) {
          series.push_back(fs);
          series.back().label = stage_tag(static_cast<int>(k)) + " " + mm(run.snapshots[stages[k]].displacement, dec);
        }
    for (const auto& [stage, fs] : counts)
      if (stage == "peak") {
        series.push_back(fs);
        series.back().label = "at the peak";
      }
    try {
      save(draw_fractal_plot(run.name, series, std::max(o.width, 480)), dir + "/fractal.png");
      wrote.push_back("fractal.png");
    } catch (const std::invalid_argument&) {
      // no stage with cracks: no plot
    }
  }

  // the acoustic emission: magnitude_frequency.png, and the events for the frames when asked
  bool no_events_file = false;
  const std::vector<EventRow> events = o.curve || o.events ? read_events(dir, &no_events_file) : std::vector<EventRow>{};
  if (o.events && no_events_file)
    std::fprintf(stderr, "bp2d: warning: %s/events.csv not found, so no events on the frames\n", dir.c_str());
  if (o.events) st.events = &events;
  if (o.curve && !no_events_file) {
    std::vector<double> mw;
    for (const EventRow& e : events) mw.push_back(e.moment_magnitude);
    if (std::any_of(mw.begin(), mw.end(), [](double v) { return !std::isfinite(v); }))
      std::fprintf(stderr, "bp2d: warning: %s/events.csv has events without a moment magnitude (a run from before "
                           "it had them), so no magnitude_frequency.png\n", dir.c_str());
    else
      save(draw_magnitude_plot(run.name, mw, std::max(o.width, 480)), dir + "/magnitude_frequency.png"),
          wrote.push_back("magnitude_frequency.png");
  }

  std::string video_note;
  std::string ffmpeg;
  if (o.video) {
    ffmpeg = find_on_path("ffmpeg");
    if (ffmpeg.empty())
      std::fprintf(stderr, "bp2d: warning: ffmpeg not found on PATH, so no video.mp4 (apt-get install ffmpeg); the images are written\n");
  }

  if (!stages.empty() || !ffmpeg.empty()) {
    GlContext gl;
    if (!stages.empty()) {
      std::vector<RunSnapshot> snaps;
      for (size_t k : stages) snaps.push_back(load_snapshot(run, k));
      std::vector<const RunSnapshot*> ptrs;
      for (const RunSnapshot& s : snaps) ptrs.push_back(&s);
      // a pre-broken swatch in the legend only when the stages have pre-broken beams
      st.defects = std::any_of(snaps.begin(), snaps.end(), [](const RunSnapshot& s) { return has_defects(s); });
      const Box world = world_box(run, ptrs, o.magnification);
      // crack and velocity images of a stage share one size
      FrameSpec crack = plan_frame(run, world, o.width, o.height, FrameKind::crack, st, true, true);
      FrameSpec velocity = plan_frame(run, world, o.width, o.height, FrameKind::velocity, st, true, true);
      if (o.velocity && o.height == 0 && crack.h != velocity.h) {
        const int h = std::max(crack.h, velocity.h);
        crack = plan_frame(run, world, o.width, h, FrameKind::crack, st, true, true);
        velocity = plan_frame(run, world, o.width, h, FrameKind::velocity, st, true, true);
      }
      const std::string frames_dir = dir + "/frames";
      // frames/ as a symbolic link would have the clean-up below delete images elsewhere
      if (fs::is_symlink(fs::symlink_status(frames_dir)))
        throw RunFileError(frames_dir + " is a symbolic link; the images go into the run folder itself (remove the link)");
      fs::create_directories(frames_dir);
      // images of an earlier render with other stages would mislead: frames/ holds this render's
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(frames_dir, ec)) {
        const std::string name = entry.path().filename().string();
        if ((name.rfind("crack_", 0) == 0 || name.rfind("velocity_", 0) == 0) && entry.path().extension() == ".png")
          fs::remove(entry.path(), ec);
      }
      for (size_t k = 0; k < stages.size(); ++k) {
        char name[64];
        const std::string tag = stage_tag(static_cast<int>(k));
        std::snprintf(name, sizeof name, "/crack_%04d.png", run.snapshots[stages[k]].index);
        save(draw_frame(gl, run, snaps[k], stages[k], tag, crack, FrameKind::crack, st), frames_dir + name);
        if (o.velocity) {
          std::snprintf(name, sizeof name, "/velocity_%04d.png", run.snapshots[stages[k]].index);
          save(draw_frame(gl, run, snaps[k], stages[k], tag, velocity, FrameKind::velocity, st), frames_dir + name);
        }
      }
      wrote.push_back("frames/crack_NNNN.png x" + std::to_string(stages.size()));
      if (o.velocity) wrote.push_back("frames/velocity_NNNN.png x" + std::to_string(stages.size()));
      const int panel = std::clamp(static_cast<int>(std::lround(1.6 * o.width / std::max<size_t>(stages.size(), 2))), 160,
                                   o.width);
      save(draw_sheet(gl, run, stages, ptrs, world, panel, st), dir + "/crack_history.png");
      wrote.push_back("crack_history.png");
    }
    if (!ffmpeg.empty()) {
      // one view for the whole video, so the specimen does not jump between frames
      Box world;
      FrameStyle vst = st;
      vst.defects = false;
      for (size_t k = 0; k < run.snapshots.size(); ++k) {
        const RunSnapshot s = load_snapshot(run, k);
        const Box b = world_box(run, {&s}, o.magnification);
        world = k == 0 ? b : unite(world, b);
        vst.defects = vst.defects || has_defects(s);
      }
      const FrameSpec spec = plan_frame(run, world, o.width, o.height, FrameKind::crack, vst, true, true);
      const std::string path = dir + "/video.mp4";
      // ffmpeg -y writes through a symbolic link: a fresh file instead
      std::error_code rm;
      fs::remove(path, rm);
      try {
        VideoWriter vw(ffmpeg, path, spec.w, spec.h, o.video_fps);
        for (size_t k = 0; k < run.snapshots.size(); ++k) {
          const RunSnapshot s = load_snapshot(run, k);
          vw.frame(draw_frame(gl, run, s, k, "", spec, FrameKind::crack, vst));
        }
        vw.finish();
        wrote.push_back("video.mp4 (" + std::to_string(vw.frames()) + " frames at " + std::to_string(o.video_fps) + " fps)");
      } catch (...) {
        std::error_code ec;
        fs::remove(path, ec);
        throw;
      }
    }
  }

  if (!o.quiet) {
    std::string line = "bp2d render: " + dir + ":";
    if (!stages.empty()) {
      const int dec = mm_decimals(run.snapshots.back().displacement);
      if (stages.size() <= 6) {
        for (size_t k = 0; k < stages.size(); ++k) {
          const SnapshotEntry& e = run.snapshots[stages[k]];
          line += (k ? ", " : " stages ") + stage_tag(static_cast<int>(k)) + " " + mm(e.displacement, dec) +
                  " (snapshot " + std::to_string(e.index) + ")";
        }
      } else {
        const SnapshotEntry &a = run.snapshots[stages.front()], &b = run.snapshots[stages.back()];
        line += " " + std::to_string(stages.size()) + " stages " + stage_tag(0) + "\u2013" +
                stage_tag(static_cast<int>(stages.size() - 1)) + " from " + mm(a.displacement, dec) + " (snapshot " +
                std::to_string(a.index) + ") to " + mm(b.displacement, dec) + " (snapshot " + std::to_string(b.index) + ")";
      }
      line += ";";
    }
    line += " wrote ";
    for (size_t k = 0; k < wrote.size(); ++k) line += (k ? ", " : "") + wrote[k];
    if (wrote.empty()) line += "nothing";
    std::printf("%s\n", line.c_str());
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace

int render_outputs(const std::string& out_dir, const RenderOptions& options) {
  const std::string bad = check(options);
  if (!bad.empty()) return error(2, bad);
  std::string dir = out_dir;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  try {
    return run_render(dir, options);
  } catch (const std::invalid_argument& e) {
    return error(2, e.what());
  } catch (const std::exception& e) {
    return error(1, e.what());
  }
}

}  // namespace bp2d
