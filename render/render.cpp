// SPDX-License-Identifier: MIT
#include "render/render.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>

#include <sys/resource.h>
#include <unistd.h>

#include "engine/setup/case.h"
#include "engine/io/manifest.h"
#include "engine/run/run_folder.h"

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
  if (!(o.video_seconds >= 0) || o.video_seconds > 3600)
    return "video seconds " + sig(o.video_seconds, 4) + " is out of range; give 0 to 3600";
  if (o.at_displacements_m.size() > 1000)
    return std::to_string(o.at_displacements_m.size()) + " displacements for --at; give at most 1000";
  for (double d : o.at_displacements_m)
    if (!std::isfinite(d) || d < 0) return "displacement " + sig(d * 1e3, 4) + " mm is not a displacement of the run; give values >= 0";
  return {};
}

Box unite(const Box& a, const Box& b) {
  return {std::min(a.x0, b.x0), std::min(a.y0, b.y0), std::max(a.x1, b.x1), std::max(a.y1, b.y1)};
}

// stop_requested said stop: render_outputs returns 3
struct Stopped {};

// A file render reads, refused (exit 1) when manifest.json says it changed since the run wrote it.
void check_manifest(const std::string& dir, const std::string& rel) {
  const std::string why = manifest_problem(dir, rel);
  if (!why.empty()) throw RunFileError(why);
}

// ---- image sizes, checked before anything is drawn ----------------------------------------------

// The most pixels an image may have: 4000 x 4000. A GL frame of that size holds 432 MB of buffers
// (27 bytes a pixel, below) and takes seconds to draw and encode on a 2-core machine.
constexpr double kPixelBudget = 16e6;
// llvmpipe draws at most this many pixels a side (GL_MAX_RENDERBUFFER_SIZE)
constexpr int kGlMaxSide = 16384;
// bytes a pixel of the buffers alive at once: a GL frame has its 4x multisampled RGBA
// framebuffer (16), the resolved one (4), the RGBA read back (4) and the RGB image (3); the video
// adds its centred copy (3); a CPU image (plots) only its RGB (3); the sheet its RGB beside its
// panel's GL frame
constexpr double kGlBytes = 27, kVideoBytes = 30, kCpuBytes = 3;
// what the render takes besides its images, under ulimit -v: its own data, and with OpenGL
// llvmpipe's code and JIT and a thread per core (8 MB of stack, 64 MB of malloc arena). Measured:
// a default render of prism_voids.json needs 650-700 MB of address space in all (Mesa 22.3,
// 2 cores), at --width 441 600-650 MB; this reserve errs by about 50 MB on the safe side.
double reserve_bytes(bool gl) {
  const long cores = std::max(1L, sysconf(_SC_NPROCESSORS_ONLN));
  return gl ? 320e6 + 72e6 * static_cast<double>(cores) : 64e6;
}

struct Sized {
  std::string name;
  int w = 0, h = 0;
  double bytes = 0;  // of the buffers alive while it is drawn
  bool gl = false;
};

// everything the size of an image depends on, but the width and height
struct SizeInputs {
  const RunData* run;
  const RenderOptions* o;
  size_t stages = 0;
  Box world, video_world;
  FrameStyle st, vst;
};

struct FramePlan {
  FrameSpec crack, velocity;
};

FramePlan plan_frames(const SizeInputs& in, int width, int height) {
  const RunData& run = *in.run;
  FramePlan p;
  p.crack = plan_frame(run, in.world, width, height, FrameKind::crack, in.st, true, true);
  p.velocity = plan_frame(run, in.world, width, height, FrameKind::velocity, in.st, true, true);
  // crack and velocity images of a stage share one size
  if (in.o->velocity && height == 0 && p.crack.h != p.velocity.h) {
    const int h = std::max(p.crack.h, p.velocity.h);
    p.crack = plan_frame(run, in.world, width, h, FrameKind::crack, in.st, true, true);
    p.velocity = plan_frame(run, in.world, width, h, FrameKind::velocity, in.st, true, true);
  }
  return p;
}

