// SPDX-License-Identifier: MIT
#include "engine/case.h"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

namespace bp2d {
namespace {

using json = nlohmann::json;

[[noreturn]] void fail(const std::string& key, const std::string& what) {
  throw CaseError(key + ": " + what);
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
    if (!v.is_number()) fail(key(k), "must be a number" + unit_hint(unit) + ", got " + v.dump());
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || (lo_open && x == lo) || x > hi) {
      std::ostringstream s;
      s << "must be " << (lo_open ? "> " : ">= ") << lo;
      if (std::isfinite(hi)) s << " and <= " << hi;
      s << unit_hint(unit) << ", got " << v.dump();
      fail(key(k), s.str());
    }
    out = x;
  }
  template <class Int>
  void integer(const std::string& k, Int& out, int64_t lo, int64_t hi) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    if (!v.is_number_integer() && !v.is_number_unsigned())
      fail(key(k), "must be an integer, got " + v.dump());
    const int64_t x = v.is_number_unsigned() ? static_cast<int64_t>(v.get<uint64_t>()) : v.get<int64_t>();
    if (x < lo || x > hi)
      fail(key(k), "must be between " + std::to_string(lo) + " and " + std::to_string(hi) + ", got " + v.dump());
    out = static_cast<Int>(x);
  }
  void boolean(const std::string& k, bool& out) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    if (!v.is_boolean()) fail(key(k), "must be true or false, got " + v.dump());
    out = v.get<bool>();
  }
  void text(const std::string& k, std::string& out) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    if (!v.is_string()) fail(key(k), "must be a string, got " + v.dump());
    out = v.get<std::string>();
  }
  template <class Enum>
  void choice(const std::string& k, Enum& out, std::initializer_list<std::pair<const char*, Enum>> opts) {
    if (!has(k)) return;
    const json& v = obj_.at(k);
    std::string names;
    for (auto& [n, e] : opts) names += (names.empty() ? "" : ", ") + std::string("\"") + n + "\"";
    if (!v.is_string()) fail(key(k), "must be one of " + names + ", got " + v.dump());
    for (auto& [n, e] : opts)
      if (v.get<std::string>() == n) { out = e; return; }
    fail(key(k), "must be one of " + names + ", got " + v.dump());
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
}

}  // namespace

CaseSpec parse_case(const json& j) {
  CaseSpec c;
  Reader root(j, "");
  root.text("name", c.name);
  // the name is the default output folder's: a plain file name, never a path
  if (c.name.empty() || c.name == "." || c.name == ".." || c.name.find_first_of(std::string("/\\\0", 3)) != std::string::npos ||
      c.name.size() > 200)
    fail("name", "must be a plain file name (no slashes, not . or .., at most 200 characters)");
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
    r.number("origin_x", s.origin_x, -kInf, kInf, false, "m");
    r.number("origin_y", s.origin_y, -kInf, kInf, false, "m");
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
    Reader v(r.sub("voids"), "defects.voids");
    v.integer("count", c.voids.count, 0, 1'000'000);
    v.number("radius", c.voids.radius, 0, kInf, true, "m");
  }
  {
    Reader r(root.sub("loading"), "loading");
    LoadingSpec& s = c.loading;
    r.number("velocity", s.velocity, 0, kInf, true, "m/s");
    r.number("ramp_time", s.ramp_time, 0, kInf, false, "s");
    r.number("max_displacement", s.max_displacement, 0, kInf, true, "m");
    r.number("platen_friction", s.platen_friction, 0, 100, false, "");
    r.boolean("lateral_restraint", s.lateral_restraint);
    r.number("restraint_friction", s.restraint_friction, 0, 100, false, "");
    r.number("restraint_stiffness", s.restraint_stiffness, 0, 1, true, "");
    r.number("stop_load_fraction", s.stop_load_fraction, 0, 1, false, "");
    if (s.max_displacement >= c.specimen.height)
      fail("loading.max_displacement", "is not smaller than specimen.height; make it a fraction of the height");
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
    if (c.output.crack_colour != "mode" && c.output.crack_colour != "stage")
      fail("output.crack_colour", "must be \"mode\" or \"stage\", got \"" + c.output.crack_colour + "\"");
    if ((c.output.frames > 0 || c.output.video) && c.output.snapshots == 0)
      fail("output.snapshots", "is 0 but images are asked for (output.frames or output.video): they are drawn from snapshots; set it to at least output.frames");
  }
  return c;
}

json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw CaseError(path + ": cannot open the case file; check the path");
  try {
    return json::parse(in, nullptr, true, /*ignore_comments=*/true);
  } catch (const json::parse_error& e) {
    std::string what = e.what();
    throw CaseError(path + ": not valid JSON (" + what.substr(what.find(']') + 2) + ")");
  }
}

void apply_override(json& j, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw CaseError("--set " + assignment + ": expected key.path=value, e.g. --set specimen.width=0.1");
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  json value;
  try {
    value = json::parse(text);
  } catch (const json::parse_error&) {
    value = text;  // a bare word is a string
  }
  json* node = &j;
  std::string done;
  std::istringstream parts(path);
  std::string part;
  std::vector<std::string> keys;
  while (std::getline(parts, part, '.')) keys.push_back(part);
  for (size_t k = 0; k < keys.size(); ++k) {
    if (keys[k].empty()) throw CaseError("--set " + assignment + ": empty key in the path");
    done += (done.empty() ? "" : ".") + keys[k];
    if (node->is_null()) *node = json::object();  // a section the file left out
    if (!node->is_object()) throw CaseError(done + ": --set goes through a value that is not an object");
    if (k + 1 == keys.size()) (*node)[keys[k]] = value;
    else node = &(*node)[keys[k]];
  }
}

json to_json(const CaseSpec& c) {
  auto material = [](const Material& m) {
    return json{{"E", m.E}, {"G", m.G}, {"tensile_strength", m.tensile_strength},
                {"compressive_strength", m.compressive_strength}, {"eta", m.eta}, {"xi", m.xi},
                {"strength_scatter", m.strength_scatter}};
  };
  const char* kinds[] = {"local", "viscous", "none"};
  return json{
      {"name", c.name},
      {"seed", c.seed},
      {"specimen", {{"width", c.specimen.width}, {"height", c.specimen.height},
                    {"thickness", c.specimen.thickness}, {"particle_diameter", c.specimen.particle_diameter},
                    {"density", c.specimen.density}, {"origin_x", c.specimen.origin_x},
                    {"origin_y", c.specimen.origin_y}}},
      {"materials", {{"matrix", material(c.materials[0])}, {"reinforcing", material(c.materials[1])},
                     {"bond", material(c.materials[2])}}},
      {"contact", {{"friction_angle_deg", c.contact.friction_angle_deg},
                   {"normal_stiffness", c.contact.normal_stiffness},
                   {"shear_stiffness", c.contact.shear_stiffness},
                   {"damping_ratio", c.contact.damping_ratio}, {"skin", c.contact.skin}}},
      {"defects", {{"voids", {{"count", c.voids.count}, {"radius", c.voids.radius}}}}},
      {"loading", {{"velocity", c.loading.velocity}, {"ramp_time", c.loading.ramp_time},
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
                  {"magnification", c.output.magnification}, {"crack_colour", c.output.crack_colour}}},
  };
}

}  // namespace bp2d
