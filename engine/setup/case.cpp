// SPDX-License-Identifier: MIT
#include "engine/setup/case.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>
#include <tuple>
#include <sstream>

#include <nlohmann/json.hpp>

#include "engine/setup/packing.h"
#include "engine/setup/specimen.h"
#include "engine/setup/svg_path.h"

namespace bp2d {
namespace {

using json = nlohmann::json;

// a key path as written by the user: it can be any length and hold anything
constexpr size_t kKeyChars = 100;

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw CaseError(clip(key, kKeyChars) + ": " + what);
}

// a newline or terminal control in a message would break the one-line rule
std::string escape_controls(const std::string& s) {
  std::string out;
  for (unsigned char ch : s) {
    if (ch < 0x20 || ch == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", ch);
      out += buf;
    } else {
      out += static_cast<char>(ch);
    }
    if (out.size() > kMaxMessageChars) break;  // cut below anyway
  }
  return out;
}

// nlohmann's own check, so that what passes here never makes a later dump() throw
bool valid_utf8(const std::string& s) {
  try {
    (void)json(s).dump();
    return true;
  } catch (const json::type_error&) {
    return false;
  }
}

// Walks one JSON object, reading known keys and rejecting the rest.
class Reader {
 public:
  Reader(const json& obj, std::string path) : obj_(obj), path_(std::move(path)) {
    if (!obj_.is_object()) fail(path_.empty() ? "case" : path_, "must be a JSON object");
  }
  ~Reader() noexcept(false) {
    if (std::uncaught_exceptions()) return;
    for (auto it = obj_.begin(); it != obj_.end(); ++it) {
      if (!known_.count(it.key())) {
        std::string list;
        for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
        fail(key(it.key()), "unknown key; known keys here are: " + list);
      }
    }
  }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  bool has(const std::string& k) {
    known_.insert(k);
    return obj_.contains(k);
  }
  const json& sub(const std::string& k) {
    known_.insert(k);
    static const json empty = json::object();
    return obj_.contains(k) ? obj_.at(k) : empty;
  }
  void number(const std::string& k, double& out, double lo, double hi, bool lo_open,
              const std::string& unit) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    if (!v.is_number()) fail(key(k), "must be a number" + unit_hint(unit) + ", got " + quote_value(v));
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || (lo_open && x == lo) || x > hi) {
      std::ostringstream s;
      s << "must be " << (lo_open ? "> " : ">= ") << lo;
      if (std::isfinite(hi)) s << " and <= " << hi;
      s << unit_hint(unit) << ", got " << quote_value(v);
      fail(key(k), s.str());
    }
    out = x;
  }
  template <class Int>
  void integer(const std::string& k, Int& out, int64_t lo, int64_t hi) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    const std::string range = "must be between " + std::to_string(lo) + " and " + std::to_string(hi);
    int64_t x = 0;
    if (v.is_number_unsigned()) {
      // above INT64_MAX a cast would wrap to a negative number
      if (v.get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) fail(key(k), range + ", got " + quote_value(v));
      x = static_cast<int64_t>(v.get<uint64_t>());
    } else if (v.is_number_integer()) {
      x = v.get<int64_t>();
    } else if (v.is_number_float()) {
      // 2e6 is a fine way to write an integer; past +-2^63 the cast would be undefined
      const double f = v.get<double>();
      if (!(std::floor(f) == f)) fail(key(k), "must be an integer, got " + quote_value(v));
      if (!(f >= -0x1p63 && f < 0x1p63)) fail(key(k), range + ", got " + quote_value(v));
      x = static_cast<int64_t>(f);
    } else {
      fail(key(k), "must be an integer, got " + quote_value(v));
    }
    if (x < lo || x > hi) fail(key(k), range + ", got " + quote_value(v));
    out = static_cast<Int>(x);
  }
  void boolean(const std::string& k, bool& out) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    if (!v.is_boolean()) fail(key(k), "must be true or false, got " + quote_value(v));
    out = v.get<bool>();
  }
  void text(const std::string& k, std::string& out) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    if (!v.is_string()) fail(key(k), "must be a string, got " + quote_value(v));
    // it reaches file names and case.json, whose dump() throws on broken UTF-8
    if (!valid_utf8(v.get_ref<const std::string&>())) fail(key(k), "is not valid UTF-8 text, got " + quote_value(v));
    out = v.get<std::string>();
  }
  template <class Enum>
  void choice(const std::string& k, Enum& out, std::initializer_list<std::pair<const char*, Enum>> opts) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    std::string names;
    for (auto& [n, e] : opts) names += (names.empty() ? "" : ", ") + std::string("\"") + n + "\"";
    if (!v.is_string()) fail(key(k), "must be one of " + names + ", got " + quote_value(v));
    for (auto& [n, e] : opts)
      if (v.get<std::string>() == n) { out = e; return; }
    fail(key(k), "must be one of " + names + ", got " + quote_value(v));
  }

 private:
  static std::string unit_hint(const std::string& unit) { return unit.empty() ? "" : " [" + unit + "]"; }
  const json& obj_;
  std::string path_;
  std::set<std::string> known_;
};

constexpr double kInf = INFINITY;

void read_material(const json& j, const std::string& path, Material& m) {
  Reader r(j, path);
  r.number("E", m.E, 0, kInf, true, "Pa");
  r.number("G", m.G, 0, kInf, true, "Pa");
  r.number("tensile_strength", m.tensile_strength, 0, kInf, true, "Pa");
  r.number("compressive_strength", m.compressive_strength, 0, kInf, true, "Pa");
  r.number("eta", m.eta, 0, kInf, false, "");
  r.number("xi", m.xi, 0, kInf, false, "");
  r.number("strength_scatter", m.strength_scatter, 0, 0.99, false, "");
  r.choice("strength_law", m.strength_law,
           {{"uniform", StrengthLaw::uniform}, {"gaussian", StrengthLaw::gaussian}, {"weibull", StrengthLaw::weibull}});
  r.number("strength_cv", m.strength_cv, 0, 1, false, "");
  r.number("weibull_modulus", m.weibull_modulus, 0, 1000, true, "");
  r.number("stiffness_cv", m.stiffness_cv, 0, 0.5, false, "");
  // a parameter of another law than the one in force would be silently ignored
  const std::pair<const char*, StrengthLaw> params[] = {
      {"strength_scatter", StrengthLaw::uniform}, {"strength_cv", StrengthLaw::gaussian},
      {"weibull_modulus", StrengthLaw::weibull}};
  for (auto [k, law] : params)
    if (j.contains(k) && m.strength_law != law)
      fail(path + "." + k, std::string("is a parameter of strength_law \"") + to_string(law) + "\", but the law here is \"" +
                               to_string(m.strength_law) + "\"; remove it or set strength_law to \"" + to_string(law) + "\"");
}

// The law's own parameter, once the material is complete (inherited from materials.matrix or not).
void check_material(const std::string& path, const Material& m) {
  if (m.strength_law == StrengthLaw::weibull && !(m.weibull_modulus > 0))
    fail(path + ".weibull_modulus", "is needed with strength_law \"weibull\" (a modulus m > 0, e.g. 6)");
}

// A list of objects at `key`, each read by `each(reader, path)`.
template <class F>
void read_list(Reader& parent, const std::string& k, size_t most, F each) {
  if (!parent.has(k)) return;
  const json& list = parent.sub(k);
  if (!list.is_array()) fail(parent.key(k), "must be a list of objects, got " + quote_value(list));
  if (list.size() > most) fail(parent.key(k), "has " + std::to_string(list.size()) + " entries, at most " + std::to_string(most) + " are taken");
  for (size_t n = 0; n < list.size(); ++n) {
    const std::string path = parent.key(k) + "[" + std::to_string(n) + "]";
    Reader r(list[n], path);
    each(r, path);
  }
}

