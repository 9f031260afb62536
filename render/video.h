// SPDX-License-Identifier: MIT
// video.mp4: raw RGB frames piped straight into an ffmpeg process (H.264, yuv420p) that writes
// video.mp4.tmp, renamed over video.mp4 once ffmpeg has finished it.
#pragma once

#include <string>

#include "render/image.h"

namespace bp2d::render {

// the first executable `ffmpeg` on PATH, or empty
std::string find_on_path(const std::string& program);

class VideoWriter {
 public:
  // starts ffmpeg writing `path`.tmp; frames are w x h (rounded up to even sizes, as H.264 needs).
  // Throws std::runtime_error when ffmpeg cannot be started.
  VideoWriter(const std::string& ffmpeg, const std::string& path, int w, int h, int fps);
  ~VideoWriter();  // kills an unfinished ffmpeg and removes its temporary
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // a frame of another size is centred on white; throws (as finish) when ffmpeg has gone
  void frame(const Image& im);
  // closes the pipe, waits for ffmpeg and renames the temporary over `path`; throws when ffmpeg
  // failed: OutputError ("<path>: <strerror>") when its message names a write error (a full
  // disk, a file size limit), else std::runtime_error with ffmpeg's last line
  void finish();
  int frames() const { return frames_; }

 private:
  [[noreturn]] void failed(int status);
  int w_, h_, fd_ = -1, pid_ = -1, frames_ = 0;
  std::string path_, tmp_;
  FILE* log_ = nullptr;  // ffmpeg's stderr, for the reason it failed
};

}  // namespace bp2d::render
