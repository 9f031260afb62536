// SPDX-License-Identifier: MIT
// Text labels: FreeType renders DejaVu Sans glyphs (anti-aliased, grey levels) onto an Image.
//
// The fonts come from Debian's fonts-dejavu-core (/usr/share/fonts/truetype/dejavu/); the
// environment variable BP2D_FONT_DIR points elsewhere. Without the font the images are drawn
// without text and a one-line warning goes to stderr once.
#pragma once

#include <string>

#include "render/image.h"

namespace bp2d::render {

enum class Align { left, centre, right };
enum class Weight { regular, bold };

struct TextStyle {
  int px = 14;  // pixel size (em height)
  Rgb colour = {30, 30, 30};
  Weight weight = Weight::regular;
  Align align = Align::left;
};

// width in pixels of a UTF-8 string; ascent/descent of the face at that size (both positive)
double text_width(const std::string& s, const TextStyle& st);
double text_ascent(const TextStyle& st);
double text_descent(const TextStyle& st);
inline double text_height(const TextStyle& st) { return text_ascent(st) + text_descent(st); }

// draws with the baseline at y; x is the left end, centre or right end by st.align
void draw_text(Image& im, double x, double y, const std::string& s, const TextStyle& st);
// the same over a white halo `halo` pixels wide, to stay readable over lines
void draw_text_halo(Image& im, double x, double y, const std::string& s, const TextStyle& st, int halo);
// draws rotated a quarter turn anticlockwise (reads bottom to top); (x, y) is the baseline's
// start for Align::left, its middle for Align::centre
void draw_text_up(Image& im, double x, double y, const std::string& s, const TextStyle& st);

bool fonts_available();

}  // namespace bp2d::render