// the video's frame: the crack frame, and the curve panel beside it (vertically centred)
struct VideoLayout {
  int w = 0, h = 0, curve_w = 0;  // curve_w 0: no panel
};
VideoLayout video_layout(const RunData& run, const RenderOptions& o, const FrameSpec& frame) {
  VideoLayout l{frame.w, frame.h, 0};
  if (o.video_curve && !run.curve.empty()) {
    l.curve_w = std::max(480, frame.w);
    l.w = frame.w + l.curve_w;
    l.h = std::max(frame.h, static_cast<int>(std::lround(0.62 * l.curve_w)));
  }
  return l;
}

// frames of the video a snapshot is held for: about o.video_seconds in all, at most two seconds each
int video_hold(const RenderOptions& o, size_t snapshots) {
  if (!(o.video_seconds > 0) || snapshots == 0) return 1;
  const double hold = std::round(o.video_seconds * o.video_fps / static_cast<double>(snapshots));
  return static_cast<int>(std::clamp(hold, 1.0, 2.0 * o.video_fps));
}

int panel_width(int width, size_t stages) {
  return std::clamp(static_cast<int>(std::lround(1.6 * width / std::max<size_t>(stages, 2))), 160, width);
}

// every image this render would draw at this width and height. A size too small to lay out
// throws plan_frame's std::invalid_argument, or with `lenient` leaves those images out.
std::vector<Sized> image_sizes(const SizeInputs& in, int width, int height, bool lenient = false) {
  const RenderOptions& o = *in.o;
  std::vector<Sized> out;
  const int pw = std::max(width, 480);
  if (o.curve) {
    const int ph = static_cast<int>(std::lround(0.62 * pw)), qh = static_cast<int>(std::lround(0.75 * pw));
    out.push_back({"curve.png", pw, ph, kCpuBytes * pw * ph, false});
    out.push_back({"fractal.png", pw, qh, kCpuBytes * pw * qh, false});
    out.push_back({"magnitude_frequency.png", pw, qh, kCpuBytes * pw * qh, false});
  }
  auto planned = [&](const std::function<void()>& f) {
    try {
      f();
    } catch (const std::invalid_argument&) {
      if (!lenient) throw;
    }
  };
  if (in.stages > 0) {
    planned([&] {
      const FramePlan f = plan_frames(in, width, height);
      out.push_back({"frames/crack_NNNN.png", f.crack.w, f.crack.h, kGlBytes * f.crack.w * f.crack.h, true});
      if (o.velocity)
        out.push_back({"frames/velocity_NNNN.png", f.velocity.w, f.velocity.h, kGlBytes * f.velocity.w * f.velocity.h, true});
    });
    planned([&] {
      const SheetLayout l = layout_sheet(*in.run, in.stages, in.world, panel_width(width, in.stages), in.st);
      out.push_back({"crack_history.png", l.w, l.h, kCpuBytes * l.w * l.h + kGlBytes * l.panel.w * l.panel.h, false});
      out.push_back({"", l.panel.w, l.panel.h, 0, true});  // its panels go through GL
    });
  }
  if (o.video) {
    planned([&] {
      const FrameSpec v = plan_frame(*in.run, in.video_world, width, height, FrameKind::crack, in.vst, true, true);
      const VideoLayout l = video_layout(*in.run, *in.o, v);
      const int w = l.w + (l.w & 1), h = l.h + (l.h & 1);
      out.push_back({"video.mp4", w, h, kVideoBytes * w * h, true});
    });
  }
  return out;
}

// the bytes of address space the images may take: infinity without ulimit -v
double address_space_left(bool gl, double* limit) {
  struct rlimit rl {};
  if (getrlimit(RLIMIT_AS, &rl) != 0 || rl.rlim_cur == RLIM_INFINITY) return INFINITY;
  double used = 0;
  if (FILE* f = std::fopen("/proc/self/statm", "r")) {
    unsigned long pages = 0;
    if (std::fscanf(f, "%lu", &pages) == 1) used = static_cast<double>(pages) * static_cast<double>(sysconf(_SC_PAGESIZE));
    std::fclose(f);
  }
  *limit = static_cast<double>(rl.rlim_cur);
  return *limit - used - reserve_bytes(gl);
}

