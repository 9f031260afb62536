// SPDX-License-Identifier: MIT
#include "engine/setup/svg_path.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include "engine/setup/case.h"

namespace bp2d {
namespace {

constexpr size_t kMaxSvgBytes = 16u << 20;

// The path data's tokens: command letters and numbers ("1.5.5" is 1.5 and .5, "1-2" is 1 and -2).
class PathLexer {
 public:
  PathLexer(const std::string& d, const std::string& key) : d_(d), key_(key) {}
  void skip() {
    while (i_ < d_.size() && (std::isspace(static_cast<unsigned char>(d_[i_])) || d_[i_] == ',')) ++i_;
  }
  bool done() { return skip(), i_ >= d_.size(); }
  bool at_command() { return !done() && std::isalpha(static_cast<unsigned char>(d_[i_])) && d_[i_] != 'e' && d_[i_] != 'E'; }
  char command() { return d_[i_++]; }
  bool at_number() {
    if (done()) return false;
    const char c = d_[i_];
    return std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.';
  }
  double number() {
    skip();
    const char* start = d_.c_str() + i_;
    char* end = nullptr;
    const double v = std::strtod(start, &end);
    if (end == start || !std::isfinite(v))
      throw CaseError(key_ + ": the path data has no number at character " + std::to_string(i_) + " of its d attribute");
    i_ += static_cast<size_t>(end - start);
    return v;
  }
  // an arc's flags may be written without separators ("a1 1 0 014 4")
  int flag() {
    skip();
    if (i_ < d_.size() && (d_[i_] == '0' || d_[i_] == '1')) return d_[i_++] - '0';
    throw CaseError(key_ + ": an arc flag (0 or 1) was expected at character " + std::to_string(i_) + " of the path data");
  }