// "line L, column C" of a byte offset into text
std::string line_column(const std::string& text, size_t pos) {
  pos = std::min(pos, text.size());
  size_t line = 1, col = 1;
  for (size_t i = 0; i < pos; ++i) text[i] == '\n' ? (++line, col = 1) : ++col;
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// Builds the json as json::parse does, refusing what a case never needs and what would hurt
// later: nesting past kMaxJsonDepth (nlohmann's dump(), copy and == recurse, so a 1e5-deep array
// overflows the stack) and duplicate keys (nlohmann keeps the last one silently). Stops at the
// first problem and records where it is; never throws.
class CheckedJsonBuilder {
 public:
  using number_integer_t = json::number_integer_t;
  using number_unsigned_t = json::number_unsigned_t;
  using number_float_t = json::number_float_t;
  using string_t = json::string_t;
  using binary_t = json::binary_t;

  enum class Problem { none, syntax, overflow, depth, duplicate };
  json root;
  Problem problem = Problem::none;
  std::string where;     // key path of the problem, e.g. specimen.width or x[0][1]
  std::string token;     // the offending text (overflow)
  std::string detail;    // nlohmann's description (syntax)
  size_t position = 0;   // byte offset of the problem (syntax, overflow)

  bool null() { return put(nullptr); }
  bool boolean(bool v) { return put(v); }
  bool number_integer(number_integer_t v) { return put(v); }
  bool number_unsigned(number_unsigned_t v) { return put(v); }
  bool number_float(number_float_t v, const string_t&) { return put(v); }
  bool string(string_t& v) { return put(std::move(v)); }
  bool binary(binary_t& v) { return put(json::binary(std::move(v))); }
  bool start_object(size_t) { return open(json::object()); }
  bool start_array(size_t) { return open(json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(string_t& k) {
    Frame& f = open_.back();
    const std::string at = (open_.size() > 1 ? "." : "") + k;
    if (!f.keys.insert(k).second) {
      f.at = at;
      return refuse(Problem::duplicate);
    }
    f.at = at;
    f.key = std::move(k);
    return true;
  }
  bool parse_error(size_t pos, const std::string& last_token, const json::exception& e) {
    position = pos;
    token = last_token;
    if (e.id == 406) return refuse(Problem::overflow);  // out_of_range.406: number overflow
    // "[json.exception.parse_error.101] parse error at line 1, column 9: ...; last read: '...'":
    // keep from "parse error", and cut what it quotes
    std::string what = e.what();
    what = what.substr(std::min(what.size(), what.find("] ") + 2));
    const size_t quoted = what.find("; last read: '");
    if (quoted != std::string::npos) what = what.substr(0, quoted) + "; last read: '" + clip(token) + "'";
    detail = clip(what, 300);
    return refuse(Problem::syntax);
  }

 private:
  struct Frame {
    json* node;
    std::string key;              // object: the key whose value comes next
    std::string at;               // path component of the element being read: ".key" or "[i]"
    std::set<std::string> keys;   // object: the keys seen
  };
  std::vector<Frame> open_;

  bool refuse(Problem p) {
    problem = p;
    where.clear();
    for (const Frame& f : open_) where += f.at;
    return false;
  }
  json* slot() {
    if (open_.empty()) return &root;
    Frame& f = open_.back();
    if (f.node->is_object()) return &(*f.node)[f.key];
    f.node->push_back(nullptr);
    return &f.node->back();
  }
  void next_element() {
    if (!open_.empty() && open_.back().node->is_array()) open_.back().at = "[" + std::to_string(open_.back().node->size()) + "]";
  }
  bool put(json&& v) {
    *slot() = std::move(v);
    next_element();
    return true;
  }
  bool open(json&& container) {
    if (open_.size() >= static_cast<size_t>(kMaxJsonDepth)) return refuse(Problem::depth);
    json* s = slot();
    *s = std::move(container);
    open_.push_back({s, "", s->is_array() ? "[0]" : "", {}});
    return true;
  }
  bool close() {
    open_.pop_back();
    next_element();
    return true;
  }
};


// ---- shapes (issue 28): specimen.shape and defects.notches' polylines --------------------------
// (engine/setup/shape.h, engine/setup/svg_path.h)

// [[x, y], ...] at `key` [m]
ShapePolygon read_points(const json& v, const std::string& key) {
  if (!v.is_array()) fail(key, "must be a list of points [[x, y], ...] [m], got " + quote_value(v));
  if (v.size() > kMaxShapePoints)
    fail(key, "has " + std::to_string(v.size()) + " points, at most " + std::to_string(kMaxShapePoints) + " are taken");
  ShapePolygon out;
  for (size_t k = 0; k < v.size(); ++k) {
    const json& q = v[k];
    if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number())
      fail(key + "[" + std::to_string(k) + "]", "must be a point [x, y] of two numbers [m], got " + quote_value(q));
    out.push_back({q[0].get<double>(), q[1].get<double>()});
  }
  return out;
}

void read_shape(Reader& specimen, SpecimenSpec& s, const std::string& base_dir) {
  if (!specimen.has("shape")) return;
  for (const char* k : {"width", "height"})
    if (specimen.has(k))
      fail(std::string("specimen.") + k, "is set by specimen.shape (the box its outline spans); remove it");
  Reader r(specimen.sub("shape"), "specimen.shape");
  ShapeSpec& sh = s.shape;
  sh.given = true;
  r.text("svg", sh.svg);
  r.number("svg_scale", sh.svg_scale, 0, kInf, true, "m per SVG unit");
  r.number("svg_tolerance", sh.svg_tolerance, 0, kInf, true, "m");
  const bool svg = r.has("svg");
  if (!svg)
    for (const char* k : {"svg_scale", "svg_tolerance"})
      if (r.has(k)) fail(std::string("specimen.shape.") + k, "applies to specimen.shape.svg only; give svg or drop it");
  if (svg) {
    if (r.has("outline") || r.has("holes"))
      fail("specimen.shape.svg", "is given with outline/holes; give the drawing or the polygons, not both");
    const double tolerance = sh.svg_tolerance > 0 ? sh.svg_tolerance : 0.1 * s.particle_diameter;
    namespace fs = std::filesystem;
    const fs::path file = fs::path(sh.svg).is_absolute() || base_dir.empty() ? fs::path(sh.svg) : fs::path(base_dir) / sh.svg;
    read_svg_shape(file.string(), sh.svg_scale, tolerance, "specimen.shape.svg", sh);
  } else {
    if (!r.has("outline")) fail("specimen.shape.outline", "is missing: a shape is {\"outline\": [[x, y], ...], \"holes\": [...]} [m] or {\"svg\": \"file.svg\"}");
    sh.outline = read_points(r.sub("outline"), "specimen.shape.outline");
    if (r.has("holes")) {
      const json& holes = r.sub("holes");
      if (!holes.is_array()) fail("specimen.shape.holes", "must be a list of polygons [[x, y], ...] or {\"circle\": [x, y, r]}");
      if (holes.size() > kMaxShapeHoles) fail("specimen.shape.holes", "has more than " + std::to_string(kMaxShapeHoles) + " holes");
      for (size_t k = 0; k < holes.size(); ++k) {
        const std::string at = "specimen.shape.holes[" + std::to_string(k) + "]";
        ShapeHole h;
        if (holes[k].is_object()) {
          Reader c(holes[k], at);
          if (!c.has("circle")) fail(at + ".circle", "is missing: a round hole is {\"circle\": [x, y, r]} [m]");
          const json& v = c.sub("circle");
          if (!v.is_array() || v.size() != 3 || !v[0].is_number() || !v[1].is_number() || !v[2].is_number())
            fail(at + ".circle", "must be [x, y, r], three numbers [m], got " + quote_value(v));
          h.circle = true;
          h.cx = v[0].get<double>(), h.cy = v[1].get<double>(), h.r = v[2].get<double>();
        } else {
          h.polygon = read_points(holes[k], at);
        }
        sh.holes.push_back(std::move(h));
      }
    }
  }
  check_shape(sh, "specimen.shape");
  shape_extent(sh, s.width, s.height);
}

// {"polyline": [[x, y], ...]}: its consecutive segments, each a notch
void read_notch_polyline(Reader& n, const std::string& path, std::vector<NotchSpec>& out) {
  for (const char* k : {"x0", "y0", "x1", "y1"})
    if (n.has(k)) fail(path + "." + k, "is given with polyline; a notch is a segment (x0, y0, x1, y1) or a polyline, not both");
  const ShapePolygon p = read_points(n.sub("polyline"), path + ".polyline");
  if (p.size() < 2) fail(path + ".polyline", "needs at least two points [[x, y], ...] [m]");
  for (size_t k = 0; k < p.size(); ++k)
    if (!std::isfinite(p[k].x) || !std::isfinite(p[k].y) || std::abs(p[k].x) > kMaxOrigin || std::abs(p[k].y) > kMaxOrigin)
      fail(path + ".polyline[" + std::to_string(k) + "]", "must be finite and within 1e6 m");
  for (size_t k = 0; k + 1 < p.size(); ++k) {
    if (p[k].x == p[k + 1].x && p[k].y == p[k + 1].y)
      fail(path + ".polyline[" + std::to_string(k + 1) + "]", "repeats the point before it; leave it out");
    out.push_back({p[k].x, p[k].y, p[k + 1].x, p[k + 1].y});
  }
}

json shape_json(const ShapeSpec& sh) {
  auto points = [](const ShapePolygon& p) {
    json a = json::array();
    for (const ShapePoint& q : p) a.push_back({q.x, q.y});
    return a;
  };
  json holes = json::array();
  for (const ShapeHole& h : sh.holes) holes.push_back(h.circle ? json{{"circle", {h.cx, h.cy, h.r}}} : points(h.polygon));
  // the polygons as read (an SVG's flattened): case.json stands alone
  return {{"outline", points(sh.outline)}, {"holes", holes}};
}
// ---- end of shapes ------------------------------------------------------------------------------

// ---- boundary groups (issue 28): `groups` and loading.groups (engine/setup/groups.h) -----------

constexpr size_t kMaxGroups = 100;

void check_group_name(const std::string& name, const std::string& at) {
  const bool ok = !name.empty() && name.size() <= 40 &&
                  std::all_of(name.begin(), name.end(), [](unsigned char ch) { return std::isalnum(ch) || ch == '_' || ch == '-'; });
  if (!ok) fail(at, "a group name is 1 to 40 letters, digits, _ or - (it names curve.csv's columns), got " + quote_value(name));
}

std::vector<GroupSpec> read_groups(const json& j) {
  std::vector<GroupSpec> out;
  if (!j.is_object()) fail("groups", "must be an object of named groups, e.g. {\"top\": {\"edge\": \"top\"}}, got " + quote_value(j));
  if (j.size() > kMaxGroups) fail("groups", "has more than " + std::to_string(kMaxGroups) + " groups");
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string at = "groups." + clip(it.key(), 40);
    check_group_name(it.key(), at);
    Reader r(it.value(), at);
    GroupSpec g;
    g.name = it.key();
    int selectors = 0;
    for (const char* k : {"box", "polygon", "circle", "edge", "tag"}) selectors += r.has(k);
    if (selectors != 1)
      fail(at, "needs exactly one of box [x0, y0, x1, y1], polygon [[x, y], ...], circle [x, y, r], edge "
               "(\"top\", \"bottom\", \"left\", \"right\") [m] or tag (an imported packing's tag column)");
    auto numbers = [&](const char* k, size_t n) {
      const json& v = r.sub(k);
      if (!v.is_array() || v.size() != n || !std::all_of(v.begin(), v.end(), [](const json& x) { return x.is_number(); }))
        fail(at + "." + k, "must be " + std::to_string(n) + " numbers [m], got " + quote_value(v));
      std::vector<double> out;
      for (const json& x : v) {
        if (!std::isfinite(x.get<double>())) fail(at + "." + k, "must be finite numbers [m]");
        out.push_back(x.get<double>());
      }
      return out;
    };
    if (r.has("box")) {
      const std::vector<double> b = numbers("box", 4);
      g.select = GroupSelect::box, g.x0 = b[0], g.y0 = b[1], g.x1 = b[2], g.y1 = b[3];
      if (!(g.x0 <= g.x1 && g.y0 <= g.y1)) fail(at + ".box", "must be [x0, y0, x1, y1] with x0 <= x1 and y0 <= y1 [m]");
    } else if (r.has("circle")) {
      const std::vector<double> b = numbers("circle", 3);
      g.select = GroupSelect::circle, g.cx = b[0], g.cy = b[1], g.r = b[2];
      if (!(g.r > 0)) fail(at + ".circle", "must be [x, y, r] with r > 0 [m]");
    } else if (r.has("tag")) {
      g.select = GroupSelect::tag;
      r.integer("tag", g.tag, INT32_MIN, INT32_MAX);
    } else if (r.has("polygon")) {
      g.select = GroupSelect::polygon;
      g.polygon = read_points(r.sub("polygon"), at + ".polygon");
      if (g.polygon.size() < 3) fail(at + ".polygon", "needs at least 3 points [[x, y], ...] [m]");
    } else {
      g.select = GroupSelect::edge;
      r.choice("edge", g.edge, {{"top", GroupEdge::top}, {"bottom", GroupEdge::bottom}, {"left", GroupEdge::left}, {"right", GroupEdge::right}});
    }
    if (r.has("within")) {
      if (g.select != GroupSelect::edge) fail(at + ".within", "applies to an edge group only; drop it");
      r.number("within", g.within, 0, kInf, false, "m");
    }
    out.push_back(std::move(g));
  }
  return out;
}

// a number, or [[t, v], ...] with t increasing [s]
TimeSeries read_series(const json& v, const std::string& at, const char* unit) {
  TimeSeries s;
  if (v.is_number()) {
    if (!std::isfinite(v.get<double>())) fail(at, std::string("must be finite [") + unit + "]");
    s.t = {0.0}, s.v = {v.get<double>()};
    return s;
  }
  if (!v.is_array() || v.empty() || v.size() > 100000)
    fail(at, std::string("must be a number [") + unit + "] or a time history [[t, value], ...] [s, " + unit + "], got " + quote_value(v));
  for (size_t k = 0; k < v.size(); ++k) {
    const json& q = v[k];
    const std::string here = at + "[" + std::to_string(k) + "]";
    if (!q.is_array() || q.size() != 2 || !q[0].is_number() || !q[1].is_number() || !std::isfinite(q[0].get<double>()) ||
        !std::isfinite(q[1].get<double>()))
      fail(here, std::string("must be a point [t, value] of two finite numbers [s, ") + unit + "], got " + quote_value(q));
    const double t = q[0].get<double>();
    if (t < 0) fail(here, "has a negative time; a history starts at t >= 0 [s]");
    if (!s.t.empty() && !(t > s.t.back())) fail(here, "is not later than the point before it; give the times in increasing order");
    s.t.push_back(t), s.v.push_back(q[1].get<double>());
  }
  return s;
}

std::vector<GroupLoadSpec> read_group_loads(const json& j, const std::vector<GroupSpec>& groups) {
  std::vector<GroupLoadSpec> out;
  if (!j.is_object() || j.empty())
    fail("loading.groups", "must be an object of loads by group name, e.g. {\"top\": {\"velocity\": [0, 0.05]}}, got " + quote_value(j));
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string at = "loading.groups." + clip(it.key(), 40);
    if (std::none_of(groups.begin(), groups.end(), [&](const GroupSpec& g) { return g.name == it.key(); })) {
      std::string names;
      for (const GroupSpec& g : groups) names += (names.empty() ? "" : ", ") + g.name;
      fail(at, "names no group of `groups` (" + (names.empty() ? std::string("none defined") : names) + "); define it there");
    }
    Reader r(it.value(), at);
    GroupLoadSpec l;
    l.group = it.key();
    for (auto [k, given, series, unit] : {std::tuple{"velocity", l.velocity_given, l.velocity, "m/s"},
                                          std::tuple{"force", l.force_given, l.force, "N"}}) {
      if (!r.has(k)) continue;
      const json& v = r.sub(k);
      if (!v.is_array() || v.size() != 2)
        fail(at + "." + k, std::string("must be [x, y]: each a number [") + unit + "], a time history [[t, value], ...] or null (free), got " +
                               quote_value(v));
      for (int a = 0; a < 2; ++a) {
        if (v[a].is_null()) continue;
        given[a] = true;
        series[a] = read_series(v[a], at + "." + k + "[" + std::to_string(a) + "]", unit);
      }
    }
    for (int a = 0; a < 2; ++a)
      if (l.velocity_given[a] && l.force_given[a])
        fail(at + ".force[" + std::to_string(a) + "]", "is given where the velocity is prescribed; a component is either moved or pushed (set one to null)");
    if (r.has("rotation")) {
      bool held = false;
      r.choice("rotation", held, {{"held", true}, {"free", false}});
      l.hold_rotation = held;
    }
    if (!l.velocity_given[0] && !l.velocity_given[1] && !l.force_given[0] && !l.force_given[1] && !l.hold_rotation)
      fail(at, "prescribes nothing; give a velocity [vx, vy], a force [fx, fy] or \"rotation\": \"held\"");
    out.push_back(std::move(l));
  }
  return out;
}