// why an image of this plan does not fit, or empty
std::string misfit(const std::vector<Sized>& sizes, double bytes_left) {
  char msg[256];
  for (const Sized& s : sizes) {
    const double px = static_cast<double>(s.w) * s.h;
    if (!s.name.empty() && px > kPixelBudget) {
      std::snprintf(msg, sizeof msg, "%s would be %d x %d px (%.1f Mpx), more than the %.0f Mpx an image may have",
                    s.name.c_str(), s.w, s.h, px * 1e-6, kPixelBudget * 1e-6);
      return msg;
    }
    if (s.gl && (s.w > kGlMaxSide || s.h > kGlMaxSide)) {
      std::snprintf(msg, sizeof msg, "%s would be %d x %d px, more than the %d px a side OpenGL draws",
                    s.name.empty() ? "a crack_history.png panel" : s.name.c_str(), s.w, s.h, kGlMaxSide);
      return msg;
    }
    if (s.bytes > bytes_left) {
      std::snprintf(msg, sizeof msg, "%s would be %d x %d px and need %.0f MB, more than the %.0f MB the address-space limit (ulimit -v) leaves",
                    s.name.c_str(), s.w, s.h, s.bytes * 1e-6, std::max(0.0, bytes_left) * 1e-6);
      return msg;
    }
  }
  return {};
}

// Refuses (std::invalid_argument: exit 2) a width or height whose images would not fit, naming
// the option and the largest value that fits, before anything is allocated or written.
void check_sizes(const SizeInputs& in) {
  const RenderOptions& o = *in.o;
  double limit = 0;
  const double left = address_space_left(in.stages > 0 || o.video, &limit);
  if (left < 1e6) {
    const std::string opt = "--width " + std::to_string(o.width) + (o.height > 0 ? " --height " + std::to_string(o.height) : "");
    char msg[240];
    std::snprintf(msg, sizeof msg, "%s: the address-space limit (ulimit -v) of %.0f MB leaves no room for images beside the "
                  "renderer itself (what it has mapped, and %.0f MB for its data and OpenGL); no size fits: raise the limit",
                  opt.c_str(), limit * 1e-6, reserve_bytes(in.stages > 0 || o.video) * 1e-6);
    throw std::invalid_argument(msg);
  }
  // a size too small to lay out is not too large: the search below goes by the budget alone
  auto fits = [&](int w, int h) { return misfit(image_sizes(in, w, h, true), left).empty(); };
  std::string why;
  try {
    why = misfit(image_sizes(in, o.width, o.height), left);
  } catch (const std::invalid_argument&) {
    return;  // drawn as before, which says what is wrong
  }
  if (why.empty()) return;
  // the largest value in [64, from) that fits, or 0 (sizes grow with each)
  auto largest = [&](int from, const std::function<bool(int)>& ok) {
    if (!ok(64)) return 0;
    int lo = 64, hi = from;
    while (hi - lo > 1) {
      const int mid = lo + (hi - lo) / 2;
      (ok(mid) ? lo : hi) = mid;
    }
    return lo;
  };
  const std::string w = std::to_string(o.width), h = std::to_string(o.height);
  if (o.height > 0)
    if (const int v = largest(o.height, [&](int x) { return fits(o.width, x); }))
      throw std::invalid_argument("--height " + h + " (at --width " + w + "): " + why + "; give --height " +
                                  std::to_string(v) + " or less");
  const std::string opt = "--width " + w + (o.height > 0 ? " (at --height " + h + ")" : "");
  if (const int v = largest(o.width, [&](int x) { return fits(x, o.height); }))
    throw std::invalid_argument(opt + ": " + why + "; give --width " + std::to_string(v) + " or less");
  throw std::invalid_argument(opt + ": " + why + "; no --width fits" +
                              (std::isfinite(left) ? ": raise the address-space limit (ulimit -v)" : ""));
}

// ---- the render -----------------------------------------------------------------------------------

