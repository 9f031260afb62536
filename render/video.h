// SPDX-License-Identifier: MIT
// video.mp4: raw RGB frames piped straight into an ffmpeg process (H.264, yuv420p), no temp files.
#pragma once

#include <string>

#include "render/image.h"

namespace bp2d::render {

// the first executable `ffmpeg` on PATH, or empty
std::string find_on_path(const std::string& program);

class VideoWriter {
 public:
  // starts ffmpeg writing `path`; frames are w x h (rounded up to even sizes, as H.264 needs).
  // Throws std::runtime_error when ffmpeg cannot be started.
  VideoWriter(const std::string& ffmpeg, const std::string& path, int w, int h, int fps);
  ~VideoWriter();  // kills an unfinished ffmpeg
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  // a frame of another size is centred on white; throws when ffmpeg has gone
  void frame(const Image& im);
  // closes the pipe and waits for ffmpeg; throws when it failed
  void finish();
  int frames() const { return frames_; }

 private:
  int w_, h_, fd_ = -1, pid_ = -1, frames_ = 0;
  std::string path_;
};

}  // namespace bp2d::render
