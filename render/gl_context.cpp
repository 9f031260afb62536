// SPDX-License-Identifier: MIT
#include "render/gl_context.h"

#define GL_GLEXT_PROTOTYPES 1
#include <GL/osmesa.h>
#include <GL/gl.h>
#include <GL/glext.h>

#if defined(__SANITIZE_ADDRESS__)
#define BP2D_LSAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define BP2D_LSAN 1
#endif
#endif
#ifdef BP2D_LSAN
#include <sanitizer/lsan_interface.h>
#endif

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>

namespace bp2d::render {

namespace {

// Mesa 22's OSMesaCreateContextAttribs allocates 480 bytes that OSMesaDestroyContext never frees
// (valgrind: "definitely lost", under OSMesaCreateContextAttribs), which LeakSanitizer reports:
// that call alone is exempt (tools/bootstrap.sh sanitize); every other leak still fails.
OSMesaContext create_context(const int* attribs) {
#ifdef BP2D_LSAN
  __lsan::ScopedDisabler mesa_keeps_it;
#endif
  OSMesaContext ctx = OSMesaCreateContextAttribs(attribs, nullptr);
  return ctx ? ctx : OSMesaCreateContextExt(OSMESA_RGBA, 0, 0, 0, nullptr);
}

GLboolean make_current(OSMesaContext ctx, void* buffer, GLsizei width, GLsizei height) {
  return OSMesaMakeCurrent(ctx, buffer, GL_UNSIGNED_BYTE, width, height);
}

std::atomic<int> g_created{0};

const char* kVertex = R"(#version 120
attribute vec2 a_pos;
attribute float a_r;
attribute vec4 a_col;
uniform vec2 u_size;
varying vec4 v_col;
varying float v_r;
varying float v_s;
void main() {
  gl_Position = vec4(a_pos.x / u_size.x * 2.0 - 1.0, 1.0 - a_pos.y / u_size.y * 2.0, 0.0, 1.0);
  v_s = 2.0 * a_r + 2.0;
  gl_PointSize = v_s;
  v_col = a_col;
  v_r = a_r;
}
)";

const char* kFragment = R"(#version 120
varying vec4 v_col;
varying float v_r;
varying float v_s;
void main() {
  float d = length(gl_PointCoord - vec2(0.5)) * v_s;
  float a = clamp(v_r + 0.5 - d, 0.0, 1.0);
  if (a <= 0.0) discard;
  gl_FragColor = vec4(v_col.rgb, v_col.a * a);
}
)";

GLuint compile(GLenum type, const char* src) {
  const GLuint s = glCreateShader(type);
  glShaderSource(s, 1, &src, nullptr);
  glCompileShader(s);
  GLint ok = 0;
  glGetShaderiv(s, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    glDeleteShader(s);
    return 0;
  }
  return s;
}

}  // namespace

int gl_contexts_created() { return g_created.load(); }

struct GlContext::Impl {
  OSMesaContext ctx = nullptr;
  std::vector<uint8_t> dummy = std::vector<uint8_t>(4 * 4 * 4);
  GLuint program = 0;
  GLint u_size = -1;
  float max_point = 0;
  int max_size = 0;
  int samples = 0;
  bool force_triangles = false;
  // framebuffers: multisampled (drawn into) and single-sampled (resolved, read back)
  GLuint fbo_ms = 0, rb_ms = 0, fbo = 0, rb = 0;
  int fb_w = 0, fb_h = 0;

  void make_framebuffers(int w, int h) {
    if (w == fb_w && h == fb_h) return;
    free_framebuffers();
    glGenFramebuffers(1, &fbo);
    glGenRenderbuffers(1, &rb);
    glBindRenderbuffer(GL_RENDERBUFFER, rb);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE)
      throw std::runtime_error("OpenGL: cannot make a " + std::to_string(w) + " x " + std::to_string(h) +
                               " framebuffer");
    if (samples > 1) {
      glGenFramebuffers(1, &fbo_ms);
      glGenRenderbuffers(1, &rb_ms);
      glBindRenderbuffer(GL_RENDERBUFFER, rb_ms);
      glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
      glBindFramebuffer(GL_FRAMEBUFFER, fbo_ms);
      glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_ms);
      if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
        // no multisampling at this size: draw aliased rather than fail
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glDeleteFramebuffers(1, &fbo_ms);
        glDeleteRenderbuffers(1, &rb_ms);
        fbo_ms = rb_ms = 0;
      }
    }
    fb_w = w, fb_h = h;
  }
  void free_framebuffers() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (fbo_ms) glDeleteFramebuffers(1, &fbo_ms), glDeleteRenderbuffers(1, &rb_ms);
    if (fbo) glDeleteFramebuffers(1, &fbo), glDeleteRenderbuffers(1, &rb);
    fbo_ms = rb_ms = fbo = rb = 0;
    fb_w = fb_h = 0;
  }
};

