// SPDX-License-Identifier: MIT
// parse_case: one reader per section of the case file, then check_case for the rules that span
// sections; to_json: the effective case, written from the case table (case_keys.h).
#include "engine/setup/case.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "engine/setup/case_keys.h"
#include "engine/setup/case_reader.h"
#include "engine/setup/case_shapes.h"
#include "engine/setup/specimen.h"

namespace bp2d {
namespace {

using json = nlohmann::json;

[[noreturn]] void fail(const std::string& key, const std::string& what) { fail_key(key, what); }

void read_case_keys(Reader& root, CaseSpec& c) {
  root.read("name", c.name);
  // the name is the default output folder's: a plain file name, never a path
  const bool control = std::any_of(c.name.begin(), c.name.end(), [](unsigned char ch) { return ch < 0x20 || ch == 0x7f; });
  if (c.name.empty() || c.name == "." || c.name == ".." || c.name.find_first_of("/\\") != std::string::npos || control ||
      c.name.size() > 200)
    fail("name", "must be a plain file name (no slashes or control characters, not . or .., at most 200 characters), got " +
                     quote_value(c.name));
  root.read("seed", c.seed);
  root.has("$comment");  // free text for humans, ignored
}


void read_specimen(Reader& r, SpecimenSpec& s, const std::string& base_dir) {
  r.read("width", s.width);
  r.read("height", s.height);
  r.read("thickness", s.thickness);
  r.read("particle_diameter", s.particle_diameter);
  r.read("density", s.density);
  if (r.has("packing") && r.at("packing").is_object()) read_imported_packing(r, s, base_dir);  // a file's discs
  else r.read("packing", s.packing);
  // the random packing's own keys mean nothing to the hexagonal one: refused there, not ignored
  for (const char* k : {"diameter_spread", "packing_fraction", "bond_gap"})
    if ((s.packing == PackingType::hexagonal || (s.packing == PackingType::file && std::string(k) != "bond_gap")) && r.has(k))
      fail(std::string("specimen.") + k, s.packing == PackingType::file ? "does not apply to a packing read from a file; drop it"
                                                                        : "applies to a random packing only; set specimen.packing to \"random\" or drop it");
  r.read("diameter_spread", s.diameter_spread);
  r.read("packing_fraction", s.packing_fraction);
  r.read("bond_gap", s.bond_gap);
  for (auto [k, x] : {std::pair{"origin_x", &s.origin_x}, std::pair{"origin_y", &s.origin_y}}) {
    if (r.has(k) && r.at(k).is_number() && std::abs(r.at(k).get<double>()) > kMaxOrigin)
      fail(std::string("specimen.") + k, "must be within +-1e6 m (further out a double no longer resolves the particles' "
                                         "motion to well below a micrometre in world coordinates), got " +
                                             quote_value(r.at(k).get<double>()));
    r.read(k, *x);
  }
  read_shape(r, s, base_dir);  // shapes: width and height from the outline
  if (s.packing == PackingType::file) finish_imported_packing(r, s);
  if (s.width < s.particle_diameter)
    fail("specimen.width", "is smaller than one particle (specimen.particle_diameter); make it at least that");
  if (s.height < s.particle_diameter)
    fail("specimen.height", "is smaller than one particle (specimen.particle_diameter); make it at least that");
}


void read_material(const json& j, const std::string& path, Material& m) {
  Reader r(j, path);
  r.read("E", m.E);
  r.read("G", m.G);
  r.read("tensile_strength", m.tensile_strength);
  r.read("compressive_strength", m.compressive_strength);
  r.read("eta", m.eta);
  r.read("xi", m.xi);
  r.read("strength_scatter", m.strength_scatter);
  r.read("strength_law", m.strength_law);
  r.read("strength_cv", m.strength_cv);
  r.read("weibull_modulus", m.weibull_modulus);
  r.read("stiffness_cv", m.stiffness_cv);
  // failure.law "cohesive" (engine/step/cohesive_law.h; where they apply: check_failure_law)
  r.read("cohesion", m.cohesive.cohesion);
  r.read("friction_coefficient", m.cohesive.friction);
  r.read("fracture_energy", m.cohesive.fracture_energy);
  r.read("fracture_energy_shear", m.cohesive.fracture_energy_shear);
  r.read("softening", m.cohesive.softening);
  r.read("compressive_fracture_energy", m.cohesive.fracture_energy_compression);
  r.read("plastic_fraction", m.cohesive.plastic_fraction);
  // a parameter of another law than the one in force would be silently ignored
  const std::pair<const char*, StrengthLaw> params[] = {
      {"strength_scatter", StrengthLaw::uniform}, {"strength_cv", StrengthLaw::gaussian},
      {"weibull_modulus", StrengthLaw::weibull}};
  const std::string here = enum_name(kStrengthLaws, m.strength_law);
  for (auto [k, law] : params)
    if (j.contains(k) && m.strength_law != law) {
      const std::string own = enum_name(kStrengthLaws, law);
      fail(path + "." + k, "is a parameter of strength_law \"" + own + "\", but the law here is \"" + here +
                               "\"; remove it or set strength_law to \"" + own + "\"");
    }
}

// "matrix" sets all three beam types unless "reinforcing" or "bond" say otherwise.
void read_materials(Reader& r, std::array<Material, kBeamTypes>& materials) {
  Material base;
  if (r.has("matrix")) read_material(r.sub("matrix"), "materials.matrix", base);
  materials.fill(base);
  if (r.has("reinforcing")) read_material(r.sub("reinforcing"), "materials.reinforcing", materials[1]);
  if (r.has("bond")) read_material(r.sub("bond"), "materials.bond", materials[2]);
  // the law's own parameter, once the material is complete (inherited from materials.matrix or not)
  for (int t = 0; t < kBeamTypes; ++t)
    if (materials[t].strength_law == StrengthLaw::weibull && !(materials[t].weibull_modulus > 0))
      fail(std::string("materials.") + to_string(static_cast<BeamType>(t)) + ".weibull_modulus",
           "is needed with strength_law \"weibull\" (a modulus m > 0, e.g. 6)");
}

void read_contact(Reader& r, ContactSpec& s) {
  r.read("friction_angle_deg", s.friction_angle_deg);
  r.read("normal_stiffness", s.normal_stiffness);
  r.read("shear_stiffness", s.shear_stiffness);
  r.read("damping_ratio", s.damping_ratio);
  r.read("skin", s.skin);
  r.read("rolling_coefficient", s.rolling_coefficient);
}

void read_voids(Reader& v, VoidsSpec& vs) {
  v.read("count", vs.count);
  v.read("radius", vs.radius);
  v.read("radius_min", vs.radius_min);
  v.read("radius_max", vs.radius_max);
  v.read("mode", vs.mode);
  const bool lo = v.has("radius_min"), hi = v.has("radius_max");
  if (lo != hi) fail(std::string("defects.voids.") + (lo ? "radius_max" : "radius_min"), "must be given with the other one (radii uniform between them)");
  if (lo && v.has("radius"))
    fail("defects.voids.radius", "is a fixed size, radius_min and radius_max a range: give one or the other");
  if (lo && vs.radius_min > vs.radius_max) fail("defects.voids.radius_min", "is larger than defects.voids.radius_max");
}

void read_defects(Reader& r, CaseSpec& c) {
  {
    Reader v(r.sub("voids"), "defects.voids");
    read_voids(v, c.voids);
  }
  read_list(r, "notches", r.row_of("notches").most, [&](Reader& n, const std::string& path) {
    if (n.has("polyline")) return read_notch_polyline(n, path, c.defects.notches);
    NotchSpec s;
    for (auto [k, x] : {std::pair{"x0", &s.x0}, std::pair{"y0", &s.y0}, std::pair{"x1", &s.x1}, std::pair{"y1", &s.y1}}) {
      if (!n.has(k)) fail(path + "." + k, "is missing: a notch is a segment x0, y0 to x1, y1 in the specimen frame [m], or {\"polyline\": [[x, y], ...]}");
      n.read(k, *x);
    }
    if (s.x0 == s.x1 && s.y0 == s.y1) fail(path, "has both ends at one point; give a segment");
    c.defects.notches.push_back(s);
  });
  r.read("prebroken_bond_fraction", c.defects.prebroken_bond_fraction);
}

void read_grading(Reader& g, AggregatesSpec& s) {
  const std::string at = "mesostructure.aggregates.grading";
  g.read("type", s.grading);
  if (s.grading == GradingType::fuller) {
    g.read("d_min", s.d_min);
    g.read("d_max", s.d_max);
    g.read("exponent", s.exponent);
    g.read("classes", s.classes);
    if (!(s.d_min < s.d_max)) fail(at + ".d_min", "must be smaller than d_max");
    if (g.has("fractions")) fail(at + ".fractions", "belongs to grading type \"sieve\"; this one is \"fuller\"");
    return;
  }
  for (const char* k : {"d_min", "d_max", "exponent", "classes"})
    if (g.has(k)) fail(at + "." + k, "belongs to grading type \"fuller\"; a sieve grading is its list of fractions");
  if (!g.has("fractions")) fail(at + ".fractions", "is needed with type \"sieve\": a list of {\"d_min\", \"d_max\", \"fraction\"}");
  read_list(g, "fractions", g.row_of("fractions").most, [&](Reader& f, const std::string& path) {
    GradingFraction gf;
    for (const char* k : {"d_min", "d_max", "fraction"})
      if (!f.has(k)) fail(path + "." + k, "is missing: a fraction is {\"d_min\", \"d_max\", \"fraction\"}");
    f.read("d_min", gf.d_min);
    f.read("d_max", gf.d_max);
    f.read("fraction", gf.fraction);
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

void read_mesostructure(Reader& r, MesostructureSpec& m) {
  Reader a(r.sub("aggregates"), "mesostructure.aggregates");
  AggregatesSpec& s = m.aggregates;
  a.read("area_fraction", s.area_fraction);
  a.read("min_spacing", s.min_spacing);
  a.read("max_tries", s.max_tries);
  if (a.has("grading")) {
    Reader g(a.sub("grading"), "mesostructure.aggregates.grading");
    read_grading(g, s);
  }
}

// the platen displacements of a cyclic run, each within [0, max_displacement]
void read_history(Reader& r, LoadingSpec& s) {
  if (!r.has("history")) return;
  const json& h = r.sub("history");
  if (!h.is_array() || h.empty())
    fail("loading.history", "must be a nonempty list of platen displacements [m], e.g. [4e-4, 1e-4, 8e-4]");
  double previous = 0;
  for (size_t k = 0; k < h.size(); ++k) {
    const std::string at = "loading.history[" + std::to_string(k) + "]";
    if (!h[k].is_number()) fail(at, "must be a number (a platen displacement in m), got " + quote_value(h[k]));
    const double v = h[k].get<double>();
    if (!std::isfinite(v) || v < r.row_of("history").lo || v > s.max_displacement)
      fail(at, "must be between 0 and loading.max_displacement (" + quote_value(s.max_displacement) + " m), got " + quote_value(h[k]));
    if (v == previous) fail(at, "repeats the displacement before it; leave it out");
    s.history.push_back(v);
    previous = v;
  }
}

void read_loading(Reader& r, LoadingSpec& s, double specimen_height) {
  r.read("test", s.test);
  r.read("span", s.span);
  r.read("velocity", s.velocity);
  r.read("ramp_time", s.ramp_time);
  r.read("max_displacement", s.max_displacement);
  r.read("platen_friction", s.platen_friction);
  r.read("lateral_restraint", s.lateral_restraint);
  r.read("restraint_friction", s.restraint_friction);
  r.read("restraint_stiffness", s.restraint_stiffness);
  r.read("stop_load_fraction", s.stop_load_fraction);
  const bool pressure_given = r.has("lateral_pressure"), ratio_given = r.has("lateral_ratio");
  r.read("lateral_pressure", s.lateral_pressure);
  r.read("lateral_ratio", s.lateral_ratio);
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
  r.read("bearing_strip_width", s.bearing_strip_width);
  if (s.bearing_strip_width > 0 && s.test != TestType::brazilian && s.test != TestType::bending)
    fail("loading.bearing_strip_width", "applies to loading.test \"brazilian\" (the strips between platen and disc) and \"bending\" (the plates under the loading point and the supports) only; remove it or set the test");
  // before the history, whose displacements it bounds
  if (s.max_displacement >= specimen_height)
    fail("loading.max_displacement", "is not smaller than specimen.height; make it a fraction of the height");
  read_history(r, s);
}

void read_solver(Reader& r, SolverSpec& s) {
  r.read("type", s.type);
  r.read("dt", s.dt);
  r.read("dt_fraction", s.dt_fraction);
  r.read("damping_kind", s.damping_kind);
  r.read("damping", s.damping);
  if (s.damping_kind == DampingKind::local && s.damping >= 1)
    fail("solver.damping", "local damping must be < 1 (0.7 is the usual quasi-static value)");
  r.read("max_steps", s.max_steps);
  r.read("max_wall_s", s.max_wall_s);
  r.read("lock_rotation", s.lock_rotation);
  r.read("tier", s.tier);
  r.read("threads", s.threads);
}

void read_failure(Reader& r, FailureSpec& s) {
  r.read("enabled", s.enabled);
  r.read("criterion", s.criterion);
  r.read("law", s.law);
}

// failure.law "cohesive": its keys where they apply, and only there (once every section is read).
constexpr const char* kCohesiveMaterialKeys[] = {"cohesion", "friction_coefficient", "fracture_energy",
                                                 "fracture_energy_shear", "softening", "compressive_fracture_energy",
                                                 "plastic_fraction"};
void check_failure_law(const json& root, CaseSpec& c) {
  const json& materials = root.contains("materials") ? root.at("materials") : json::object();
  const bool cohesive = c.failure.law == FailureLaw::cohesive;
  for (int t = 0; t < kBeamTypes; ++t) {
    const std::string name = to_string(static_cast<BeamType>(t));
    if (!materials.contains(name)) continue;
    const json& given = materials.at(name);
    const std::string path = "materials." + name + ".";
    if (!cohesive)
      for (const char* k : kCohesiveMaterialKeys)
        if (given.contains(k))
          fail(path + k, "is a parameter of failure.law \"cohesive\", but the law here is \"brittle\" (Eq. 7); "
                         "remove it or set failure.law to \"cohesive\"");
    if (cohesive)
      for (const char* k : {"eta", "xi"})
        if (given.contains(k))
          fail(path + k, "is Eq. 7's scaling factor, which failure.law \"cohesive\" does not use (it checks the "
                         "section's true stresses); remove it or set failure.law to \"brittle\"");
  }
  if (!cohesive) return;
  if (root.contains("failure") && root.at("failure").contains("criterion"))
    fail("failure.criterion", "chooses Eq. 7's fibres, which failure.law \"cohesive\" does not use; remove it");
  if (c.solver.type == SolverType::static_lattice)
    fail("failure.law", "\"cohesive\" softens beams step by step, which the static solver (one beam removed a "
                        "step) cannot; use solver.type \"dynamic\" or failure.law \"brittle\"");
  // a beam whose G_F is less than its elastic energy at the peak would snap back: refused for
  // the lattice's nominal beam (a longer beam of a random packing is brittle, cohesive_update)
  const double l = c.specimen.particle_diameter * (1 + c.specimen.diameter_spread);
  for (int t = 0; t < kBeamTypes; ++t) {
    Material& m = c.materials[t];
    m.cohesive.enabled = true;
    const double least = m.tensile_strength * m.tensile_strength * l / (2 * m.E);  // ft^2 l / (2 E) [N/m]
    if (m.cohesive.fracture_energy <= least) {
      char b[64];
      std::snprintf(b, sizeof b, "%.4g", least);
      fail(std::string("materials.") + to_string(static_cast<BeamType>(t)) + ".fracture_energy",
           std::string("must exceed ft^2 l / (2 E) = ") + b + " N/m for beams of length l " +
               "(specimen.particle_diameter), else a beam snaps back at its peak; raise it, or use smaller particles");
    }
    const double Gc = m.cohesive.fracture_energy_compression, fc = m.compressive_strength;
    if (Gc > 0 && Gc <= fc * fc * l / (2 * m.E)) {  // the same snap-back at the compression cap
      char b[64];
      std::snprintf(b, sizeof b, "%.4g", fc * fc * l / (2 * m.E));
      fail(std::string("materials.") + to_string(static_cast<BeamType>(t)) + ".compressive_fracture_energy",
           std::string("must be 0 (crushed at once) or exceed fc^2 l / (2 E) = ") + b + " N/m for beams of length l; "
               "raise it, or lower compressive_strength");
    }
  }
  // the plastic part and the compression cap's softening each keep their own permanent state of
  // a beam's axial force; combining them is not derived (docs/model_cohesive.md)
  bool plastic = false, crush = false;
  for (const Material& m : c.materials)
    plastic |= m.cohesive.plastic_fraction > 0, crush |= m.cohesive.fracture_energy_compression > 0;
  if (plastic && crush)
    fail("materials.*.plastic_fraction", "cannot be combined with materials.*.compressive_fracture_energy (not "
                                         "derived together); set one of them to 0");
}

void read_output(Reader& r, OutputSpec& s) {
  r.read("curve_every", s.curve_every);
  r.read("snapshots", s.snapshots);
  r.read("progress_interval", s.progress_interval);
  r.read("frames", s.frames);
  r.read("video", s.video);
  r.read("image_width", s.image_width);
  r.read("magnification", s.magnification);
  r.read("crack_colour", s.crack_colour);
  r.read("events_on_frames", s.events_on_frames);
  r.read("checkpoint_every", s.checkpoint_every);
  r.read("checkpoint_every_steps", s.checkpoint_every_steps);
  r.read("vtk", s.vtk);
  const EnumTable colours = r.row_of("crack_colour").choices;
  if (std::none_of(colours.begin(), colours.end(), [&](const EnumName& n) { return s.crack_colour == n.name; }))
    fail("output.crack_colour", "must be " + enum_list(colours, true) + ", got " + quote_value(s.crack_colour));
  if ((s.frames > 0 || s.video) && s.snapshots == 0)
    fail("output.snapshots", "is 0 but images are asked for (output.frames or output.video): they are drawn from snapshots; set it to at least output.frames");
}

// The rules that span sections (each section's own rules are in its reader).
void check_case(const CaseSpec& c) {
  if (c.loading.bearing_strip_width >= std::min(c.specimen.width, c.specimen.height))
    fail("loading.bearing_strip_width", c.loading.test == TestType::bending
                                            ? "is not narrower than the beam; a bearing plate is a few particles wide"
                                            : "is not narrower than the disc; ASTM C496 and EN 12390-6 use about D/12");
  if (c.loading.span > c.specimen.width)
    fail("loading.span", "is wider than specimen.width; the supports stand under the specimen");
  if (c.solver.type == SolverType::static_lattice && (c.loading.test != TestType::compression || !c.loading.history.empty()))
    fail(c.loading.test != TestType::compression ? "loading.test" : "loading.history",
         "the static solver runs monotonic compression only; use solver.type \"dynamic\"");
  if (c.solver.type == SolverType::static_lattice && c.contact.rolling_coefficient > 0)
    fail("contact.rolling_coefficient", "acts on the contacts, which the static solver does not have; use solver.type "
                                        "\"dynamic\" or 0");
  if (c.solver.type == SolverType::static_lattice && c.voids.mode == VoidMode::break_beams && c.voids.count > 0)
    fail("defects.voids.mode", "\"break\" leaves loose particles inside the voids, which the static solver (no contact) "
                               "cannot hold; use \"remove\" with solver.type \"static\"");
  // what cannot be built, or would not fit this machine, is refused before anything is allocated
  check_specimen(c);
}

// "defects.notches[].x0", item 2 -> "/defects/notches/2/x0"; "materials.<type>.E", bond -> "/materials/bond/E"
std::string pointer_of(std::string path, const std::string& part) {
  for (const char* mark : {"<type>", "[]"})
    if (const size_t at = path.find(mark); at != std::string::npos)
      path = path.substr(0, at) + (mark[0] == '[' ? "." : "") + part + path.substr(at + std::string(mark).size());
  std::string p = "/" + path;
  std::replace(p.begin(), p.end(), '.', '/');
  return p;
}

}  // namespace

CaseSpec parse_case(const json& j, const std::string& base_dir) {
  CaseSpec c;
  Reader root(j, "");
  read_case_keys(root, c);
  {
    Reader r(root.sub("specimen"), "specimen");
    read_specimen(r, c.specimen, base_dir);
  }
  {
    Reader r(root.sub("materials"), "materials");
    read_materials(r, c.materials);
  }
  {
    Reader r(root.sub("contact"), "contact");
    read_contact(r, c.contact);
  }
  {
    Reader r(root.sub("defects"), "defects");
    read_defects(r, c);
  }
  {
    Reader r(root.sub("mesostructure"), "mesostructure");
    read_mesostructure(r, c.mesostructure);
    if (r.has("phase_image")) read_phase_image(r.sub("phase_image"), c, base_dir);  // after the specimen it covers
  }
  if (root.has("groups")) c.groups = read_groups(root.sub("groups"));  // before loading.groups names them
  {
    Reader r(root.sub("loading"), "loading");
    read_loading(r, c.loading, c.specimen.height);
    // groups: loading.groups makes the test "groups" (and only that test takes it)
    LoadingSpec& s = c.loading;
    if (r.has("groups")) {
      s.groups = read_group_loads(r.sub("groups"), c.groups);
      const json& t = r.sub("test");
      if (r.has("test") && !(t.is_string() && t.get<std::string>() == "groups"))
        fail("loading.test", "is " + quote_value(t) + ", but loading.groups loads the groups instead of a shipped test; set it to \"groups\" or drop it");
      s.test = TestType::groups;
    }
    r.read("control", s.control);
    if (r.has("control") && std::none_of(s.groups.begin(), s.groups.end(), [&](const GroupLoadSpec& l) { return l.group == s.control; }))
      fail("loading.control", "names no group of loading.groups, got " + quote_value(s.control));
    if (s.test == TestType::groups && s.groups.empty())
      fail("loading.groups", "is missing: loading.test \"groups\" loads the groups given there, e.g. {\"top\": {\"velocity\": [0, 0.05]}}");
    if (s.test == TestType::brazilian && c.specimen.shape.given)
      fail("loading.test", "\"brazilian\" cuts its own disc from the rectangle; drop specimen.shape (or draw the disc as the shape with another test)");
  }
  {
    Reader r(root.sub("solver"), "solver");
    read_solver(r, c.solver);
  }
  {
    Reader r(root.sub("failure"), "failure");
    read_failure(r, c.failure);
  }
  {
    Reader r(root.sub("output"), "output");
    read_output(r, c.output);
  }
  check_failure_law(j, c);
  check_case(c);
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

json to_json(const CaseSpec& c) {
  json out = json::object();
  for (const CaseKey& k : case_keys()) {
    if (!k.get) continue;  // a section, or a key never written ($comment)
    auto put = [&](const std::string& part, size_t i) {
      if (!k.echo || k.echo(c, i)) out[json::json_pointer(pointer_of(k.path, part))] = k.get(c, i);
    };
    const std::string path = k.path;
    if (path.find("<type>") != std::string::npos) {
      for (int t = 0; t < kBeamTypes; ++t) put(to_string(static_cast<BeamType>(t)), static_cast<size_t>(t));
    } else if (const size_t at = path.find("[]"); at != std::string::npos) {
      const CaseKey& list = *find_case_key(path.substr(0, at));
      if (!list.echo || list.echo(c, 0))
        for (size_t n = 0; n < list.count(c); ++n) put(std::to_string(n), n);
    } else {
      put("", 0);
    }
  }
  return out;
}

}  // namespace bp2d
