// SPDX-License-Identifier: MIT
// Times one frame of a synthetic 100,000-particle specimen (hexagonal packing, 316 x 316) at
// 2000 x 2000 pixels: bp2d_render_bench [particles_per_row] [size_px]
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "render/frame.h"
#include "render/gl_context.h"
#include "render/png_io.h"

using namespace bp2d::render;
using clk = std::chrono::steady_clock;

static double since(clk::time_point t) { return std::chrono::duration<double>(clk::now() - t).count(); }

int main(int argc, char** argv) {
  const int n = argc > 1 ? std::atoi(argv[1]) : 316, size = argc > 2 ? std::atoi(argv[2]) : 2000;
  const double d = 0.001, r = 0.5 * d, pitch = 0.5 * std::sqrt(3.0) * d;
  RunData run;
  run.dir = ".";
  run.name = "bench";
  RunModel& m = run.model;
  for (int row = 0; row < n; ++row)
    for (int k = 0; k < n; ++k) {
      m.x0.push_back(r + k * d + (row % 2 ? r : 0));
      m.y0.push_back(r + row * pitch);
      m.radius.push_back(r);
      m.particle_type.push_back((row / 20 + k / 20) % 7 == 0 ? 1 : 0);
    }
  for (int row = 0; row < n; ++row)
    for (int k = 0; k < n; ++k) {
      const int p = row * n + k;
      if (k + 1 < n) m.beam_i.push_back(p), m.beam_j.push_back(p + 1);
      if (row + 1 < n) m.beam_i.push_back(p), m.beam_j.push_back(p + n);
    }
  m.beam_type.assign(m.beam_i.size(), 0);
  m.left = 0, m.right = n * d + r, m.bottom = 0, m.top = (n - 1) * pitch + d;
  m.nominal_width = m.right, m.nominal_height = m.top, m.thickness = 0.05;
  RunSnapshot s;
  const size_t np = m.np(), nb = m.nb();
  s.step = 1000, s.time = 1e-3, s.platen_displacement = 1e-4, s.load = 5e4;
  s.ux.resize(np), s.uy.resize(np), s.theta.assign(np, 0), s.vx.resize(np), s.vy.resize(np), s.omega.assign(np, 0);
  for (size_t p = 0; p < np; ++p) {
    const double x = m.x0[p] / m.right - 0.5, y = m.y0[p] / m.top;
    s.ux[p] = 1e-5 * x, s.uy[p] = -1e-4 * y, s.vx[p] = 0.01 * x, s.vy[p] = -0.05 * y;
  }
  s.beam_status.assign(nb, 0);
  for (size_t b = 0; b < nb; b += 37) s.beam_status[b] = b % 3 ? 1 : 2;  // ~2.7% broken
  run.snapshots.push_back({0, s.step, s.time, s.platen_displacement, s.load, 0, "none"});
  run.break_step.assign(nb, 500);
  run.first_break_step = 0, run.last_step = 1000, run.diameter = d;

  std::printf("%zu particles, %zu beams (%zu broken), %d x %d px\n", np, nb, nb / 37 + 1, size, size);
  clk::time_point t = clk::now();
  GlContext gl;
  std::printf("context: %.3f s (point sprites: %s, max size %d)\n", since(t), gl.point_sprites() ? "yes" : "no", gl.max_size());
  const Box world = world_box(run, {&s}, 1.0);
  for (int tri = 0; tri < 2; ++tri) {
    gl.force_triangle_discs(tri == 1);
    for (FrameKind kind : {FrameKind::crack, FrameKind::velocity}) {
      const FrameSpec f = plan_frame(run, world, size, size, kind, FrameStyle{}, true, true);
      for (int rep = 0; rep < 3; ++rep) {
        t = clk::now();
        const Image im = draw_frame(gl, run, s, 0, "(a)", f, kind, FrameStyle{});
        const double t_draw = since(t);
        t = clk::now();
        const std::string path = std::string("/tmp/bp2d_bench_") + (kind == FrameKind::crack ? "crack" : "velocity") +
                                 (tri ? "_tri" : "") + ".png";
        write_png(path, im);
        std::printf("%-8s discs as %-9s: frame %.3f s, png %.3f s\n", kind == FrameKind::crack ? "crack" : "velocity",
                    tri ? "triangles" : "sprites", t_draw, since(t));
      }
    }
  }
  return 0;
}