json series_json(const TimeSeries& s) {
  if (s.t.size() == 1 && s.t[0] == 0) return s.v[0];
  json a = json::array();
  for (size_t k = 0; k < s.t.size(); ++k) a.push_back({s.t[k], s.v[k]});
  return a;
}

void groups_json(const CaseSpec& c, json& out) {
  if (c.groups.empty()) return;
  const char* edges[] = {"top", "bottom", "left", "right"};
  json g = json::object();
  for (const GroupSpec& s : c.groups) {
    json e;
    switch (s.select) {
      case GroupSelect::box: e["box"] = {s.x0, s.y0, s.x1, s.y1}; break;
      case GroupSelect::circle: e["circle"] = {s.cx, s.cy, s.r}; break;
      case GroupSelect::polygon: {
        json a = json::array();
        for (const ShapePoint& q : s.polygon) a.push_back({q.x, q.y});
        e["polygon"] = a;
        break;
      }
      case GroupSelect::tag: e["tag"] = s.tag; break;
      case GroupSelect::edge:
        e["edge"] = edges[static_cast<int>(s.edge)];
        if (s.within >= 0) e["within"] = s.within;
        break;
    }
    g[s.name] = e;
  }
  out["groups"] = g;
  if (c.loading.groups.empty()) return;
  json l = json::object();
  for (const GroupLoadSpec& s : c.loading.groups) {
    json e;
    if (s.velocity_given[0] || s.velocity_given[1])
      e["velocity"] = {s.velocity_given[0] ? series_json(s.velocity[0]) : json(nullptr), s.velocity_given[1] ? series_json(s.velocity[1]) : json(nullptr)};
    if (s.force_given[0] || s.force_given[1])
      e["force"] = {s.force_given[0] ? series_json(s.force[0]) : json(nullptr), s.force_given[1] ? series_json(s.force[1]) : json(nullptr)};
    e["rotation"] = s.hold_rotation ? "held" : "free";
    l[s.group] = e;
  }
  out["loading"]["groups"] = l;
  if (!c.loading.control.empty()) out["loading"]["control"] = c.loading.control;
}
// ---- end of boundary groups ---------------------------------------------------------------------