GlContext::GlContext() : d_(std::make_unique<Impl>()) {
  const int attribs[] = {OSMESA_FORMAT,         OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                         OSMESA_ACCUM_BITS,     0,           OSMESA_PROFILE,    OSMESA_COMPAT_PROFILE,
                         0};
  d_->ctx = create_context(attribs);
  if (!d_->ctx) throw std::runtime_error("OSMesa: cannot create an offscreen OpenGL context");
  ++g_created;
  if (!make_current(d_->ctx, d_->dummy.data(), 4, 4)) {
    OSMesaDestroyContext(d_->ctx);
    throw std::runtime_error("OSMesa: cannot make the offscreen OpenGL context current");
  }
  GLint v = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &v);
  d_->max_size = v;
  glGetIntegerv(GL_MAX_VIEWPORT_DIMS, &v);  // first of two values
  d_->max_size = std::min(d_->max_size, v);
  GLint samples = 0;
  glGetIntegerv(GL_MAX_SAMPLES, &samples);
  d_->samples = std::min(4, static_cast<int>(samples));
  GLfloat range[2] = {1, 1};
  glGetFloatv(GL_ALIASED_POINT_SIZE_RANGE, range);
  d_->max_point = range[1];

  const GLuint vs = compile(GL_VERTEX_SHADER, kVertex), fs = compile(GL_FRAGMENT_SHADER, kFragment);
  if (vs && fs) {
    const GLuint p = glCreateProgram();
    glAttachShader(p, vs);
    glAttachShader(p, fs);
    glBindAttribLocation(p, 0, "a_pos");
    glBindAttribLocation(p, 1, "a_r");
    glBindAttribLocation(p, 2, "a_col");
    glLinkProgram(p);
    GLint ok = 0;
    glGetProgramiv(p, GL_LINK_STATUS, &ok);
    if (ok) {
      d_->program = p;
      d_->u_size = glGetUniformLocation(p, "u_size");
    } else {
      glDeleteProgram(p);
    }
  }
  if (vs) glDeleteShader(vs);
  if (fs) glDeleteShader(fs);
  while (glGetError() != GL_NO_ERROR) {
  }
}

GlContext::~GlContext() {
  if (d_->ctx) {
    make_current(d_->ctx, d_->dummy.data(), 4, 4);
    d_->free_framebuffers();
    if (d_->program) glDeleteProgram(d_->program);
    OSMesaDestroyContext(d_->ctx);
  }
}

int GlContext::max_size() const { return d_->max_size; }
bool GlContext::point_sprites() const { return d_->program != 0 && !d_->force_triangles; }
void GlContext::force_triangle_discs(bool on) { d_->force_triangles = on; }

