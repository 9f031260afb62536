// SPDX-License-Identifier: MIT
// bp2d's offline renderer: images (and optionally a video) of a finished or running run, made
// from the files the run wrote (model.bin, snapshots/, curve.csv, cracks.csv). See
// render/README.md for what each image shows.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace bp2d {

class RunFolder;

struct RenderOptions {
  // Stages drawn as frames/crack_NNNN.png (+ velocity_NNNN.png) and as the panels of
  // crack_history.png: `frames` stages taken from the snapshots nearest to the displacements
  // D/frames, 2D/frames, ..., D (D = the last snapshot's platen displacement), or, when
  // `at_displacements_m` is not empty, the snapshots nearest to those displacements [m].
  // frames = 0 and no `at_displacements_m`: no stage images (and no GL context, unless video).
  int frames = 4;
  std::vector<double> at_displacements_m;
  bool video = false;        // video.mp4: every snapshot in order, H.264 through ffmpeg
  int video_fps = 25;
  // the video's length aimed at [s]: each snapshot held for round(video_seconds x fps / snapshots)
  // frames, at least 1 and at most 2 x fps (two seconds); 0: one frame a snapshot
  double video_seconds = 8;
  bool video_curve = true;   // the load-displacement curve beside each video frame, a dot at its displacement
  int width = 1000;          // of frames, video and curve.png [px]
  int height = 0;            // of frames and video; 0: from the specimen's aspect
  double magnification = 1;  // displacements drawn this many times larger (about the rest positions)
  // "mode": tension red, compression blue; "stage": ramp over the break step; "type": by the type of
  // the beam that broke (matrix blue, reinforcing yellow, bond orange). Pre-broken beams
  // (status 3) are thin near-black lines in every scheme.
  std::string crack_colour = "mode";
  bool velocity = true;       // also frames/velocity_NNNN.png
  bool full_velocity = false; // velocity arrows show (vx, vy) instead of vx alone
  bool curve = true;          // curve.png, fractal.png, magnitude_frequency.png (need no GL)
  // the acoustic-emission events of events.csv drawn on the crack images (frames, crack_history,
  // video) as circles scaled by their moment magnitude, each from the step of its first break
  bool events = false;
  bool quiet = false;         // no report on stdout (warnings and errors still go to stderr)
  // The run folder's lock and journal, when the caller (the engine's run loop) holds them; null:
  // render_outputs takes the lock itself for the whole render, and refuses a folder another
  // bp2d process is writing into. Every file is journaled before it is created.
  RunFolder* folder = nullptr;
  // polled between images and between video frames: true stops the render (exit 3), keeping
  // every image finished and no partial one
  std::function<bool()> stop_requested;
};

// Writes into out_dir (a run's output folder): frames/crack_NNNN.png and frames/velocity_NNNN.png
// (NNNN = the snapshot's index), crack_history.png, curve.png, fractal.png (when there are
// cracks), magnitude_frequency.png (when there is an events.csv), and video.mp4 when asked.
// Each file is written to "<file>.tmp" and renamed over its name only when whole.
// Returns 0 on success (also when the video was asked for but ffmpeg is not on PATH: a warning),
// 2 when out_dir is not a bp2d run, another run is writing into it, an option is out of range or
// the images would not fit in memory, 1 when a file cannot be read or written or has changed
// since the run wrote it (manifest.json), 3 when stop_requested said stop. The error is one line:
// on stderr as "bp2d: error: ...", or, when `error` is given, stored there without the prefix.
int render_outputs(const std::string& out_dir, const RenderOptions& options, std::string* error = nullptr);

}  // namespace bp2d
