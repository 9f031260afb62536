// SPDX-License-Identifier: MIT
#include "render/text.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <memory>
#include <tuple>
#include <vector>

#include <ft2build.h>
#include FT_FREETYPE_H

namespace bp2d::render {
namespace {

struct Glyph {
  int left = 0, top = 0, w = 0, h = 0;  // bitmap offset from the pen (top is up from the baseline)
  double advance = 0;                   // pixels
  std::vector<uint8_t> a;               // coverage, w * h
  unsigned index = 0;
};

class Faces {
 public:
  static Faces& get() {
    static Faces f;
    return f;
  }
  bool ok() const { return face_[0] != nullptr; }

  const Glyph& glyph(Weight wt, int px, char32_t cp) {
    const auto key = std::make_tuple(static_cast<int>(wt), px, cp);
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    Glyph g;
    FT_Face f = face(wt);
    if (f) {
      FT_Set_Pixel_Sizes(f, 0, static_cast<FT_UInt>(px));
      g.index = FT_Get_Char_Index(f, cp);
      if (FT_Load_Glyph(f, g.index, FT_LOAD_RENDER | FT_LOAD_TARGET_LIGHT) == 0) {
        const FT_GlyphSlot s = f->glyph;
        g.left = s->bitmap_left, g.top = s->bitmap_top;
        g.w = static_cast<int>(s->bitmap.width), g.h = static_cast<int>(s->bitmap.rows);
        g.advance = s->advance.x / 64.0;
        g.a.resize(static_cast<size_t>(g.w) * g.h);
        for (int j = 0; j < g.h; ++j)
          for (int i = 0; i < g.w; ++i) g.a[static_cast<size_t>(j) * g.w + i] = s->bitmap.buffer[j * s->bitmap.pitch + i];
      }
    } else {
      g.advance = 0.55 * px;  // layout still works without a font
    }
    return cache_.emplace(key, std::move(g)).first->second;
  }

  double kerning(Weight wt, int px, unsigned left, unsigned right) {
    FT_Face f = face(wt);
    if (!f || !FT_HAS_KERNING(f) || !left || !right) return 0;
    FT_Set_Pixel_Sizes(f, 0, static_cast<FT_UInt>(px));
    FT_Vector k;
    if (FT_Get_Kerning(f, left, right, FT_KERNING_DEFAULT, &k)) return 0;
    return k.x / 64.0;
  }

  double ascent(Weight wt, int px) {
    FT_Face f = face(wt);
    if (!f) return 0.8 * px;
    return px * static_cast<double>(f->ascender) / f->units_per_EM;
  }
  double descent(Weight wt, int px) {
    FT_Face f = face(wt);
    if (!f) return 0.2 * px;
    return -px * static_cast<double>(f->descender) / f->units_per_EM;
  }

 private:
  Faces() {
    const char* env = std::getenv("BP2D_FONT_DIR");
    const std::string dir = env && *env ? env : "/usr/share/fonts/truetype/dejavu";
    if (FT_Init_FreeType(&lib_) != 0) {
      lib_ = nullptr;
      std::fprintf(stderr, "bp2d: warning: FreeType failed to start; images have no text\n");
      return;
    }
    const std::string names[2] = {dir + "/DejaVuSans.ttf", dir + "/DejaVuSans-Bold.ttf"};
    for (int k = 0; k < 2; ++k)
      if (FT_New_Face(lib_, names[k].c_str(), 0, &face_[k]) != 0) face_[k] = nullptr;
    if (!face_[0])
      std::fprintf(stderr,
                   "bp2d: warning: font %s not found (apt-get install fonts-dejavu-core); images have no text\n",
                   names[0].c_str());
  }
  ~Faces() {
    cache_.clear();
    for (FT_Face f : face_)
      if (f) FT_Done_Face(f);
    if (lib_) FT_Done_FreeType(lib_);
  }
  FT_Face face(Weight wt) const { return wt == Weight::bold && face_[1] ? face_[1] : face_[0]; }