// ---- imported packings (issue 28): specimen.packing {"file": ...} (engine/setup/packing_file.h) -----
void read_imported_packing(Reader& specimen, SpecimenSpec& s, const std::string& base_dir) {
  Reader r(specimen.sub("packing"), "specimen.packing");
  ImportedPacking& p = s.imported;
  r.text("file", p.file);
  if (!r.has("file")) fail("specimen.packing.file", "is missing: {\"file\": \"discs.csv\"} (columns x, y, r [m], optional phase, tag)");
  r.number("overlap_tolerance", p.overlap_tolerance, 0, 1, false, "");
  namespace fs = std::filesystem;
  const fs::path file = fs::path(p.file).is_absolute() || base_dir.empty() ? fs::path(p.file) : fs::path(base_dir) / p.file;
  read_packing_file(file.string(), "specimen.packing.file " + clip(p.file, 80), p);
  p.file = fs::absolute(file).lexically_normal().string();  // case.json: found again from anywhere
  check_packing_overlaps(p, "specimen.packing.file");
  s.packing = PackingType::file;
}

// After width, height and the shape: the box defaults to the discs' extent, the diameter to their
// mean; every disc's centre lies in the box (and the shape)
void finish_imported_packing(Reader& specimen, SpecimenSpec& s) {
  const ImportedPacking& p = s.imported;
  double right = 0, top = 0, sum = 0;
  for (size_t k = 0; k < p.x.size(); ++k) right = std::max(right, p.x[k] + p.r[k]), top = std::max(top, p.y[k] + p.r[k]), sum += 2 * p.r[k];
  if (!s.shape.given && !specimen.has("width")) s.width = right;
  if (!s.shape.given && !specimen.has("height")) s.height = top;
  if (!specimen.has("particle_diameter")) s.particle_diameter = sum / static_cast<double>(p.x.size());
  for (size_t k = 0; k < p.x.size(); ++k) {
    const bool inside = s.shape.given ? shape_contains(s.shape, p.x[k], p.y[k])
                                      : p.x[k] >= 0 && p.x[k] <= s.width && p.y[k] >= 0 && p.y[k] <= s.height;
    if (!inside)
      fail("specimen.packing.file", "disc " + std::to_string(k + 1) + " (in file order) at (" + quote_value(p.x[k]) + ", " + quote_value(p.y[k]) +
                                        ") m lies outside the " + (s.shape.given ? "shape" : "specimen (0 to width, 0 to height)") +
                                        "; move it or drop it");
  }
}
// ---- end of imported packings -------------------------------------------------------------------

}  // namespace

CaseError::CaseError(const std::string& what) : std::runtime_error(clip(escape_controls(what), kMaxMessageChars)) {}

std::string clip(const std::string& text, size_t n) {
  if (text.size() <= n) return text;
  size_t cut = n >= 3 ? n - 3 : 0;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xc0) == 0x80) --cut;  // not inside a UTF-8 sequence
  return text.substr(0, cut) + "...";
}

std::string quote_value(const json& v) {
  if (v.is_object()) return "an object of " + std::to_string(v.size()) + " keys";
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + " values";
  // a string is cut before dump(), so that a 50 MB one is never copied whole
  if (v.is_string()) return json(clip(v.get_ref<const std::string&>())).dump(-1, ' ', false, json::error_handler_t::replace);
  return clip(v.dump(-1, ' ', false, json::error_handler_t::replace));
}

