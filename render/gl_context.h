// SPDX-License-Identifier: MIT
// An offscreen OpenGL context (OSMesa: Mesa's software rasteriser, no window system, no GPU) that
// draws a scene of discs and triangles into an RGB image, 4x multisampled.
//
// Discs are drawn in one batch as GL_POINTS sprites whose fragment shader cuts an anti-aliased
// disc out of the square; a disc wider than the largest point size (or every disc, when
// the shader cannot be built) goes into one GL_TRIANGLES array as a low-poly fan instead.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "render/image.h"

namespace bp2d::render {

struct GlDisc {
  float x, y, r;  // pixels, y down
  uint8_t rgba[4];
};
struct GlVertex {
  float x, y;  // pixels, y down
  uint8_t rgba[4];
};

struct GlScene {
  int w = 0, h = 0;
  Rgb background = kWhite;
  std::vector<GlDisc> discs;          // drawn first
  std::vector<GlVertex> triangles;    // then these, in order (three vertices per triangle)
};

// how many GL contexts this process has created (the tests check that runs without images
// create none)
int gl_contexts_created();

class GlContext {
 public:
  GlContext();  // throws std::runtime_error when OSMesa gives no context
  ~GlContext();
  GlContext(const GlContext&) = delete;
  GlContext& operator=(const GlContext&) = delete;

  // throws std::runtime_error when the scene is larger than max_size() or GL fails
  Image draw(const GlScene& scene);
  int max_size() const;
  bool point_sprites() const;
  // for tests and the benchmark: draw every disc as triangles
  void force_triangle_discs(bool on);

 private:
  struct Impl;
  std::unique_ptr<Impl> d_;
};

}  // namespace bp2d::render