Image GlContext::draw(const GlScene& sc) {
  if (sc.w <= 0 || sc.h <= 0 || sc.w > d_->max_size || sc.h > d_->max_size)
    throw std::runtime_error("image of " + std::to_string(sc.w) + " x " + std::to_string(sc.h) +
                             " pixels: OpenGL draws at most " + std::to_string(d_->max_size) + " a side");
  make_current(d_->ctx, d_->dummy.data(), 4, 4);
  d_->make_framebuffers(sc.w, sc.h);
  glBindFramebuffer(GL_FRAMEBUFFER, d_->fbo_ms ? d_->fbo_ms : d_->fbo);
  glViewport(0, 0, sc.w, sc.h);
  glClearColor(sc.background.r / 255.f, sc.background.g / 255.f, sc.background.b / 255.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT);
  glDisable(GL_DEPTH_TEST);
  glDisable(GL_CULL_FACE);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);

  // discs that fit in a point sprite, and the rest as triangle fans
  std::vector<GlVertex> fans;
  const bool sprites = point_sprites();
  std::vector<GlDisc> points;
  if (sprites) points.reserve(sc.discs.size());
  for (const GlDisc& c : sc.discs) {
    if (sprites && 2 * c.r + 2 <= d_->max_point) {
      points.push_back(c);
      continue;
    }
    // clamped before the cast: a disc far larger than the image must not overflow it
    const int n = static_cast<int>(std::clamp(std::ceil(2 * M_PI * c.r / 3.0), 12.0, 256.0));
    for (int k = 0; k < n; ++k) {
      const double a0 = 2 * M_PI * k / n, a1 = 2 * M_PI * (k + 1) / n;
      GlVertex v0{c.x, c.y, {c.rgba[0], c.rgba[1], c.rgba[2], c.rgba[3]}};
      GlVertex v1 = v0, v2 = v0;
      v1.x = c.x + c.r * static_cast<float>(std::cos(a0)), v1.y = c.y + c.r * static_cast<float>(std::sin(a0));
      v2.x = c.x + c.r * static_cast<float>(std::cos(a1)), v2.y = c.y + c.r * static_cast<float>(std::sin(a1));
      fans.push_back(v0), fans.push_back(v1), fans.push_back(v2);
    }
  }

  if (!points.empty()) {
    glUseProgram(d_->program);
    glUniform2f(d_->u_size, static_cast<float>(sc.w), static_cast<float>(sc.h));
    glEnable(GL_PROGRAM_POINT_SIZE);
    glEnable(GL_POINT_SPRITE);
    glEnableVertexAttribArray(0);
    glEnableVertexAttribArray(1);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(0, 2, GL_FLOAT, GL_FALSE, sizeof(GlDisc), &points[0].x);
    glVertexAttribPointer(1, 1, GL_FLOAT, GL_FALSE, sizeof(GlDisc), &points[0].r);
    glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, sizeof(GlDisc), &points[0].rgba);
    glDrawArrays(GL_POINTS, 0, static_cast<GLsizei>(points.size()));
    glDisableVertexAttribArray(0);
    glDisableVertexAttribArray(1);
    glDisableVertexAttribArray(2);
    glUseProgram(0);
  }

  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, sc.w, sc.h, 0, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
  glEnableClientState(GL_VERTEX_ARRAY);
  glEnableClientState(GL_COLOR_ARRAY);
  for (const std::vector<GlVertex>* tri : {static_cast<const std::vector<GlVertex>*>(&fans), &sc.triangles}) {
    if (tri->empty()) continue;
    glVertexPointer(2, GL_FLOAT, sizeof(GlVertex), &(*tri)[0].x);
    glColorPointer(4, GL_UNSIGNED_BYTE, sizeof(GlVertex), &(*tri)[0].rgba);
    glDrawArrays(GL_TRIANGLES, 0, static_cast<GLsizei>(tri->size()));
  }
  glDisableClientState(GL_VERTEX_ARRAY);
  glDisableClientState(GL_COLOR_ARRAY);

  if (d_->fbo_ms) {
    glBindFramebuffer(GL_READ_FRAMEBUFFER, d_->fbo_ms);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, d_->fbo);
    glBlitFramebuffer(0, 0, sc.w, sc.h, 0, 0, sc.w, sc.h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  }
  glBindFramebuffer(GL_READ_FRAMEBUFFER, d_->fbo);
  std::vector<uint8_t> rgba(static_cast<size_t>(sc.w) * sc.h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, sc.w, sc.h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  const GLenum err = glGetError();
  if (err != GL_NO_ERROR) throw std::runtime_error("OpenGL error " + std::to_string(err) + " while drawing");

  Image im(sc.w, sc.h);
  for (int j = 0; j < sc.h; ++j) {
    const uint8_t* src = &rgba[static_cast<size_t>(sc.h - 1 - j) * sc.w * 4];
    uint8_t* dst = &im.px[static_cast<size_t>(j) * sc.w * 3];
    for (int i = 0; i < sc.w; ++i) dst[3 * i] = src[4 * i], dst[3 * i + 1] = src[4 * i + 1], dst[3 * i + 2] = src[4 * i + 2];
  }
  return im;
}

}  // namespace bp2d::render