CaseSpec parse_case(const json& j, const std::string& base_dir) {
  CaseSpec c;
  Reader root(j, "");
  root.text("name", c.name);
  // the name is the default output folder's: a plain file name, never a path
  const bool control = std::any_of(c.name.begin(), c.name.end(), [](unsigned char ch) { return ch < 0x20 || ch == 0x7f; });
  if (c.name.empty() || c.name == "." || c.name == ".." || c.name.find_first_of("/\\") != std::string::npos || control ||
      c.name.size() > 200)
    fail("name", "must be a plain file name (no slashes or control characters, not . or .., at most 200 characters), got " +
                     quote_value(c.name));
  root.integer("seed", c.seed, 0, INT64_MAX);
  root.has("$comment");  // free text for humans, ignored

  {
    Reader r(root.sub("specimen"), "specimen");
    SpecimenSpec& s = c.specimen;
    r.number("width", s.width, 0, kInf, true, "m");
    r.number("height", s.height, 0, kInf, true, "m");
    r.number("thickness", s.thickness, 0, kInf, true, "m");
    r.number("particle_diameter", s.particle_diameter, 0, kInf, true, "m");
    r.number("density", s.density, 0, kInf, true, "kg/m^3");
    if (r.has("packing") && r.sub("packing").is_object()) read_imported_packing(r, s, base_dir);  // a file's discs
    else r.choice("packing", s.packing, {{"hexagonal", PackingType::hexagonal}, {"random", PackingType::random}});
    // the random packing's own keys mean nothing to the hexagonal one: refused there, not ignored
    for (const char* k : {"diameter_spread", "packing_fraction", "bond_gap"})
      if ((s.packing == PackingType::hexagonal || (s.packing == PackingType::file && std::string(k) != "bond_gap")) && r.has(k))
        fail(std::string("specimen.") + k, s.packing == PackingType::file ? "does not apply to a packing read from a file; drop it"
                                                                          : "applies to a random packing only; set specimen.packing to \"random\" or drop it");
    r.number("diameter_spread", s.diameter_spread, 0, 0.9, false, "");
    r.number("packing_fraction", s.packing_fraction, 0.3, kMaxPackingFraction, false, "");
    r.number("bond_gap", s.bond_gap, 0, 2, false, "");
    r.number("origin_x", s.origin_x, -kInf, kInf, false, "m");
    r.number("origin_y", s.origin_y, -kInf, kInf, false, "m");
    for (auto [k, x] : {std::pair{"origin_x", s.origin_x}, std::pair{"origin_y", s.origin_y}})
      if (std::abs(x) > kMaxOrigin)
        fail(std::string("specimen.") + k, "must be within +-1e6 m (further out a double no longer resolves the particles' "
                                           "motion to well below a micrometre in world coordinates), got " + quote_value(x));
    read_shape(r, s, base_dir);  // shapes: width and height from the outline
    if (s.packing == PackingType::file) finish_imported_packing(r, s);
    if (s.width < s.particle_diameter)
      fail("specimen.width", "is smaller than one particle (specimen.particle_diameter); make it at least that");
    if (s.height < s.particle_diameter)
      fail("specimen.height", "is smaller than one particle (specimen.particle_diameter); make it at least that");
  }
  {
    // "matrix" sets all three beam types unless "reinforcing" or "bond" say otherwise.
    Reader r(root.sub("materials"), "materials");
    Material base;
    if (r.has("matrix")) read_material(r.sub("matrix"), "materials.matrix", base);
    c.materials.fill(base);
    if (r.has("reinforcing")) read_material(r.sub("reinforcing"), "materials.reinforcing", c.materials[1]);
    if (r.has("bond")) read_material(r.sub("bond"), "materials.bond", c.materials[2]);
    for (int t = 0; t < kBeamTypes; ++t)
      check_material(std::string("materials.") + to_string(static_cast<BeamType>(t)), c.materials[t]);
  }
  {
    Reader r(root.sub("contact"), "contact");
    ContactSpec& s = c.contact;
    r.number("friction_angle_deg", s.friction_angle_deg, 0, 89.9, false, "deg");
    r.number("normal_stiffness", s.normal_stiffness, 0, kInf, true, "N/m");
    r.number("shear_stiffness", s.shear_stiffness, 0, kInf, false, "N/m");
    r.number("damping_ratio", s.damping_ratio, 0, 10, false, "");
    r.number("skin", s.skin, 0.001, 0.5, false, "");
  }
  {
    Reader r(root.sub("defects"), "defects");
    {
      Reader v(r.sub("voids"), "defects.voids");
      VoidsSpec& vs = c.voids;
      v.integer("count", vs.count, 0, 1'000'000);
      v.number("radius", vs.radius, 0, kInf, true, "m");
      v.number("radius_min", vs.radius_min, 0, kInf, true, "m");
      v.number("radius_max", vs.radius_max, 0, kInf, true, "m");
      v.choice("mode", vs.mode, {{"remove", VoidMode::remove}, {"break", VoidMode::break_beams}});
      const bool lo = v.has("radius_min"), hi = v.has("radius_max");
      if (lo != hi) fail(std::string("defects.voids.") + (lo ? "radius_max" : "radius_min"), "must be given with the other one (radii uniform between them)");
      if (lo && v.has("radius"))
        fail("defects.voids.radius", "is a fixed size, radius_min and radius_max a range: give one or the other");
      if (lo && vs.radius_min > vs.radius_max) fail("defects.voids.radius_min", "is larger than defects.voids.radius_max");
    }
    read_list(r, "notches", 10000, [&](Reader& n, const std::string& path) {
      if (n.has("polyline")) return read_notch_polyline(n, path, c.defects.notches);
      NotchSpec s;
      for (auto [k, x] : {std::pair{"x0", &s.x0}, std::pair{"y0", &s.y0}, std::pair{"x1", &s.x1}, std::pair{"y1", &s.y1}}) {
        if (!n.has(k)) fail(path + "." + k, "is missing: a notch is a segment x0, y0 to x1, y1 in the specimen frame [m], or {\"polyline\": [[x, y], ...]}");
        n.number(k, *x, -kMaxOrigin, kMaxOrigin, false, "m");
      }
      if (s.x0 == s.x1 && s.y0 == s.y1) fail(path, "has both ends at one point; give a segment");
      c.defects.notches.push_back(s);
    });
    r.number("prebroken_bond_fraction", c.defects.prebroken_bond_fraction, 0, 1, false, "");
  }
  {
    Reader r(root.sub("mesostructure"), "mesostructure");
    Reader a(r.sub("aggregates"), "mesostructure.aggregates");
    AggregatesSpec& s = c.mesostructure.aggregates;
    a.number("area_fraction", s.area_fraction, 0, 0.8, false, "");
    a.number("min_spacing", s.min_spacing, 0, kInf, false, "m");
    a.integer("max_tries", s.max_tries, 1, 1'000'000);
    if (a.has("grading")) {
      Reader g(a.sub("grading"), "mesostructure.aggregates.grading");
      g.choice("type", s.grading, {{"fuller", GradingType::fuller}, {"sieve", GradingType::sieve}});
      const std::string at = "mesostructure.aggregates.grading";
      if (s.grading == GradingType::fuller) {
        g.number("d_min", s.d_min, 0, kInf, true, "m");
        g.number("d_max", s.d_max, 0, kInf, true, "m");
        g.number("exponent", s.exponent, 0, 10, true, "");
        g.integer("classes", s.classes, 1, 100);
        if (!(s.d_min < s.d_max)) fail(at + ".d_min", "must be smaller than d_max");
        if (g.has("fractions")) fail(at + ".fractions", "belongs to grading type \"sieve\"; this one is \"fuller\"");
      } else {
        for (const char* k : {"d_min", "d_max", "exponent", "classes"})
          if (g.has(k)) fail(at + "." + k, "belongs to grading type \"fuller\"; a sieve grading is its list of fractions");
        if (!g.has("fractions")) fail(at + ".fractions", "is needed with type \"sieve\": a list of {\"d_min\", \"d_max\", \"fraction\"}");
        read_list(g, "fractions", 100, [&](Reader& f, const std::string& path) {
          GradingFraction gf;
          for (const char* k : {"d_min", "d_max", "fraction"})
            if (!f.has(k)) fail(path + "." + k, "is missing: a fraction is {\"d_min\", \"d_max\", \"fraction\"}");
          f.number("d_min", gf.d_min, 0, kInf, true, "m");
          f.number("d_max", gf.d_max, 0, kInf, true, "m");
          f.number("fraction", gf.fraction, 0, 1e6, false, "");
          if (gf.d_min > gf.d_max) fail(path + ".d_min", "is larger than d_max");
          s.fractions.push_back(gf);
        });
        double total = 0;
        for (const GradingFraction& f : s.fractions) total += f.fraction;
        if (s.fractions.empty() || !(total > 0)) fail(at + ".fractions", "must hold at least one fraction above 0");
        s.d_min = INFINITY, s.d_max = 0;
        for (const GradingFraction& f : s.fractions)
          if (f.fraction > 0) s.d_min = std::min(s.d_min, f.d_min), s.d_max = std::max(s.d_max, f.d_max);
      }
    }
  }
  if (root.has("groups")) c.groups = read_groups(root.sub("groups"));  // before loading.groups names them
  {
    Reader r(root.sub("loading"), "loading");
    LoadingSpec& s = c.loading;
    // groups: loading.groups makes the test "groups" (and only that test takes it)
    if (r.has("groups")) {
      s.groups = read_group_loads(r.sub("groups"), c.groups);
      s.test = TestType::groups;
      const json& t = r.sub("test");
      if (r.has("test") && !(t.is_string() && t.get<std::string>() == "groups"))
        fail("loading.test", "is " + quote_value(t) + ", but loading.groups loads the groups instead of a shipped test; set it to \"groups\" or drop it");
    }
    r.text("control", s.control);
    if (r.has("control") && std::none_of(s.groups.begin(), s.groups.end(), [&](const GroupLoadSpec& l) { return l.group == s.control; }))
      fail("loading.control", "names no group of loading.groups, got " + quote_value(s.control));
    r.choice("test", s.test, {{"compression", TestType::compression}, {"tension", TestType::tension},
                              {"brazilian", TestType::brazilian}, {"bending", TestType::bending},
                              {"biaxial", TestType::biaxial}, {"confined", TestType::biaxial},
                              {"groups", TestType::groups}});
    if (s.test == TestType::groups && s.groups.empty())
      fail("loading.groups", "is missing: loading.test \"groups\" loads the groups given there, e.g. {\"top\": {\"velocity\": [0, 0.05]}}");
    if (s.test == TestType::brazilian && c.specimen.shape.given)
      fail("loading.test", "\"brazilian\" cuts its own disc from the rectangle; drop specimen.shape (or draw the disc as the shape with another test)");
    r.number("span", s.span, 0, kInf, false, "m");
    if (s.span > c.specimen.width)
      fail("loading.span", "is wider than specimen.width; the supports stand under the specimen");
    r.number("velocity", s.velocity, 0, kInf, true, "m/s");
    r.number("ramp_time", s.ramp_time, 0, kInf, false, "s");
    r.number("max_displacement", s.max_displacement, 0, kInf, true, "m");
    r.number("platen_friction", s.platen_friction, 0, 100, false, "");
    r.boolean("lateral_restraint", s.lateral_restraint);
    r.number("restraint_friction", s.restraint_friction, 0, 100, false, "");
    r.number("restraint_stiffness", s.restraint_stiffness, 0, 1, true, "");
    r.number("stop_load_fraction", s.stop_load_fraction, 0, 1, false, "");
    const bool pressure_given = r.has("lateral_pressure"), ratio_given = r.has("lateral_ratio");
    r.number("lateral_pressure", s.lateral_pressure, 0, kInf, true, "Pa");
    r.number("lateral_ratio", s.lateral_ratio, 0, 100, false, "");
    if (s.test != TestType::biaxial && (pressure_given || ratio_given))
      fail(pressure_given ? "loading.lateral_pressure" : "loading.lateral_ratio",
           "applies to loading.test \"biaxial\" only (the servo-held side walls); remove it or set the test");
    if (s.test == TestType::biaxial) {
      if (pressure_given && ratio_given)
        fail("loading.lateral_ratio", "is given with loading.lateral_pressure; keep one (sigma2 = k sigma1, or a constant pressure)");
      if (!pressure_given && !ratio_given)
        fail("loading.lateral_pressure", "is missing: loading.test \"biaxial\" needs it [Pa] or loading.lateral_ratio (sigma2 = k sigma1)");
      if (r.has("lateral_restraint") && !s.lateral_restraint)
        fail("loading.lateral_restraint", "is false, but loading.test \"biaxial\" needs its side walls; remove it");
      s.lateral_restraint = true;  // the walls the servo moves
    }
    if (s.max_displacement >= c.specimen.height)
      fail("loading.max_displacement", "is not smaller than specimen.height; make it a fraction of the height");
    if (r.has("history")) {
      const json& h = r.sub("history");
      if (!h.is_array() || h.empty())
        fail("loading.history", "must be a nonempty list of platen displacements [m], e.g. [4e-4, 1e-4, 8e-4]");
      double previous = 0;
      for (size_t k = 0; k < h.size(); ++k) {
        const std::string at = "loading.history[" + std::to_string(k) + "]";
        if (!h[k].is_number()) fail(at, "must be a number (a platen displacement in m), got " + quote_value(h[k]));
        const double v = h[k].get<double>();
        if (!std::isfinite(v) || v < 0 || v > s.max_displacement)
          fail(at, "must be between 0 and loading.max_displacement (" + quote_value(s.max_displacement) + " m), got " + quote_value(h[k]));
        if (v == previous) fail(at, "repeats the displacement before it; leave it out");
        s.history.push_back(v);
        previous = v;
      }
    }
  }
  {
    Reader r(root.sub("solver"), "solver");
    SolverSpec& s = c.solver;
    r.choice("type", s.type, {{"dynamic", SolverType::dynamic}, {"static", SolverType::static_lattice}});
    r.number("dt", s.dt, 0, kInf, false, "s");
    r.number("dt_fraction", s.dt_fraction, 0, 10, true, "");
    r.choice("damping_kind", s.damping_kind,
             {{"local", DampingKind::local}, {"viscous", DampingKind::viscous}, {"none", DampingKind::none}});
    r.number("damping", s.damping, 0, kInf, false, "");
    if (s.damping_kind == DampingKind::local && s.damping >= 1)
      fail("solver.damping", "local damping must be < 1 (0.7 is the usual quasi-static value)");
    r.integer("max_steps", s.max_steps, 1, INT64_MAX);
    r.number("max_wall_s", s.max_wall_s, 0, kInf, false, "s");
    r.boolean("lock_rotation", s.lock_rotation);
    r.integer("threads", s.threads, 1, kMaxThreads);
  }
  {
    Reader r(root.sub("failure"), "failure");
    r.boolean("enabled", c.failure.enabled);
    r.choice("criterion", c.failure.criterion,
             {{"fibre", FailureCriterion::fibre}, {"axial_sign", FailureCriterion::axial_sign}});
  }
  {
    Reader r(root.sub("output"), "output");
    r.integer("curve_every", c.output.curve_every, 1, 1'000'000'000);
    r.integer("snapshots", c.output.snapshots, 0, 100'000);
    r.number("progress_interval", c.output.progress_interval, 0, kInf, true, "s");
    r.integer("frames", c.output.frames, 0, 1000);
    r.boolean("video", c.output.video);
    r.integer("image_width", c.output.image_width, 64, 16384);
    r.number("magnification", c.output.magnification, 0, 1e6, true, "");
    r.text("crack_colour", c.output.crack_colour);
    r.boolean("events_on_frames", c.output.events_on_frames);
    r.number("checkpoint_every", c.output.checkpoint_every, 0, kInf, false, "s");
    r.integer("checkpoint_every_steps", c.output.checkpoint_every_steps, 0, INT64_MAX);
    r.boolean("vtk", c.output.vtk);
    if (c.output.crack_colour != "mode" && c.output.crack_colour != "stage" && c.output.crack_colour != "type")
      fail("output.crack_colour", "must be \"mode\", \"stage\" or \"type\", got " + quote_value(c.output.crack_colour));
    if ((c.output.frames > 0 || c.output.video) && c.output.snapshots == 0)
      fail("output.snapshots", "is 0 but images are asked for (output.frames or output.video): they are drawn from snapshots; set it to at least output.frames");
  }
  if (c.solver.type == SolverType::static_lattice && (c.loading.test != TestType::compression || !c.loading.history.empty()))
    fail(c.loading.test != TestType::compression ? "loading.test" : "loading.history",
         "the static solver runs monotonic compression only; use solver.type \"dynamic\"");
  if (c.solver.type == SolverType::static_lattice && c.voids.mode == VoidMode::break_beams && c.voids.count > 0)
    fail("defects.voids.mode", "\"break\" leaves loose particles inside the voids, which the static solver (no contact) "
                               "cannot hold; use \"remove\" with solver.type \"static\"");
  // what cannot be built, or would not fit this machine, is refused before anything is allocated
  check_specimen(c);
  return c;
}

namespace {
// a number as messages write it: 28, 28000, 2.8e+10, 0.5
std::string unit_number(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}
}  // namespace

std::string unit_slip(const CaseSpec& c) {
  const std::string tail = " (case files are in SI units; --force runs it as given)";
  // "28 GPa = 28e9": the value as if typed in a unit `scale` times the SI one
  auto as_unit = [](double v, double scale, const char* unit) {
    return unit_number(v) + " " + unit + " = " + unit_number(v) + "e" + std::to_string(std::lround(std::log10(scale)));
  };
  for (int t = 0; t < kBeamTypes; ++t) {
    const Material& m = c.materials[t];
    const std::string path = std::string("materials.") + to_string(static_cast<BeamType>(t)) + ".";
    for (auto [k, v] : {std::pair<const char*, double>{"E", m.E}, {"G", m.G}})
      if (v < 1e6)
        return path + k + ": " + unit_number(v) + " Pa is a modulus under 1 MPa, softer than any solid bp2d models; did you mean " +
               (v < 1e3 ? as_unit(v, 1e9, "GPa") : as_unit(v, 1e6, "MPa")) + "?" + tail;
    for (auto [k, v] : {std::pair<const char*, double>{"tensile_strength", m.tensile_strength},
                        {"compressive_strength", m.compressive_strength}})
      if (v >= m.E)
        return path + k + ": " + unit_number(v) + " Pa is at or above the modulus E (" + unit_number(m.E) +
               " Pa), so no beam would break before a 100 % strain (a strength is about 1e-4 to 1e-2 of E); did you mean " +
               as_unit(v * 1e-9, 1e6, "MPa") + " (GPa where MPa was meant)?" + tail;
  }
  const double rho = c.specimen.density;
  if (rho < 1)
    return "specimen.density: " + unit_number(rho) + " kg/m^3 is under 1 kg/m^3 (lighter than air); did you mean " +
           unit_number(rho * 1e3) + " kg/m^3 (t/m^3 typed as kg/m^3)?" + tail;
  if (rho > 30000)
    return "specimen.density: " + unit_number(rho) + " kg/m^3 is over 30,000 kg/m^3 (denser than osmium); did you mean " +
           unit_number(rho * 1e-3) + " kg/m^3 (g/m^3 typed as kg/m^3)?" + tail;
  for (auto [k, v] : {std::pair<const char*, double>{"normal_stiffness", c.contact.normal_stiffness},
                      {"shear_stiffness", c.contact.shear_stiffness}})
    if (v > 0 && v < 1e3)
      return std::string("contact.") + k + ": " + unit_number(v) + " N/m is under 1 kN/m, far softer than any beam; did you mean " +
             as_unit(v, 1e6, "kN/mm") + "?" + tail;
  return {};
}

json parse_json_text(const std::string& text, const std::string& source) {
  // the parser would stop at a NUL and take the text before it for the whole file
  if (const size_t nul = text.find('\0'); nul != std::string::npos)
    throw CaseError(source + ": a NUL byte at " + line_column(text, nul) + "; a case file is text: remove it");
  CheckedJsonBuilder b;
  try {
    if (json::sax_parse(text, &b, json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/true)) return std::move(b.root);
  } catch (const json::exception& e) {  // not expected from sax_parse with this builder; never exit 1 for it
    throw CaseError(source + ": not valid JSON (" + clip(e.what(), 200) + ")");
  }
  const std::string at = b.where.empty() ? "" : clip(b.where, kKeyChars) + ": ";
  switch (b.problem) {
    case CheckedJsonBuilder::Problem::overflow:
      throw CaseError(source + ": " + at + "number " + clip(b.token) + " at " + line_column(text, b.position) +
                      " is out of the range of a double (about 1.8e308); write a finite number");
    case CheckedJsonBuilder::Problem::depth:
      throw CaseError(source + ": nested deeper than " + std::to_string(kMaxJsonDepth) + " levels at " +
                      clip(b.where, kKeyChars) + "; a case file needs three");
    case CheckedJsonBuilder::Problem::duplicate:
      throw CaseError(source + ": " + clip(b.where, kKeyChars) +
                      " appears twice in one object; keep one (JSON readers silently take the last)");
    default:
      throw CaseError(source + ": not valid JSON (" + b.detail + ")");
  }
}

json read_json_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw CaseError(path + ": is a folder, not a case file; give the .json file");
  // a FIFO would block the open below for good, a device never end
  if (const fs::file_status st = fs::status(path, ec); fs::exists(st) && !fs::is_regular_file(st))
    throw CaseError(path + ": is not a regular file (a FIFO, a device or a socket); give the .json file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaseError(path + ": cannot open the case file; check the path");
  // a case file is a few KB: refuse a huge one before reading it into memory
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0 || static_cast<uint64_t>(size) > kMaxCaseFileBytes)
    throw CaseError(path + ": " + (size < 0 ? std::string("cannot tell its size") : std::to_string(size) + " bytes") +
                    ", over the " + std::to_string(kMaxCaseFileBytes >> 20) + " MiB a case file may have; give a case file");
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), size);
  if (in.gcount() != size) throw CaseError(path + ": cannot read the case file; check the path");
  return parse_json_text(text, path);
}

