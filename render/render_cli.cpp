// SPDX-License-Identifier: MIT
#include "render/render_cli.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "render/render.h"

namespace bp2d {
namespace {

const char* kUsage =
    "usage: bp2d render OUTDIR [options]\n"
    "\n"
    "Draws the images of a run from the files it wrote into OUTDIR (e.g. out/prism_voids):\n"
    "  frames/crack_NNNN.png     particles, platens and every broken beam as a crack (NNNN: snapshot)\n"
    "  frames/velocity_NNNN.png  horizontal velocity arrows\n"
    "  crack_history.png         the stages side by side, panels (a), (b), ...\n"
    "  curve.png                 load-displacement curve, peak and stages marked\n"
    "  fractal.png               box counts of the crack pattern (when there are cracks)\n"
    "  magnitude_frequency.png   acoustic-emission events: N(>= Mw) with the Gutenberg-Richter line\n"
    "  video.mp4                 with --video: every snapshot (needs ffmpeg on PATH)\n"
    "\n"
    "  --frames N            stages spread evenly over the run's displacement (default 4; 0: none)\n"
    "  --at D1,D2,...        stages at the snapshots nearest to these displacements [mm]\n"
    "  --video               also video.mp4 of every snapshot\n"
    "  --fps F               video frame rate (default 25)\n"
    "  --video-seconds S     the video's length aimed at: each snapshot held for several frames (default 8;\n"
    "                        at most 2 s a snapshot; 0: one frame a snapshot)\n"
    "  --no-video-curve      no load-displacement panel beside the video's frames\n"
    "  --width W             image width in pixels (default 1000)\n"
    "  --height H            image height in pixels (default: from the specimen's aspect)\n"
    "  --magnify M           draw displacements M times larger (default 1)\n"
    "  --crack-colour C      mode: tension red, compression blue (default); stage: by break step;\n"
    "                        type: by the beam type that broke (matrix, reinforcing, bond)\n"
    "  --full-velocity       velocity arrows show (vx, vy) instead of vx\n"
    "  --no-velocity         no velocity images\n"
    "  --events              draw the acoustic-emission events on the crack images, circles by Mw\n"
    "  --quiet               no report line\n"
    "  --help\n"
    "Exit codes: 0 done, 1 a file could not be read or written or changed since the run (manifest.json),\n"
    "2 bad arguments, not a run folder, a run writing into it, or images too large for the memory.\n";

int bad(const std::string& msg) {
  std::fprintf(stderr, "bp2d: error: %s\n", msg.c_str());
  return 2;
}

bool parse_int(const std::string& s, int& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(s.c_str(), &end, 10);
  if (*end || errno || x < -1000000000L || x > 1000000000L) return false;
  v = static_cast<int>(x);
  return true;
}

bool parse_double(const std::string& s, double& v) {
  if (s.empty()) return false;
  char* end = nullptr;
  v = std::strtod(s.c_str(), &end);
  return !*end && std::isfinite(v);
}

}  // namespace

int render_main(int argc, const char* const* argv) {
  // full argv ("bp2d", "render", ...) or argv from the subcommand on ("render", ...)
  int first = 1;
  const std::string prog = argc > 0 && argv[0] ? argv[0] : "";
  const bool from_subcommand = prog == "render" || (prog.size() > 7 && prog.substr(prog.size() - 7) == "/render");
  if (!from_subcommand && argc > 1 && std::string(argv[1]) == "render") first = 2;
  RenderOptions o;
  std::string dir;
  for (int a = first; a < argc; ++a) {
    std::string arg = argv[a], val;
    bool has_val = false;
    if (arg.rfind("--", 0) == 0) {
      const size_t eq = arg.find('=');
      if (eq != std::string::npos) val = arg.substr(eq + 1), arg = arg.substr(0, eq), has_val = true;
    }
    auto value = [&](const char* example) -> bool {
      if (has_val) return true;
      if (a + 1 >= argc) return false;
      val = argv[++a];
      (void)example;
      return true;
    };
    auto flag_only = [&]() { return !has_val; };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--frames") {
      if (!value("4") || !parse_int(val, o.frames) || o.frames < 0 || o.frames > 1000)
        return bad("--frames needs a whole number from 0 to 1000, e.g. --frames 4");
    } else if (arg == "--at") {
      if (!value("0.1,0.3")) return bad("--at needs displacements in mm, e.g. --at 0.1,0.25,0.5");
      o.at_displacements_m.clear();
      size_t start = 0;
      while (true) {
        const size_t comma = val.find(',', start);
        const std::string item = val.substr(start, comma == std::string::npos ? std::string::npos : comma - start);
        double d;
        if (!parse_double(item, d) || d < 0)
          return bad("--at: \"" + item + "\" is not a displacement in mm; give numbers >= 0, e.g. --at 0.1,0.25,0.5");
        o.at_displacements_m.push_back(d * 1e-3);
        if (o.at_displacements_m.size() > 1000) return bad("--at takes at most 1000 displacements");
        if (comma == std::string::npos) break;
        start = comma + 1;
      }
    } else if (arg == "--video") {
      if (!flag_only()) return bad("--video takes no value");
      o.video = true;
    } else if (arg == "--fps") {
      if (!value("25") || !parse_int(val, o.video_fps) || o.video_fps < 1 || o.video_fps > 240)
        return bad("--fps needs a whole number from 1 to 240, e.g. --fps 25");
    } else if (arg == "--video-seconds") {
      if (!value("8") || !parse_double(val, o.video_seconds) || !(o.video_seconds >= 0) || o.video_seconds > 3600)
        return bad("--video-seconds needs seconds from 0 to 3600, e.g. --video-seconds 8");
    } else if (arg == "--no-video-curve") {
      if (!flag_only()) return bad("--no-video-curve takes no value");
      o.video_curve = false;
    } else if (arg == "--width") {
      if (!value("1000") || !parse_int(val, o.width) || o.width < 64 || o.width > 16384)
        return bad("--width needs pixels from 64 to 16384, e.g. --width 1000");
    } else if (arg == "--height") {
      if (!value("1200") || !parse_int(val, o.height) || o.height < 64 || o.height > 16384)
        return bad("--height needs pixels from 64 to 16384, e.g. --height 1200");
    } else if (arg == "--magnify" || arg == "--magnification") {
      if (!value("20") || !parse_double(val, o.magnification) || !(o.magnification > 0) || o.magnification > 1e9)
        return bad("--magnify needs a positive factor, e.g. --magnify 20");
    } else if (arg == "--crack-colour" || arg == "--crack-color") {
      if (!value("mode") || (val != "mode" && val != "stage" && val != "type"))
        return bad(std::string(arg) + " needs mode, stage or type, e.g. " + arg + " type");
      o.crack_colour = val;
    } else if (arg == "--full-velocity") {
      if (!flag_only()) return bad("--full-velocity takes no value");
      o.full_velocity = true;
    } else if (arg == "--no-velocity") {
      if (!flag_only()) return bad("--no-velocity takes no value");
      o.velocity = false;
    } else if (arg == "--events") {
      if (!flag_only()) return bad("--events takes no value");
      o.events = true;
    } else if (arg == "--quiet" || arg == "-q") {
      o.quiet = true;
    } else if (!arg.empty() && arg[0] == '-') {
      return bad("unknown option " + arg + "; see bp2d render --help");
    } else if (dir.empty()) {
      dir = arg;
    } else {
      return bad("more than one run folder (" + dir + ", " + arg + "); give one");
    }
  }
  if (dir.empty()) return bad("no run folder; usage: bp2d render OUTDIR [options] (see bp2d render --help)");
  return render_outputs(dir, o);
}

}  // namespace bp2d
