// SPDX-License-Identifier: MIT
// Shapes drawn elsewhere (specimen.shape.svg): the `d` attribute of every <path> of an SVG file,
// flattened to polygons. Every subpath (from an M to the next M or the end) is one closed
// polygon: the first subpath of the first path is the outline, every other subpath (of any
// path) a hole. Commands M, L, H, V, Z, A (elliptical arcs) and C, S, Q, T (Bezier curves), in
// absolute and relative form; curves are cut into chords that stray at most `tolerance` from
// them. The y axis is turned up (SVG's points down) and the drawing moved so that its lower-left
// corner is the specimen frame's origin; `scale` turns user units into metres. Transforms are
// refused (Inkscape: Path > Object to Path and "Apply transforms" bakes them in).
#pragma once

#include <string>

#include "engine/setup/shape.h"

namespace bp2d {

// Fills s.outline and s.holes from the file; throws CaseError naming `key` on a file it cannot read.
void read_svg_shape(const std::string& path, double scale, double tolerance, const std::string& key, ShapeSpec& s);
// The same from the file's text (tests).
void parse_svg_shape(const std::string& text, double scale, double tolerance, const std::string& key, ShapeSpec& s);

}  // namespace bp2d