  FT_Library lib_ = nullptr;
  FT_Face face_[2] = {nullptr, nullptr};
  std::map<std::tuple<int, int, char32_t>, Glyph> cache_;
};

std::u32string decode_utf8(const std::string& s) {
  std::u32string out;
  for (size_t i = 0; i < s.size();) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    char32_t cp = c;
    int extra = 0;
    if (c >= 0xF0) cp = c & 0x07, extra = 3;
    else if (c >= 0xE0) cp = c & 0x0F, extra = 2;
    else if (c >= 0xC0) cp = c & 0x1F, extra = 1;
    ++i;
    for (int k = 0; k < extra && i < s.size(); ++k, ++i) cp = (cp << 6) | (static_cast<unsigned char>(s[i]) & 0x3F);
    out.push_back(cp);
  }
  return out;
}

// lays the string out at integer pen positions and calls f(glyph, pen_x) for each glyph
template <class F>
double layout(const std::string& s, const TextStyle& st, F&& f) {
  Faces& faces = Faces::get();
  double pen = 0;
  unsigned prev = 0;
  for (char32_t cp : decode_utf8(s)) {
    const Glyph& g = faces.glyph(st.weight, st.px, cp);
    pen += faces.kerning(st.weight, st.px, prev, g.index);
    f(g, std::lround(pen));
    pen += g.advance;
    prev = g.index;
  }
  return pen;
}

}  // namespace

bool fonts_available() { return Faces::get().ok(); }

double text_width(const std::string& s, const TextStyle& st) {
  return layout(s, st, [](const Glyph&, long) {});
}
double text_ascent(const TextStyle& st) { return Faces::get().ascent(st.weight, st.px); }
double text_descent(const TextStyle& st) { return Faces::get().descent(st.weight, st.px); }

// a text position from a damaged run's numbers can be anywhere: far outside, nothing shows
bool placeable(double x, double y) { return std::abs(x) < 1e9 && std::abs(y) < 1e9; }

void draw_text(Image& im, double x, double y, const std::string& s, const TextStyle& st) {
  if (!fonts_available() || !placeable(x, y)) return;
  double x0 = x;
  if (st.align != Align::left) {
    const double w = text_width(s, st);
    x0 -= st.align == Align::centre ? 0.5 * w : w;
  }
  const long ox = std::lround(x0), oy = std::lround(y);
  layout(s, st, [&](const Glyph& g, long pen) {
    for (int j = 0; j < g.h; ++j)
      for (int i = 0; i < g.w; ++i) {
        const uint8_t a = g.a[static_cast<size_t>(j) * g.w + i];
        if (a) im.blend(static_cast<int>(ox + pen + g.left + i), static_cast<int>(oy - g.top + j), st.colour, a / 255.f);
      }
  });
}

void draw_text_halo(Image& im, double x, double y, const std::string& s, const TextStyle& st, int halo) {
  TextStyle white = st;
  white.colour = kWhite;
  for (int dy = -halo; dy <= halo; ++dy)
    for (int dx = -halo; dx <= halo; ++dx)
      if ((dx || dy) && dx * dx + dy * dy <= halo * halo + 1) draw_text(im, x + dx, y + dy, s, white);
  draw_text(im, x, y, s, st);
}

void draw_text_up(Image& im, double x, double y, const std::string& s, const TextStyle& st) {
  if (!fonts_available() || !placeable(x, y)) return;
  double along = 0;  // distance along the (upward) baseline from (x, y) to the text start
  if (st.align != Align::left) {
    const double w = text_width(s, st);
    along = st.align == Align::centre ? -0.5 * w : -w;
  }
  const long ox = std::lround(x), oy = std::lround(y - along);
  // unrotated glyph pixel (u right, v down from the baseline) goes to (ox + v, oy - u)
  layout(s, st, [&](const Glyph& g, long pen) {
    for (int j = 0; j < g.h; ++j)
      for (int i = 0; i < g.w; ++i) {
        const uint8_t a = g.a[static_cast<size_t>(j) * g.w + i];
        const long u = pen + g.left + i, v = j - g.top;
        if (a) im.blend(static_cast<int>(ox + v), static_cast<int>(oy - u - 1), st.colour, a / 255.f);
      }
  });
}

}  // namespace bp2d::render