// wrote: what it has written, for the report; head: the report's stages
int run_render(const std::string& dir, const RenderOptions& o, RunFolder& folder, std::vector<std::string>& wrote,
               std::string& head) {
  auto stop = [&] {
    if (o.stop_requested && o.stop_requested()) throw Stopped{};
  };
  // a file is named in the journal before it is created (so --overwrite removes it), and written whole
  auto save = [&](const Image& im, const std::string& rel) {
    folder.will_write(rel);
    write_png(dir + "/" + rel, im);
  };
  // the files it reads, against manifest.json, before any is drawn
  for (const char* rel : {"model.bin", "snapshots/index.csv", "curve.csv", "cracks.csv", "case.json"})
    check_manifest(dir, rel);
  if (o.curve || o.events) check_manifest(dir, "events.csv");
  if (o.curve) check_manifest(dir, "fractal_boxes.csv");

  const RunData run = load_run(dir);  // NotARunError: exit 2
  FrameStyle st;
  st.magnification = o.magnification;
  st.stage_colours = o.crack_colour == "stage";
  st.type_colours = o.crack_colour == "type";
  st.full_velocity = o.full_velocity;

  std::vector<std::string> notes;
  // --at: those displacements; else the stages of the curve (before, at and after the peak, the end)
  std::vector<std::string> stage_names;
  const std::vector<size_t> stages =
      !o.at_displacements_m.empty() ? choose_stages(run.snapshots, o.frames, o.at_displacements_m, &notes)
      : o.frames > 0                ? choose_curve_stages(run.snapshots, run.curve, o.frames, &stage_names)
                                    : std::vector<size_t>{};
  for (const std::string& n : notes) std::fprintf(stderr, "bp2d: warning: %s\n", n.c_str());
  if (!stages.empty()) {
    const int dec = mm_decimals(run.snapshots.back().displacement);
    if (stages.size() <= 6) {
      for (size_t k = 0; k < stages.size(); ++k) {
        const SnapshotEntry& e = run.snapshots[stages[k]];
        const std::string name = k < stage_names.size() && !stage_names[k].empty() ? stage_names[k] + ", " : "";
        head += (k ? ", " : " stages ") + stage_tag(static_cast<int>(k)) + " " + mm(e.displacement, dec) +
                " (" + name + "snapshot " + std::to_string(e.index) + ")";
      }
    } else {
      const SnapshotEntry &a = run.snapshots[stages.front()], &b = run.snapshots[stages.back()];
      head += " " + std::to_string(stages.size()) + " stages " + stage_tag(0) + "\u2013" +
              stage_tag(static_cast<int>(stages.size() - 1)) + " from " + mm(a.displacement, dec) + " (snapshot " +
              std::to_string(a.index) + ") to " + mm(b.displacement, dec) + " (snapshot " + std::to_string(b.index) + ")";
    }
    head += ";";
  }

  std::string ffmpeg;
  if (o.video) {
    ffmpeg = find_on_path("ffmpeg");
    if (ffmpeg.empty())
      std::fprintf(stderr, "bp2d: warning: ffmpeg not found on PATH, so no video.mp4 (apt-get install ffmpeg); the images are written\n");
  }

  // the snapshots drawn, checked and read, and the views, so that every image's size is known
  // before the first is drawn
  std::vector<RunSnapshot> snaps;
  for (size_t k : stages) {
    check_manifest(dir, run.snapshots[k].file);
    snaps.push_back(load_snapshot(run, k));
  }
  std::vector<const RunSnapshot*> ptrs;
  for (const RunSnapshot& s : snaps) ptrs.push_back(&s);
  SizeInputs sizes{&run, &o, stages.size(), {}, {}, st, st};
  // a pre-broken swatch in the legend only when the stages have pre-broken beams
  sizes.st.defects = std::any_of(snaps.begin(), snaps.end(), [](const RunSnapshot& s) { return has_defects(s); });
  if (!stages.empty()) sizes.world = world_box(run, ptrs, o.magnification);
  if (!ffmpeg.empty()) {
    // one view for the whole video, so the specimen does not jump between frames
    sizes.vst.defects = false;
    for (size_t k = 0; k < run.snapshots.size(); ++k) {
      check_manifest(dir, run.snapshots[k].file);
      const RunSnapshot s = load_snapshot(run, k);
      const Box b = world_box(run, {&s}, o.magnification);
      sizes.video_world = k == 0 ? b : unite(sizes.video_world, b);
      sizes.vst.defects = sizes.vst.defects || has_defects(s);
    }
  }
  {
    RenderOptions so = o;
    so.curve = o.curve && !run.curve.empty();
    so.video = !ffmpeg.empty();
    const SizeInputs in{&run, &so, sizes.stages, sizes.world, sizes.video_world, sizes.st, sizes.vst};
    check_sizes(in);
  }
  st.defects = sizes.st.defects;

  if (o.curve && !run.curve.empty()) {
    std::vector<PlotMark> marks;
    for (size_t k = 0; k < stages.size(); ++k) {
      const SnapshotEntry& e = run.snapshots[stages[k]];
      marks.push_back({e.displacement, e.load, stage_tag(static_cast<int>(k))});
    }
    stop();
    save(draw_curve_plot(run, marks, std::max(o.width, 480)), "curve.png");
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
    stop();
    try {
      const Image im = draw_fractal_plot(run.name, series, std::max(o.width, 480));
      save(im, "fractal.png");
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
    if (std::any_of(mw.begin(), mw.end(), [](double v) { return !std::isfinite(v); })) {
      std::fprintf(stderr, "bp2d: warning: %s/events.csv has events without a moment magnitude (a run from before "
                           "it had them), so no magnitude_frequency.png\n", dir.c_str());
    } else {
      stop();
      save(draw_magnitude_plot(run.name, mw, std::max(o.width, 480)), "magnitude_frequency.png");
      wrote.push_back("magnitude_frequency.png");
    }
  }

  if (!stages.empty() || !ffmpeg.empty()) {
    GlContext gl;
    if (!stages.empty()) {
      const FramePlan plan = plan_frames(sizes, o.width, o.height);
      const FrameSpec &crack = plan.crack, &velocity = plan.velocity;
      std::vector<std::string> names;
      for (size_t k = 0; k < stages.size(); ++k) {
        char name[64];
        std::snprintf(name, sizeof name, "frames/crack_%04d.png", run.snapshots[stages[k]].index);
        names.push_back(name);
        std::snprintf(name, sizeof name, "frames/velocity_%04d.png", run.snapshots[stages[k]].index);
        names.push_back(name);
      }
      const std::string frames_dir = dir + "/frames";
      // frames/ as a symbolic link would have the clean-up below delete images elsewhere
      if (fs::is_symlink(fs::symlink_status(frames_dir)))
        throw RunFileError(frames_dir + " is a symbolic link; the images go into the run folder itself (remove the link)");
      // images of an earlier render with other stages would mislead: frames/ holds this render's.
      // Only those a render wrote go (the journal's; every such name in a folder from before it)
      const std::vector<std::string> journal = journal_entries(dir);
      const std::set<std::string> journaled(journal.begin(), journal.end());
      folder.will_write(names.front());  // frames/ too
      fs::create_directories(frames_dir);
      std::error_code ec;
      for (const auto& entry : fs::directory_iterator(frames_dir, ec)) {
        const std::string name = entry.path().filename().string();
        if ((name.rfind("crack_", 0) == 0 || name.rfind("velocity_", 0) == 0) && entry.path().extension() == ".png" &&
            (journal.empty() || journaled.count("frames/" + name)))
          fs::remove(entry.path(), ec);
      }
      for (size_t k = 0; k < stages.size(); ++k) {
        const std::string tag = stage_tag(static_cast<int>(k));
        stop();
        save(draw_frame(gl, run, snaps[k], stages[k], tag, crack, FrameKind::crack, st), names[2 * k]);
        if (o.velocity) {
          stop();
          save(draw_frame(gl, run, snaps[k], stages[k], tag, velocity, FrameKind::velocity, st), names[2 * k + 1]);
        }
      }
      wrote.push_back("frames/crack_NNNN.png x" + std::to_string(stages.size()));
      if (o.velocity) wrote.push_back("frames/velocity_NNNN.png x" + std::to_string(stages.size()));
      stop();
      save(draw_sheet(gl, run, stages, ptrs, sizes.world, panel_width(o.width, stages.size()), st), "crack_history.png");
      wrote.push_back("crack_history.png");
    }
    if (!ffmpeg.empty()) {
      FrameStyle vst = sizes.vst;
      vst.events = st.events;
      const FrameSpec spec = plan_frame(run, sizes.video_world, o.width, o.height, FrameKind::crack, vst, true, true);
      stop();
      folder.will_write("video.mp4");
      const VideoLayout layout = video_layout(run, o, spec);
      const int hold = video_hold(o, run.snapshots.size());
      VideoWriter vw(ffmpeg, dir + "/video.mp4", layout.w, layout.h, o.video_fps);
      for (size_t k = 0; k < run.snapshots.size(); ++k) {
        stop();  // the writer's destructor stops ffmpeg and removes video.mp4.tmp
        const RunSnapshot s = load_snapshot(run, k);
        Image im = draw_frame(gl, run, s, k, "", spec, FrameKind::crack, vst);
        if (layout.curve_w > 0) {
          // the curve beside the frame, a marker at this snapshot's displacement and load
          const SnapshotEntry& e = run.snapshots[k];
          const Image plot = draw_curve_plot(run, {{e.displacement, e.load, ""}}, layout.curve_w);
          Image both(layout.w, layout.h);
          both.blit(im, 0, (layout.h - im.h) / 2);
          both.blit(plot, im.w, (layout.h - plot.h) / 2);
          im = std::move(both);
        }
        for (int r = 0; r < hold; ++r) vw.frame(im);
      }
      vw.finish();
      wrote.push_back("video.mp4 (" + std::to_string(vw.frames()) + " frames at " + std::to_string(o.video_fps) + " fps, " +
                      sig(vw.frames() / static_cast<double>(o.video_fps), 3) + " s)");
    }
  }
  return 0;
}

void report(const std::string& dir, const std::vector<std::string>& wrote, const std::string& head) {
  std::string line = "bp2d render: " + dir + ":" + head + " wrote ";
  for (size_t k = 0; k < wrote.size(); ++k) line += (k ? ", " : "") + wrote[k];
  if (wrote.empty()) line += "nothing";
  std::printf("%s\n", line.c_str());
  std::fflush(stdout);
}

}  // namespace