 private:
  const std::string& d_;
  const std::string& key_;
  size_t i_ = 0;
};

struct Flattener {
  double tolerance;
  std::vector<ShapePolygon> polygons;  // in SVG user units, y down
  ShapePolygon current;
  void line(double x, double y) {
    if (current.empty() || current.back().x != x || current.back().y != y) current.push_back({x, y});
  }
  void close() {
    if (current.size() > 1 && current.front().x == current.back().x && current.front().y == current.back().y) current.pop_back();
    if (!current.empty()) polygons.push_back(current);
    current.clear();
  }
  // chords of a Bezier curve (3 or 4 control points): n such that the bound on the chord's
  // deviation, max|B''| / (8 n^2), is within tolerance
  void bezier(const ShapePoint* p, int order) {
    double m = 0;
    for (int k = 0; k + 2 <= order; ++k)
      m = std::max(m, std::hypot(p[k].x - 2 * p[k + 1].x + p[k + 2].x, p[k].y - 2 * p[k + 1].y + p[k + 2].y));
    m *= order * (order - 1);  // |B''| <= n (n - 1) max |second difference|
    const int n = std::clamp(static_cast<int>(std::ceil(std::sqrt(m / (8 * tolerance)))), 1, 10000);
    for (int k = 1; k <= n; ++k) {
      const double t = double(k) / n, u = 1 - t;
      double x, y;
      if (order == 2) {
        x = u * u * p[0].x + 2 * u * t * p[1].x + t * t * p[2].x;
        y = u * u * p[0].y + 2 * u * t * p[1].y + t * t * p[2].y;
      } else {
        x = u * u * u * p[0].x + 3 * u * u * t * p[1].x + 3 * u * t * t * p[2].x + t * t * t * p[3].x;
        y = u * u * u * p[0].y + 3 * u * u * t * p[1].y + 3 * u * t * t * p[2].y + t * t * t * p[3].y;
      }
      line(x, y);
    }
  }
  // SVG's endpoint arc (implementation notes F.6.5) in chords of sagitta <= tolerance
  void arc(double x0, double y0, double rx, double ry, double phi_deg, int large, int sweep, double x1, double y1) {
    if (x0 == x1 && y0 == y1) return;
    rx = std::abs(rx), ry = std::abs(ry);
    if (rx == 0 || ry == 0) return line(x1, y1);
    const double phi = phi_deg * std::numbers::pi / 180, c = std::cos(phi), s = std::sin(phi);
    const double dx = 0.5 * (x0 - x1), dy = 0.5 * (y0 - y1);
    const double xp = c * dx + s * dy, yp = -s * dx + c * dy;
    const double lambda = xp * xp / (rx * rx) + yp * yp / (ry * ry);
    if (lambda > 1) rx *= std::sqrt(lambda), ry *= std::sqrt(lambda);
    const double num = rx * rx * ry * ry - rx * rx * yp * yp - ry * ry * xp * xp;
    const double den = rx * rx * yp * yp + ry * ry * xp * xp;
    double k = den > 0 ? std::sqrt(std::max(0.0, num / den)) : 0;
    if (large == sweep) k = -k;
    const double cxp = k * rx * yp / ry, cyp = -k * ry * xp / rx;
    const double cx = c * cxp - s * cyp + 0.5 * (x0 + x1), cy = s * cxp + c * cyp + 0.5 * (y0 + y1);
    auto angle = [](double ux, double uy, double vx, double vy) { return std::atan2(ux * vy - uy * vx, ux * vx + uy * vy); };
    const double t1 = angle(1, 0, (xp - cxp) / rx, (yp - cyp) / ry);
    double dt = angle((xp - cxp) / rx, (yp - cyp) / ry, (-xp - cxp) / rx, (-yp - cyp) / ry);
    if (!sweep && dt > 0) dt -= 2 * std::numbers::pi;
    if (sweep && dt < 0) dt += 2 * std::numbers::pi;
    // sagitta R (1 - cos(step / 2)) <= tolerance on the larger radius
    const double R = std::max(rx, ry), step = R > tolerance ? 2 * std::acos(1 - tolerance / R) : std::numbers::pi / 2;
    const int n = std::clamp(static_cast<int>(std::ceil(std::abs(dt) / step)), 1, 10000);
    for (int j = 1; j < n; ++j) {
      const double t = t1 + dt * j / n;
      line(cx + c * rx * std::cos(t) - s * ry * std::sin(t), cy + s * rx * std::cos(t) + c * ry * std::sin(t));
    }
    line(x1, y1);
  }
};

void flatten_path(const std::string& d, Flattener& f, const std::string& key) {
  PathLexer lex(d, key);
  double x = 0, y = 0, sx = 0, sy = 0;   // current point, subpath start
  double cx = 0, cy = 0;                 // last control point (S, T)
  char last = 0;
  char cmd = 0;
  while (!lex.done()) {
    if (lex.at_command()) cmd = lex.command();
    else if (cmd == 0) throw CaseError(key + ": the path data must start with a command (M)");
    const bool rel = std::islower(static_cast<unsigned char>(cmd));
    const char C = static_cast<char>(std::toupper(static_cast<unsigned char>(cmd)));
    const double ox = rel ? x : 0, oy = rel ? y : 0;
    switch (C) {
      case 'M': {
        f.close();
        x = ox + lex.number(), y = oy + lex.number();
        sx = x, sy = y;
        f.line(x, y);
        cmd = rel ? 'l' : 'L';  // further pairs are line-tos
        break;
      }
      case 'L': x = ox + lex.number(), y = oy + lex.number(), f.line(x, y); break;
      case 'H': x = ox + lex.number(), f.line(x, y); break;
      case 'V': y = oy + lex.number(), f.line(x, y); break;
      case 'Z':
        x = sx, y = sy;
        f.close();
        break;
      case 'C':
      case 'S': {
        ShapePoint p[4] = {{x, y}, {}, {}, {}};
        if (C == 'C') p[1] = {ox + lex.number(), oy + lex.number()};
        else p[1] = (last == 'C' || last == 'S') ? ShapePoint{2 * x - cx, 2 * y - cy} : ShapePoint{x, y};
        p[2] = {ox + lex.number(), oy + lex.number()};
        p[3] = {ox + lex.number(), oy + lex.number()};
        f.bezier(p, 3);
        cx = p[2].x, cy = p[2].y, x = p[3].x, y = p[3].y;
        break;
      }
      case 'Q':
      case 'T': {
        ShapePoint p[3] = {{x, y}, {}, {}};
        if (C == 'Q') p[1] = {ox + lex.number(), oy + lex.number()};
        else p[1] = (last == 'Q' || last == 'T') ? ShapePoint{2 * x - cx, 2 * y - cy} : ShapePoint{x, y};
        p[2] = {ox + lex.number(), oy + lex.number()};
        f.bezier(p, 2);
        cx = p[1].x, cy = p[1].y, x = p[2].x, y = p[2].y;
        break;
      }
      case 'A': {
        const double rx = lex.number(), ry = lex.number(), phi = lex.number();
        const int large = lex.flag(), sweep = lex.flag();
        const double x1 = ox + lex.number(), y1 = oy + lex.number();
        f.arc(x, y, rx, ry, phi, large, sweep, x1, y1);
        x = x1, y = y1;
        break;
      }
      default:
        throw CaseError(key + ": path command '" + std::string(1, cmd) +
                        "' is not one bp2d reads (M, L, H, V, Z, C, S, Q, T, A)");
    }
    last = C;
    if (C == 'Z') {
      // a command must follow Z
      if (!lex.done() && !lex.at_command()) throw CaseError(key + ": numbers follow a Z in the path data; start a new subpath with M");
    }
  }
  f.close();
}

// the value of attribute `name` in the tag text (quoted with ' or ")
bool attribute(const std::string& tag, const std::string& name, std::string& value) {
  for (size_t at = tag.find(name); at != std::string::npos; at = tag.find(name, at + 1)) {
    if (at > 0 && !std::isspace(static_cast<unsigned char>(tag[at - 1]))) continue;
    size_t k = at + name.size();
    while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    if (k >= tag.size() || tag[k] != '=') continue;
    ++k;
    while (k < tag.size() && std::isspace(static_cast<unsigned char>(tag[k]))) ++k;
    if (k >= tag.size() || (tag[k] != '"' && tag[k] != '\'')) continue;
    const size_t end = tag.find(tag[k], k + 1);
    if (end == std::string::npos) return false;
    value = tag.substr(k + 1, end - k - 1);
    return true;
  }
  return false;
}

}  // namespace

void parse_svg_shape(const std::string& text, double scale, double tolerance, const std::string& key, ShapeSpec& s) {
  if (text.find("transform") != std::string::npos)
    throw CaseError(key + ": the SVG has a transform attribute, which bp2d does not apply; bake it into the paths "
                          "(Inkscape: Path > Object to Path, with transforms applied) or remove it");
  Flattener f{tolerance / scale, {}, {}};
  int paths = 0;
  for (size_t at = text.find("<path"); at != std::string::npos; at = text.find("<path", at + 5)) {
    const size_t end = text.find('>', at);
    if (end == std::string::npos) break;
    const std::string tag = text.substr(at, end - at);
    std::string d;
    if (!attribute(tag, "d", d)) continue;
    flatten_path(d, f, key + " (path " + std::to_string(paths) + ")");
    ++paths;
  }
  if (paths == 0 || f.polygons.empty())
    throw CaseError(key + ": no <path> with a d attribute in the SVG; draw the outline as a path (Inkscape: Path > Object to Path)");
  // y up, the lower-left corner of the drawing at the origin, in metres
  double xmin = INFINITY, ymax = -INFINITY;
  for (const ShapePolygon& p : f.polygons)
    for (const ShapePoint& q : p) xmin = std::min(xmin, q.x), ymax = std::max(ymax, q.y);
  auto place = [&](const ShapePolygon& p) {
    ShapePolygon out;
    for (const ShapePoint& q : p) out.push_back({(q.x - xmin) * scale, (ymax - q.y) * scale});
    return out;
  };
  s.outline = place(f.polygons[0]);
  s.holes.clear();
  for (size_t k = 1; k < f.polygons.size(); ++k) {
    ShapeHole h;
    h.polygon = place(f.polygons[k]);
    s.holes.push_back(std::move(h));
  }
  // the outline's own corner at the origin (the holes' points lie inside it)
  double ox = INFINITY, oy = INFINITY;
  for (const ShapePoint& q : s.outline) ox = std::min(ox, q.x), oy = std::min(oy, q.y);
  for (ShapePoint& q : s.outline) q.x -= ox, q.y -= oy;
  for (ShapeHole& h : s.holes)
    for (ShapePoint& q : h.polygon) q.x -= ox, q.y -= oy;
}

void read_svg_shape(const std::string& path, double scale, double tolerance, const std::string& key, ShapeSpec& s) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaseError(key + ": cannot open " + clip(path, 200) + "; the path is relative to the case file");
  std::ostringstream text;
  text << in.rdbuf();
  if (text.str().size() > kMaxSvgBytes) throw CaseError(key + ": " + clip(path, 200) + " is over 16 MiB; give a drawing of the specimen");
  parse_svg_shape(text.str(), scale, tolerance, key, s);
}

}  // namespace bp2d