void apply_override(json& j, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw CaseError("--set " + clip(assignment) + ": expected key.path=value, e.g. --set specimen.width=0.1");
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  std::vector<std::string> keys;
  for (size_t start = 0;;) {
    const size_t dot = path.find('.', start);
    keys.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const std::string& k : keys)
    if (k.empty())
      throw CaseError("--set " + clip(assignment) + ": empty key in the path (a leading, trailing or doubled dot); "
                      "write it as e.g. specimen.width=0.1");
  if (keys.size() > 8)
    throw CaseError("--set " + clip(assignment) + ": the path has " + std::to_string(keys.size()) +
                    " keys; a case is three levels deep, e.g. defects.voids.count=3");
  // the value: JSON if it reads as JSON (comments not taken), else the text as a string
  CheckedJsonBuilder b;
  bool parsed = false;
  try {
    parsed = json::sax_parse(text, &b, json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/false);
  } catch (const json::exception&) {
  }
  const std::string key = clip(path, kKeyChars);
  using Problem = CheckedJsonBuilder::Problem;
  if (b.problem == Problem::overflow)
    throw CaseError(key + ": --set value " + clip(text) + " is out of the range of a double (about 1.8e308); write a finite number");
  // too deep or with a duplicate key, it is an object or array: refused below like any
  const bool structured = parsed ? b.root.is_structured() : b.problem == Problem::depth || b.problem == Problem::duplicate;
  if (structured)
    throw CaseError(key + ": --set sets one value (a number, true/false or a string), got " +
                    (parsed ? quote_value(b.root) : clip(text)) +
                    "; set the keys inside one at a time, e.g. --set specimen.width=0.1");
  json value = parsed ? std::move(b.root) : json(text);  // a bare word is a string
  json* node = &j;
  std::string done;
  for (size_t k = 0; k < keys.size(); ++k) {
    done += (done.empty() ? "" : ".") + keys[k];
    if (node->is_null()) *node = json::object();  // a section the file left out
    if (!node->is_object()) throw CaseError(clip(done, kKeyChars) + ": --set goes through a value that is not an object");
    if (k + 1 == keys.size()) (*node)[keys[k]] = std::move(value);
    else node = &(*node)[keys[k]];
  }
}