int render_outputs(const std::string& out_dir, const RenderOptions& options, std::string* error_line) {
  auto fail = [&](int code, const std::string& msg) {
    if (error_line) *error_line = msg;
    else std::fprintf(stderr, "bp2d: error: %s\n", msg.c_str());
    return code;
  };
  const std::string bad = check(options);
  if (!bad.empty()) return fail(2, bad);
  std::string dir = out_dir;
  while (dir.size() > 1 && dir.back() == '/') dir.pop_back();
  std::vector<std::string> wrote;
  std::string head;
  try {
    // the folder's lock for the whole render, unless the caller holds it: a run writing into
    // the folder right now is refused
    std::optional<RunFolder> own;
    if (!options.folder) own.emplace(dir, RunFolder::Resume{"render"});
    RunFolder& folder = options.folder ? *options.folder : *own;
    const int rc = run_render(dir, options, folder, wrote, head);
    if (rc == 0 && !options.quiet) report(dir, wrote, head);
    return rc;
  } catch (const Stopped&) {
    if (!options.quiet) report(dir, wrote, " stopped;");
    return 3;
  } catch (const CaseError& e) {
    return fail(2, e.what());
  } catch (const std::invalid_argument& e) {
    return fail(2, e.what());
  } catch (const NotARunError& e) {
    return fail(2, e.what());
  } catch (const std::exception& e) {
    return fail(1, e.what());
  }
}

}  // namespace bp2d