json to_json(const CaseSpec& c) {
  auto material = [](const Material& m) {
    json j{{"E", m.E}, {"G", m.G}, {"tensile_strength", m.tensile_strength},
           {"compressive_strength", m.compressive_strength}, {"eta", m.eta}, {"xi", m.xi},
           {"strength_law", to_string(m.strength_law)}, {"stiffness_cv", m.stiffness_cv}};
    // only the law's own parameter: the others are not read with it
    switch (m.strength_law) {
      case StrengthLaw::uniform: j["strength_scatter"] = m.strength_scatter; break;
      case StrengthLaw::gaussian: j["strength_cv"] = m.strength_cv; break;
      case StrengthLaw::weibull: j["weibull_modulus"] = m.weibull_modulus; break;
    }
    return j;
  };
  json voids = {{"count", c.voids.count}, {"mode", c.voids.mode == VoidMode::remove ? "remove" : "break"}};
  if (c.voids.sized()) voids["radius_min"] = c.voids.radius_min, voids["radius_max"] = c.voids.radius_max;
  else voids["radius"] = c.voids.radius;
  json notches = json::array();
  for (const NotchSpec& n : c.defects.notches) notches.push_back({{"x0", n.x0}, {"y0", n.y0}, {"x1", n.x1}, {"y1", n.y1}});
  const AggregatesSpec& ag = c.mesostructure.aggregates;
  json grading;
  if (ag.grading == GradingType::fuller) {
    grading = {{"type", "fuller"}, {"d_min", ag.d_min}, {"d_max", ag.d_max}, {"exponent", ag.exponent}, {"classes", ag.classes}};
  } else {
    json fr = json::array();
    for (const GradingFraction& f : ag.fractions) fr.push_back({{"d_min", f.d_min}, {"d_max", f.d_max}, {"fraction", f.fraction}});
    grading = {{"type", "sieve"}, {"fractions", fr}};
  }
  const char* kinds[] = {"local", "viscous", "none"};
  json specimen = {{"width", c.specimen.width}, {"height", c.specimen.height},
                   {"thickness", c.specimen.thickness}, {"particle_diameter", c.specimen.particle_diameter},
                   {"density", c.specimen.density}, {"origin_x", c.specimen.origin_x},
                   {"origin_y", c.specimen.origin_y}};
  if (c.specimen.shape.given) specimen["shape"] = shape_json(c.specimen.shape), specimen.erase("width"), specimen.erase("height");
  if (c.specimen.packing == PackingType::file)
    specimen["packing"] = {{"file", c.specimen.imported.file}, {"overlap_tolerance", c.specimen.imported.overlap_tolerance}},
    specimen["bond_gap"] = c.specimen.bond_gap;
  if (c.specimen.packing == PackingType::random) {  // a hexagonal case echoes as it always has
    specimen["packing"] = "random";
    specimen["diameter_spread"] = c.specimen.diameter_spread;
    specimen["packing_fraction"] = c.specimen.packing_fraction;
    specimen["bond_gap"] = c.specimen.bond_gap;
  }
  json out{
      {"name", c.name},
      {"seed", c.seed},
      {"specimen", specimen},
      {"materials", {{"matrix", material(c.materials[0])}, {"reinforcing", material(c.materials[1])},
                     {"bond", material(c.materials[2])}}},
      {"contact", {{"friction_angle_deg", c.contact.friction_angle_deg},
                   {"normal_stiffness", c.contact.normal_stiffness},
                   {"shear_stiffness", c.contact.shear_stiffness},
                   {"damping_ratio", c.contact.damping_ratio}, {"skin", c.contact.skin}}},
      {"defects", {{"voids", voids}, {"notches", notches}, {"prebroken_bond_fraction", c.defects.prebroken_bond_fraction}}},
      {"mesostructure", {{"aggregates", {{"area_fraction", ag.area_fraction}, {"grading", grading},
                                         {"min_spacing", ag.min_spacing}, {"max_tries", ag.max_tries}}}}},
      {"loading", {{"test", to_string(c.loading.test)}, {"span", c.loading.span}, {"velocity", c.loading.velocity}, {"ramp_time", c.loading.ramp_time},
                   {"max_displacement", c.loading.max_displacement},
                   {"platen_friction", c.loading.platen_friction},
                   {"lateral_restraint", c.loading.lateral_restraint},
                   {"restraint_friction", c.loading.restraint_friction},
                   {"restraint_stiffness", c.loading.restraint_stiffness},
                   {"stop_load_fraction", c.loading.stop_load_fraction}}},
      {"solver", {{"type", c.solver.type == SolverType::dynamic ? "dynamic" : "static"}, {"dt", c.solver.dt}, {"dt_fraction", c.solver.dt_fraction},
                  {"damping_kind", kinds[static_cast<int>(c.solver.damping_kind)]},
                  {"damping", c.solver.damping}, {"max_steps", c.solver.max_steps},
                  {"max_wall_s", c.solver.max_wall_s},
                  {"lock_rotation", c.solver.lock_rotation}}},
      {"failure", {{"enabled", c.failure.enabled},
                   {"criterion", c.failure.criterion == FailureCriterion::fibre ? "fibre" : "axial_sign"}}},
      {"output", {{"curve_every", c.output.curve_every}, {"snapshots", c.output.snapshots},
                  {"progress_interval", c.output.progress_interval}, {"frames", c.output.frames},
                  {"video", c.output.video}, {"image_width", c.output.image_width},
                  {"magnification", c.output.magnification}, {"crack_colour", c.output.crack_colour},
                  {"events_on_frames", c.output.events_on_frames},
                  {"checkpoint_every", c.output.checkpoint_every},
                  {"checkpoint_every_steps", c.output.checkpoint_every_steps}, {"vtk", c.output.vtk}}},
  };
  groups_json(c, out);
  // a monotonic run has no history (an empty one is refused on reading)
  if (!c.loading.history.empty()) out["loading"]["history"] = c.loading.history;
  // the servo's target, the one given (other tests echo as they always have)
  if (c.loading.test == TestType::biaxial) {
    if (c.loading.lateral_ratio >= 0) out["loading"]["lateral_ratio"] = c.loading.lateral_ratio;
    else out["loading"]["lateral_pressure"] = c.loading.lateral_pressure;
  }
  return out;
}

}  // namespace bp2d
