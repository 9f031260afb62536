// SPDX-License-Identifier: MIT
// The table of case keys (case_keys.h). A row's default is its value in a default CaseSpec
// (case.h holds the defaults), so no default is written twice.
#include "engine/setup/case_keys.h"

#include <algorithm>
#include <cctype>
#include <vector>

#include "engine/setup/case_shapes.h"
#include "engine/setup/packing.h"

namespace bp2d {
namespace {

using json = nlohmann::json;

// a row's value and its condition of being written, as function pointers
// specimen.packing: its name, or the file's (as resolved) with the tolerance
json packing_json(const SpecimenSpec& s) {
  if (s.packing != PackingType::file) return enum_name(kPackingTypes, s.packing);
  return {{"file", s.imported.file}, {"overlap_tolerance", s.imported.overlap_tolerance}};
}

#define GET(expr) [](const CaseSpec& c, size_t i) -> json { (void)c, (void)i; return expr; }
#define IF(cond) [](const CaseSpec& c, size_t i) -> bool { (void)c, (void)i; return cond; }
#define COUNT(expr) [](const CaseSpec& c) -> size_t { return expr; }

using K = KeyType;
constexpr int64_t kI64Max = INT64_MAX;

const CaseKey kCaseKeys[] = {
    // ---- the case ----
    {.path = "name", .type = K::text,
     .meaning = "The case's name, and its default output folder `out/<name>`: a plain file name (no slashes or control "
                "characters, not . or .., at most 200 characters).",
     .get = GET(c.name)},
    {.path = "seed", .type = K::integer,
     .meaning = "Seeds every random draw: voids, aggregates, the random packing, strength and stiffness scatter, "
                "pre-broken bond beams (one stream each).",
     .ilo = 0, .ihi = kI64Max, .get = GET(c.seed)},
    {.path = "$comment", .type = K::text, .meaning = "Free text for humans, ignored.", .no_default = true},

    // ---- specimen ----
    {.path = "specimen", .type = K::object,
     .meaning = "The specimen: a rectangle filled with a packing of discs (the particles), neighbours joined by beams "
                "(engine/setup/specimen.h)."},
    {.path = "specimen.width", .type = K::number, .meaning = "Width of the rectangle the packing fills; at least one particle.",
     .unit = "m", .lo = 0, .lo_open = true, .get = GET(c.specimen.width), .echo = IF(!c.specimen.shape.given)},
    {.path = "specimen.height", .type = K::number, .meaning = "Height of the rectangle the packing fills; at least one particle.",
     .unit = "m", .lo = 0, .lo_open = true, .get = GET(c.specimen.height), .echo = IF(!c.specimen.shape.given)},
    {.path = "specimen.thickness", .type = K::number, .meaning = "Plane thickness d of the beams' section and the discs.",
     .unit = "m", .lo = 0, .lo_open = true, .get = GET(c.specimen.thickness)},
    {.path = "specimen.particle_diameter", .type = K::number, .meaning = "Particle diameter; a random packing's mean diameter.",
     .unit = "m", .lo = 0, .lo_open = true, .get = GET(c.specimen.particle_diameter)},
    {.path = "specimen.density", .type = K::number,
     .meaning = "Particle density (outside 1 to 30,000 kg/m^3 refused as a unit slip unless --force).", .unit = "kg/m^3",
     .lo = 0, .lo_open = true, .get = GET(c.specimen.density)},
    {.path = "specimen.packing", .type = K::choice,
     .meaning = "hexagonal: the paper's close packing of equal discs; random: a seeded random packing of polydisperse "
                "discs, neighbours by the regular triangulation (engine/setup/packing.h); or {\"file\": \"discs.csv\", "
                "\"overlap_tolerance\": 1e-6}: the discs of a file, x, y, r [m] and optional phase, tag, beams by the "
                "random packing's rule (docs/shapes.md).",
     .choices = kPackingTypes,
     .get = GET(packing_json(c.specimen)),
     .echo = IF(c.specimen.packing != PackingType::hexagonal)},
    {.path = "specimen.diameter_spread", .type = K::number,
     .meaning = "Random packing only: diameters uniform in particle_diameter x (1 -+ spread).", .lo = 0, .hi = 0.9,
     .get = GET(c.specimen.diameter_spread), .echo = IF(c.specimen.packing == PackingType::random)},
    {.path = "specimen.packing_fraction", .type = K::number,
     .meaning = "Random packing only: the discs' area over the rectangle's aimed at (random discs jam near 0.80 to 0.84 "
                "against walls; summary.json says what was built).",
     .lo = 0.3, .hi = kMaxPackingFraction, .get = GET(c.specimen.packing_fraction),
     .echo = IF(c.specimen.packing == PackingType::random)},
    {.path = "specimen.bond_gap", .type = K::number,
     .meaning = "Random packing only: a triangulation edge is a beam if its gap is at most bond_gap x (r_i + r_j).",
     .lo = 0, .hi = 2, .get = GET(c.specimen.bond_gap), .echo = IF(c.specimen.packing != PackingType::hexagonal)},
    {.path = "specimen.origin_x", .type = K::number, .meaning = "Lower-left corner of the specimen in the world, x.",
     .unit = "m", .lo = -kMaxOrigin, .hi = kMaxOrigin, .get = GET(c.specimen.origin_x)},
    {.path = "specimen.origin_y", .type = K::number, .meaning = "Lower-left corner of the specimen in the world, y.",
     .unit = "m", .lo = -kMaxOrigin, .hi = kMaxOrigin, .get = GET(c.specimen.origin_y)},
    {.path = "specimen.shape", .type = K::free,
     .meaning = "An outline and holes in place of the width x height rectangle (docs/shapes.md): {\"outline\": [[x, y], "
                "...], \"holes\": [[[x, y], ...] or {\"circle\": [x, y, r]}, ...]} [m], or {\"svg\": \"file.svg\", "
                "\"svg_scale\": m per unit (1e-3), \"svg_tolerance\": m (a tenth of the diameter)}; width and height become "
                "the outline's extent; case.json holds the polygons.",
     .no_default = true, .get = GET(shape_json(c.specimen.shape)), .echo = IF(c.specimen.shape.given)},

    // ---- materials ----
    {.path = "materials", .type = K::object,
     .meaning = "The beams' materials, by beam type: matrix sets all three types unless reinforcing or bond say otherwise."},
    {.path = "materials.matrix", .type = K::object,
     .meaning = "The matrix beams' material (both ends in the matrix), and every other type's unless given."},
    {.path = "materials.reinforcing", .type = K::object,
     .meaning = "The reinforcing beams' material (both ends in an aggregate); materials.matrix with these keys changed."},
    {.path = "materials.bond", .type = K::object,
     .meaning = "The bond beams' material (the interface: one end in an aggregate); materials.matrix with these keys changed."},
    {.path = "materials.<type>.E", .type = K::number,
     .meaning = "Young's modulus of the beams (under 1 MPa refused as a unit slip unless --force).", .unit = "Pa", .lo = 0,
     .lo_open = true, .get = GET(c.materials[i].E)},
    {.path = "materials.<type>.G", .type = K::number, .meaning = "Shear modulus of the beams.", .unit = "Pa", .lo = 0,
     .lo_open = true, .get = GET(c.materials[i].G)},
    {.path = "materials.<type>.tensile_strength", .type = K::number,
     .meaning = "Eq. 7 threshold, tension fibre (at or above E refused as a unit slip unless --force).", .unit = "Pa",
     .lo = 0, .lo_open = true, .get = GET(c.materials[i].tensile_strength)},
    {.path = "materials.<type>.compressive_strength", .type = K::number, .meaning = "Eq. 7 threshold, compression fibre.",
     .unit = "Pa", .lo = 0, .lo_open = true, .get = GET(c.materials[i].compressive_strength)},
    {.path = "materials.<type>.eta", .type = K::number,
     .meaning = "Eq. 7 scaling of the axial stress (calibrated: the Table 1 cube peaks at the paper's 30 MPa).", .lo = 0,
     .get = GET(c.materials[i].eta), .echo = IF(c.failure.law == FailureLaw::brittle)},
    {.path = "materials.<type>.xi", .type = K::number, .meaning = "Eq. 7 scaling of the bending stress (calibrated).",
     .lo = 0, .get = GET(c.materials[i].xi), .echo = IF(c.failure.law == FailureLaw::brittle)},
    {.path = "materials.<type>.strength_law", .type = K::choice,
     .meaning = "The law of the per-beam factor on both strengths (engine/setup/strength_law.h).", .choices = kStrengthLaws,
     .get = GET(enum_name(kStrengthLaws, c.materials[i].strength_law))},
    {.path = "materials.<type>.strength_scatter", .type = K::number,
     .meaning = "strength_law uniform: relative half-width of the scatter.", .lo = 0, .hi = 0.99,
     .get = GET(c.materials[i].strength_scatter), .echo = IF(c.materials[i].strength_law == StrengthLaw::uniform)},
    {.path = "materials.<type>.strength_cv", .type = K::number,
     .meaning = "strength_law gaussian: coefficient of variation, truncated at 0.05 x the strength.", .lo = 0, .hi = 1,
     .get = GET(c.materials[i].strength_cv), .echo = IF(c.materials[i].strength_law == StrengthLaw::gaussian)},
    {.path = "materials.<type>.weibull_modulus", .type = K::number,
     .meaning = "strength_law weibull: the modulus m, needed with it; the strengths above are the Weibull scale.",
     .lo = 0, .hi = 1000, .lo_open = true, .no_default = true, .get = GET(c.materials[i].weibull_modulus),
     .echo = IF(c.materials[i].strength_law == StrengthLaw::weibull)},
    {.path = "materials.<type>.stiffness_cv", .type = K::number,
     .meaning = "Gaussian scatter of E (and G with it, G/E kept) per beam.", .lo = 0, .hi = 0.5,
     .get = GET(c.materials[i].stiffness_cv)},
    // failure.law "cohesive" (engine/step/cohesive_law.h, docs/model_cohesive.md): refused under "brittle"
    {.path = "materials.<type>.cohesion", .type = K::number,
     .meaning = "failure.law cohesive: c, the beams' shear strength at zero normal stress (Mohr-Coulomb).", .unit = "Pa",
     .lo = 0, .lo_open = true, .get = GET(c.materials[i].cohesive.cohesion), .echo = IF(c.failure.law == FailureLaw::cohesive)},
    {.path = "materials.<type>.friction_coefficient", .type = K::number,
     .meaning = "failure.law cohesive: mu, the shear strength's rise per unit compressive normal stress.", .lo = 0, .hi = 10,
     .get = GET(c.materials[i].cohesive.friction), .echo = IF(c.failure.law == FailureLaw::cohesive)},
    {.path = "materials.<type>.fracture_energy", .type = K::number,
     .meaning = "failure.law cohesive: G_F, the mode I energy to full damage per section area (above ft^2 l / (2 E)).",
     .unit = "N/m", .lo = 0, .lo_open = true, .get = GET(c.materials[i].cohesive.fracture_energy),
     .echo = IF(c.failure.law == FailureLaw::cohesive)},
    {.path = "materials.<type>.fracture_energy_shear", .type = K::number,
     .meaning = "failure.law cohesive: G_II, the mode II energy to full damage per section area.", .unit = "N/m", .lo = 0,
     .lo_open = true, .get = GET(c.materials[i].cohesive.fracture_energy_shear),
     .echo = IF(c.failure.law == FailureLaw::cohesive)},
    {.path = "materials.<type>.compressive_fracture_energy", .type = K::number,
     .meaning = "failure.law cohesive: G_c, the compression cap's softening energy per section area; 0: crushed at once at "
                "compressive_strength, else that is a yield past which the beam softens (above fc^2 l / (2 E)).",
     .unit = "N/m", .lo = 0, .get = GET(c.materials[i].cohesive.fracture_energy_compression),
     // echoed when given: a case without it writes the case.json it always did
     .echo = IF(c.failure.law == FailureLaw::cohesive && c.materials[i].cohesive.fracture_energy_compression > 0)},
    {.path = "materials.<type>.softening", .type = K::choice,
     .meaning = "failure.law cohesive: the softening curve, Hordijk's (exponential tail) or linear.",
     .choices = kSoftenings, .get = GET(enum_name(kSoftenings, c.materials[i].cohesive.softening)),
     .echo = IF(c.failure.law == FailureLaw::cohesive)},
    {.path = "materials.<type>.plastic_fraction", .type = K::number,
     .meaning = "failure.law cohesive: beta, the share of a softened beam's inelastic deformation that stays "
                "permanent on unloading (0: secant unloading to the origin).",
     .lo = 0, .hi = 0.99, .get = GET(c.materials[i].cohesive.plastic_fraction),
     .echo = IF(c.failure.law == FailureLaw::cohesive)},

    // ---- contact ----
    {.path = "contact", .type = K::object, .meaning = "Particle-particle contact (engine/step/contact_law.h)."},
    {.path = "contact.friction_angle_deg", .type = K::number, .meaning = "Particle-particle friction angle.", .unit = "deg",
     .lo = 0, .hi = 89.9, .get = GET(c.contact.friction_angle_deg)},
    {.path = "contact.normal_stiffness", .type = K::number,
     .meaning = "Normal stiffness kn (Table 1: 260 kN/mm; under 1 kN/m refused as a unit slip unless --force).",
     .unit = "N/m", .lo = 0, .lo_open = true, .get = GET(c.contact.normal_stiffness)},
    {.path = "contact.shear_stiffness", .type = K::number, .meaning = "Shear stiffness kt.", .unit = "N/m", .lo = 0,
     .get = GET(c.contact.shear_stiffness)},
    {.path = "contact.damping_ratio", .type = K::number,
     .meaning = "Normal dashpot, fraction of critical (1: no rebound).", .lo = 0, .hi = 10,
     .get = GET(c.contact.damping_ratio)},
    {.path = "contact.skin", .type = K::number,
     .meaning = "The neighbour list's margin, fraction of the radius (speed only, never the results).", .lo = 0.001,
     .hi = 0.5, .get = GET(c.contact.skin)},
    {.path = "contact.rolling_coefficient", .type = K::number,
     .meaning = "Rolling resistance mu_r: a spring on two discs' relative rotation, k_r = kt R^2, its moment capped at "
                "mu_r R fn, R = ra rb/(ra+rb) (docs/model.md); 0: none. Particle pairs only, not the walls.",
     .lo = 0, .hi = 1, .get = GET(c.contact.rolling_coefficient), .echo = IF(c.contact.rolling_coefficient > 0)},

    // ---- defects ----
    {.path = "defects", .type = K::object, .meaning = "Defects made before the run: voids, notches, pre-broken bond beams."},
    {.path = "defects.voids", .type = K::object, .meaning = "Random circular voids, placed at the seed's draw."},
    {.path = "defects.voids.count", .type = K::integer, .meaning = "Number of voids.", .ilo = 0, .ihi = 1'000'000,
     .get = GET(c.voids.count)},
    {.path = "defects.voids.radius", .type = K::number,
     .meaning = "Every void's radius (unless radius_min and radius_max are given).", .unit = "m", .lo = 0, .lo_open = true,
     .get = GET(c.voids.radius), .echo = IF(!c.voids.sized())},
    {.path = "defects.voids.radius_min", .type = K::number,
     .meaning = "With radius_max, instead of radius: radii uniform between them, placed largest first.", .unit = "m",
     .lo = 0, .lo_open = true, .no_default = true, .get = GET(c.voids.radius_min), .echo = IF(c.voids.sized())},
    {.path = "defects.voids.radius_max", .type = K::number, .meaning = "With radius_min: the largest void's radius.",
     .unit = "m", .lo = 0, .lo_open = true, .no_default = true, .get = GET(c.voids.radius_max), .echo = IF(c.voids.sized())},
    {.path = "defects.voids.mode", .type = K::choice,
     .meaning = "remove: the particles inside are taken out; break: they stay, loose, and every beam with an end inside "
                "is broken before the run (the paper's way; dynamic solver only).",
     .choices = kVoidModes, .get = GET(enum_name(kVoidModes, c.voids.mode))},
    {.path = "defects.notches", .type = K::object_list,
     .meaning = "Straight cuts, segments in the specimen frame ((0, 0) its lower-left corner): every beam whose rest "
                "segment (centre to centre) meets one is broken before the run.",
     .most = 10000, .get = GET(json::array()), .count = COUNT(c.defects.notches.size())},
    {.path = "defects.notches[].x0", .type = K::number, .meaning = "A notch's first end, x.", .unit = "m",
     .lo = -kMaxOrigin, .hi = kMaxOrigin, .no_default = true, .get = GET(c.defects.notches[i].x0)},
    {.path = "defects.notches[].y0", .type = K::number, .meaning = "A notch's first end, y.", .unit = "m",
     .lo = -kMaxOrigin, .hi = kMaxOrigin, .no_default = true, .get = GET(c.defects.notches[i].y0)},
    {.path = "defects.notches[].x1", .type = K::number, .meaning = "A notch's second end, x.", .unit = "m",
     .lo = -kMaxOrigin, .hi = kMaxOrigin, .no_default = true, .get = GET(c.defects.notches[i].x1)},
    {.path = "defects.notches[].y1", .type = K::number, .meaning = "A notch's second end, y.", .unit = "m",
     .lo = -kMaxOrigin, .hi = kMaxOrigin, .no_default = true, .get = GET(c.defects.notches[i].y1)},
    {.path = "defects.notches[].polyline", .type = K::free,
     .meaning = "A notch drawn as a polyline [[x, y], ...] [m] in place of x0, y0, x1, y1: each of its segments a notch "
                "(case.json holds the segments)."},
    {.path = "defects.prebroken_bond_fraction", .type = K::number,
     .meaning = "This fraction of the bond beams, picked at random, broken before the run.", .lo = 0, .hi = 1,
     .get = GET(c.defects.prebroken_bond_fraction)},

    // ---- mesostructure ----
    {.path = "mesostructure", .type = K::object, .meaning = "The mesostructure (engine/setup/mesostructure.h)."},
    {.path = "mesostructure.aggregates", .type = K::object,
     .meaning = "Aggregates (grains): circles placed at random, largest first, none closer than min_spacing to another, "
                "up to area_fraction of the specimen; the particles inside are aggregate particles."},
    {.path = "mesostructure.aggregates.area_fraction", .type = K::number,
     .meaning = "The aggregates' share of width x height; 0: none, every particle matrix.", .lo = 0, .hi = 0.8,
     .get = GET(c.mesostructure.aggregates.area_fraction)},
    {.path = "mesostructure.aggregates.grading", .type = K::object, .meaning = "The aggregates' size distribution."},
    {.path = "mesostructure.aggregates.grading.type", .type = K::choice,
     .meaning = "fuller: area passing P(d) = (d/d_max)^exponent between d_min and d_max, in `classes` geometric "
                "fractions; sieve: the fractions given.",
     .choices = kGradingTypes, .get = GET(enum_name(kGradingTypes, c.mesostructure.aggregates.grading))},
    {.path = "mesostructure.aggregates.grading.d_min", .type = K::number,
     .meaning = "fuller: the smallest aggregate diameter (below d_max).", .unit = "m", .lo = 0, .lo_open = true,
     .get = GET(c.mesostructure.aggregates.d_min), .echo = IF(c.mesostructure.aggregates.grading == GradingType::fuller)},
    {.path = "mesostructure.aggregates.grading.d_max", .type = K::number, .meaning = "fuller: the largest aggregate diameter.",
     .unit = "m", .lo = 0, .lo_open = true, .get = GET(c.mesostructure.aggregates.d_max),
     .echo = IF(c.mesostructure.aggregates.grading == GradingType::fuller)},
    {.path = "mesostructure.aggregates.grading.exponent", .type = K::number, .meaning = "fuller: the exponent of P(d).",
     .lo = 0, .hi = 10, .lo_open = true, .get = GET(c.mesostructure.aggregates.exponent),
     .echo = IF(c.mesostructure.aggregates.grading == GradingType::fuller)},
    {.path = "mesostructure.aggregates.grading.classes", .type = K::integer,
     .meaning = "fuller: the number of geometric size fractions.", .ilo = 1, .ihi = 100,
     .get = GET(c.mesostructure.aggregates.classes), .echo = IF(c.mesostructure.aggregates.grading == GradingType::fuller)},
    {.path = "mesostructure.aggregates.grading.fractions", .type = K::object_list,
     .meaning = "sieve (and needed with it): the fractions of the aggregates' area (normalised to sum to 1), at least one "
                "above 0.",
     .most = 100, .no_default = true, .get = GET(json::array()),
     .echo = IF(c.mesostructure.aggregates.grading == GradingType::sieve),
     .count = COUNT(c.mesostructure.aggregates.fractions.size())},
    {.path = "mesostructure.aggregates.grading.fractions[].d_min", .type = K::number,
     .meaning = "A fraction's smallest diameter (at most its d_max).", .unit = "m", .lo = 0, .lo_open = true,
     .required = true, .get = GET(c.mesostructure.aggregates.fractions[i].d_min)},
    {.path = "mesostructure.aggregates.grading.fractions[].d_max", .type = K::number,
     .meaning = "A fraction's largest diameter.", .unit = "m", .lo = 0, .lo_open = true, .required = true,
     .get = GET(c.mesostructure.aggregates.fractions[i].d_max)},
    {.path = "mesostructure.aggregates.grading.fractions[].fraction", .type = K::number,
     .meaning = "A fraction's share of the aggregates' area (normalised).", .lo = 0, .hi = 1e6, .required = true,
     .get = GET(c.mesostructure.aggregates.fractions[i].fraction)},
    {.path = "mesostructure.aggregates.min_spacing", .type = K::number, .meaning = "Clear distance between two aggregates.",
     .unit = "m", .lo = 0, .get = GET(c.mesostructure.aggregates.min_spacing)},
    {.path = "mesostructure.aggregates.max_tries", .type = K::integer,
     .meaning = "Random positions tried per aggregate before the case is refused.", .ilo = 1, .ihi = 1'000'000,
     .get = GET(c.mesostructure.aggregates.max_tries)},
    {.path = "mesostructure.phase_image", .type = K::free,
     .meaning = "The phases from a greyscale PNG (docs/shapes.md): {\"file\": \"map.png\" (relative to the case file), "
                "\"pixel_size\": m, \"phases\": {\"0\": \"matrix\", \"255\": \"reinforcing\", \"128\": \"void\"}}, laid "
                "upright over the specimen's bounding box from its lower-left corner, which it must cover; each particle "
                "takes the phase under its centre, a void one is not built; not with mesostructure.aggregates.",
     .no_default = true, .get = GET(phase_image_json(c.mesostructure.phase_image)),
     .echo = IF(c.mesostructure.phase_image.given)},

    // ---- groups ----
    {.path = "groups", .type = K::free,
     .meaning = "Named particle sets (docs/shapes.md), each by one selector: {\"name\": {\"box\": [x0, y0, x1, y1]} or "
                "\"polygon\": [[x, y], ...], \"circle\": [x, y, r], \"edge\": \"top\"/\"bottom\"/\"left\"/\"right\" "
                "(with \"within\" [m]) or \"tag\" (an imported packing's)} [m]; a group that selects no particle is refused.",
     .no_default = true, .get = GET(groups_json(c)), .echo = IF(!c.groups.empty())},

    // ---- loading ----
    {.path = "loading", .type = K::object,
     .meaning = "The laboratory test and the platens' motion, under displacement control (engine/setup/lab_tests.h)."},
    {.path = "loading.test", .type = K::choice,
     .meaning = "compression: between platens (the paper's); tension: the end rows glued to the platens, pulled apart; "
                "brazilian: the packing cut to a disc, split between flat platens; bending: three-point, on two "
                "supports; biaxial (alias confined): compression between servo-held side walls; groups: the loads of "
                "loading.groups (implied by it). Dynamic solver only for all but compression.",
     .choices = kTestTypes, .get = GET(enum_name(kTestTypes, c.loading.test))},
    {.path = "loading.span", .type = K::number,
     .meaning = "bending: distance between the supports, at most specimen.width; 0: the width less a diameter at each end.",
     .unit = "m", .lo = 0, .get = GET(c.loading.span)},
    {.path = "loading.velocity", .type = K::number, .meaning = "Top platen speed, downward.", .unit = "m/s", .lo = 0,
     .lo_open = true, .get = GET(c.loading.velocity)},
    {.path = "loading.ramp_time", .type = K::number, .meaning = "Time of the linear ramp of the platen speed up to velocity.",
     .unit = "s", .lo = 0, .get = GET(c.loading.ramp_time)},
    {.path = "loading.max_displacement", .type = K::number,
     .meaning = "Stop when the platen has travelled this far; below specimen.height.", .unit = "m", .lo = 0,
     .lo_open = true, .get = GET(c.loading.max_displacement)},
    {.path = "loading.platen_friction", .type = K::number, .meaning = "Platen-particle Coulomb coefficient.", .lo = 0,
     .hi = 100, .get = GET(c.loading.platen_friction)},
    {.path = "loading.lateral_restraint", .type = K::boolean,
     .meaning = "Side walls at the specimen's faces (Fig. 8); biaxial: always (false refused).",
     .get = GET(c.loading.lateral_restraint)},
    {.path = "loading.restraint_friction", .type = K::number, .meaning = "Side wall Coulomb coefficient.", .lo = 0,
     .hi = 100, .get = GET(c.loading.restraint_friction)},
    {.path = "loading.restraint_stiffness", .type = K::number,
     .meaning = "Side wall contact stiffness, fraction of contact.normal_stiffness.", .lo = 0, .hi = 1, .lo_open = true,
     .get = GET(c.loading.restraint_stiffness)},
    {.path = "loading.stop_load_fraction", .type = K::number,
     .meaning = "Stop once past the peak the load falls below this x the peak; 0: never.", .lo = 0, .hi = 1,
     .get = GET(c.loading.stop_load_fraction)},
    {.path = "loading.lateral_pressure", .type = K::number,
     .meaning = "biaxial (this or lateral_ratio): the side walls' constant stress; 0: walls that hold nothing (the uniaxial test).",
     .unit = "Pa", .lo = 0, .no_default = true, .get = GET(c.loading.lateral_pressure),
     .echo = IF(c.loading.test == TestType::biaxial && c.loading.lateral_ratio < 0)},
    {.path = "loading.lateral_ratio", .type = K::number,
     .meaning = "biaxial (this or lateral_pressure): k of sigma2 = k sigma1, the current axial stress.", .lo = 0,
     .hi = 100, .no_default = true, .get = GET(c.loading.lateral_ratio),
     .echo = IF(c.loading.test == TestType::biaxial && c.loading.lateral_ratio >= 0)},
    {.path = "loading.groups", .type = K::free,
     .meaning = "Loads on named groups (docs/shapes.md): {\"name\": {\"velocity\": [vx, vy], \"force\": [fx, fy], "
                "\"rotation\": \"held\" or \"free\"}}, each component a number, a history [[t, value], ...] or null "
                "(free) [m/s, N]; makes the test \"groups\"; curve.csv gets each loaded group's reaction and travel.",
     .no_default = true, .get = GET(group_loads_json(c)), .echo = IF(!c.loading.groups.empty())},
    {.path = "loading.control", .type = K::text,
     .meaning = "loading.groups: the group whose reaction is curve.csv's load_N (default: the first by name whose "
                "velocity is not always zero).",
     .no_default = true, .get = GET(c.loading.control), .echo = IF(!c.loading.control.empty())},
    {.path = "loading.bearing_strip_width", .type = K::number,
     .meaning = "brazilian: bearing strips of this width (ASTM C496, EN 12390-6: about D/12) hold the particles under "
                "them to the platens; 0: flat platens. bending: the loading point and the two supports are plates of this "
                "width (the end row's particles within half of it: the loading plate pushed down as one, each "
                "support a plate that turns about its centre); 0: one particle each.", .unit = "m", .lo = 0,
     .get = GET(c.loading.bearing_strip_width), .echo = IF(c.loading.bearing_strip_width > 0)},
    {.path = "loading.history", .type = K::number_list,
     .meaning = "Cyclic loading: platen displacements visited in turn at velocity (load, unload, reload), each in "
                "[0, max_displacement] and none repeating the one before; the run ends on the last. Not given: "
                "monotonic to max_displacement. Dynamic solver only.",
     .unit = "m", .lo = 0, .no_default = true, .get = GET(c.loading.history), .echo = IF(!c.loading.history.empty())},

    // ---- solver ----
    {.path = "solver", .type = K::object, .meaning = "The solver and its time step."},
    {.path = "solver.type", .type = K::choice,
     .meaning = "dynamic: the explicit beam-particle model; static: the classic lattice way (Schlangen & van Mier), "
                "linear static solves, the most critical beam removed at each step, no contact (monotonic compression "
                "only).",
     .choices = kSolverTypes, .get = GET(enum_name(kSolverTypes, c.solver.type))},
    {.path = "solver.dt", .type = K::number, .meaning = "Time step; 0: dt_fraction x the critical step.", .unit = "s",
     .lo = 0, .get = GET(c.solver.dt)},
    {.path = "solver.dt_fraction", .type = K::number, .meaning = "The default step as a fraction of the critical step.",
     .lo = 0, .hi = 10, .lo_open = true, .get = GET(c.solver.dt_fraction)},
    {.path = "solver.damping_kind", .type = K::choice,
     .meaning = "local: Cundall's local damping; viscous: a mass-proportional dashpot; none.", .choices = kDampingKinds,
     .get = GET(enum_name(kDampingKinds, c.solver.damping_kind))},
    {.path = "solver.damping", .type = K::number,
     .meaning = "local: the Cundall coefficient (below 1; 0.7 the usual quasi-static value); viscous: the rate c [1/s].",
     .lo = 0, .get = GET(c.solver.damping)},
    {.path = "solver.max_steps", .type = K::integer, .meaning = "Stop after this many steps.", .ilo = 1, .ihi = kI64Max,
     .get = GET(c.solver.max_steps)},
    {.path = "solver.max_wall_s", .type = K::number,
     .meaning = "Stop cleanly (status interrupted, exit 3, a checkpoint written) after this wall time; 0: no limit.",
     .unit = "s", .lo = 0, .get = GET(c.solver.max_wall_s)},
    {.path = "solver.lock_rotation", .type = K::boolean,
     .meaning = "Hold every particle's rotation at zero (ablation studies).", .get = GET(c.solver.lock_rotation)},
    {.path = "solver.tier", .type = K::choice,
     .meaning = "exact: every operation and sum as the reference kernels (the same bytes on any machine and thread "
                "count); fast: reciprocals of masses, inertias and lengths, a shorter atan series, reassociated sums "
                "(deterministic too, within the error bound of docs/performance.md; the brittle law's beams and "
                "the integration).",
     .choices = kSolverTiers, .get = GET(enum_name(kSolverTiers, c.solver.tier)),
     .echo = IF(c.solver.tier != SolverTier::exact)},
    {.path = "solver.threads", .type = K::integer,
     .meaning = "Threads of the beam, contact and integration stages. The same bytes for any count, so not part of the "
                "case: case.json and the checkpoints leave it out (--threads N, also on a --resume).",
     .ilo = 1, .ihi = kMaxThreads, .get = GET(c.solver.threads), .echo = IF(false)},

    // ---- failure ----
    {.path = "failure", .type = K::object, .meaning = "Beam failure (engine/step/failure.h)."},
    {.path = "failure.enabled", .type = K::boolean, .meaning = "Beams break (false: an elastic run).",
     .get = GET(c.failure.enabled)},
    {.path = "failure.criterion", .type = K::choice,
     .meaning = "fibre: Eq. 7 on the most stressed fibre, tension or compression by its sign; axial_sign: tension or "
                "compression by the sign of the axial force.",
     .choices = kFailureCriteria, .get = GET(enum_name(kFailureCriteria, c.failure.criterion)),
     .echo = IF(c.failure.law == FailureLaw::brittle)},
    {.path = "failure.law", .type = K::choice,
     .meaning = "brittle: the paper's Eq. 7, a beam removed when its stress reaches its strength; cohesive: a "
                "cohesive-frictional envelope with softening to G_F / G_II (docs/model_cohesive.md).",
     .choices = kFailureLaws, .get = GET(enum_name(kFailureLaws, c.failure.law)),
     .echo = IF(c.failure.law == FailureLaw::cohesive)},

    // ---- output ----
    {.path = "output", .type = K::object, .meaning = "What the run writes besides its outputs' fixed set (docs/outputs.md)."},
    {.path = "output.curve_every", .type = K::integer, .meaning = "One curve.csv row every this many steps.", .ilo = 1,
     .ihi = 1'000'000'000, .get = GET(c.output.curve_every)},
    {.path = "output.snapshots", .type = K::integer,
     .meaning = "State snapshots spread over max_displacement (the images are drawn from them).", .ilo = 0,
     .ihi = 100'000, .get = GET(c.output.snapshots)},
    {.path = "output.progress_interval", .type = K::number, .meaning = "Terminal progress refresh.", .unit = "s", .lo = 0,
     .lo_open = true, .get = GET(c.output.progress_interval)},
    {.path = "output.frames", .type = K::integer,
     .meaning = "Crack-history stages drawn after the run (frames/, crack_history.png, curve.png); 0: none.", .ilo = 0,
     .ihi = 1000, .get = GET(c.output.frames)},
    {.path = "output.video", .type = K::boolean, .meaning = "video.mp4 of every snapshot (needs ffmpeg).",
     .get = GET(c.output.video)},
    {.path = "output.image_width", .type = K::integer, .meaning = "Image width.", .unit = "px", .ilo = 64, .ihi = 16384,
     .get = GET(c.output.image_width)},
    {.path = "output.magnification", .type = K::number, .meaning = "Displacements drawn this many times larger.", .lo = 0,
     .hi = 1e6, .lo_open = true, .get = GET(c.output.magnification)},
    {.path = "output.crack_colour", .type = K::text,
     .meaning = "The cracks' colours: mode (tension / compression), stage (when it broke) or type (matrix / aggregate / "
                "interface).",
     .choices = kCrackColours, .get = GET(c.output.crack_colour)},
    {.path = "output.events_on_frames", .type = K::boolean,
     .meaning = "The acoustic-emission events drawn on the crack images, circles scaled by Mw (bp2d render --events).",
     .get = GET(c.output.events_on_frames)},
    {.path = "output.checkpoint_every", .type = K::number,
     .meaning = "Wall time between checkpoints (bp2d --resume); 0: only the one a signal or solver.max_wall_s writes.",
     .unit = "s", .lo = 0, .get = GET(c.output.checkpoint_every)},
    {.path = "output.checkpoint_every_steps", .type = K::integer,
     .meaning = "Also a checkpoint every this many steps (beam removals for the static solver); 0: none.", .ilo = 0,
     .ihi = kI64Max, .get = GET(c.output.checkpoint_every_steps)},
    {.path = "output.vtk", .type = K::boolean,
     .meaning = "ParaView files at every snapshot (vtk/state_NNNN.vtp, vtk/states.pvd).", .get = GET(c.output.vtk)},
};

// what the section readers and check_case (case.cpp) refuse across keys
const char* const kCaseRules[] = {
    "`specimen.diameter_spread`, `.packing_fraction` and `.bond_gap` apply to `specimen.packing` `\"random\"` only.",
    "`specimen.width` and `specimen.height` are at least `specimen.particle_diameter`; the specimen must fit this "
    "machine's memory.",
    "A strength law's parameter (`strength_scatter`: uniform, `strength_cv`: gaussian, `weibull_modulus`: weibull) is "
    "given with its law only; `\"weibull\"` needs `weibull_modulus`.",
    "`defects.voids.radius_min` and `.radius_max` come together (`radius_min` <= `radius_max`), and not with `radius`.",
    "A notch has two distinct ends; all four of `x0`, `y0`, `x1`, `y1` are given.",
    "Grading `\"fuller\"`: `d_min` < `d_max`, no `fractions`. Grading `\"sieve\"`: `fractions` needed (each with "
    "`d_min` <= `d_max`, at least one above 0), no `d_min`, `d_max`, `exponent`, `classes`.",
    "`loading.span` is at most `specimen.width`; `loading.max_displacement` is below `specimen.height`.",
    "`loading.history`: each displacement in [0, `loading.max_displacement`], none equal to the one before.",
    "`loading.lateral_pressure` or `loading.lateral_ratio`: exactly one, with `loading.test` `\"biaxial\"` only, "
    "which holds its side walls (`loading.lateral_restraint` false is refused).",
    "`solver.damping` is below 1 with `solver.damping_kind` `\"local\"`.",
    "`solver.type` `\"static\"`: monotonic compression only (no other `loading.test`, no `loading.history`), and "
    "`defects.voids.mode` `\"remove\"` when there are voids.",
    "`output.snapshots` is at least 1 when images are asked for (`output.frames` or `output.video`).",
};

#undef GET
#undef IF
#undef COUNT

thread_local AcceptedKeys* g_recording = nullptr;

}  // namespace

const char* enum_name(EnumTable t, int value) {
  for (const EnumName& n : t)
    if (n.value == value && !n.alias) return n.name;
  return "?";
}

std::string enum_list(EnumTable t, bool with_or) {
  std::vector<std::string> names;
  for (const EnumName& n : t)
    if (!n.alias) names.push_back(std::string("\"") + n.name + "\"");
  std::string s;
  for (size_t k = 0; k < names.size(); ++k)
    s += (k == 0 ? "" : (with_or && k + 1 == names.size()) ? " or " : ", ") + names[k];
  return s;
}

const char* to_string(TestType t) { return enum_name(kTestTypes, t); }

const char* to_string(KeyType t) {
  switch (t) {
    case KeyType::object: return "object";
    case KeyType::number: return "number";
    case KeyType::integer: return "integer";
    case KeyType::boolean: return "boolean";
    case KeyType::text: return "string";
    case KeyType::choice: return "choice";
    case KeyType::object_list: return "list of objects";
    case KeyType::number_list: return "list of numbers";
    case KeyType::free: return "free";
  }
  return "?";
}

std::span<const CaseKey> case_keys() { return kCaseKeys; }
std::span<const char* const> case_rules() { return kCaseRules; }

std::string key_pattern(const std::string& path) {
  std::string out;
  for (size_t k = 0; k < path.size(); ++k) {
    out += path[k];
    if (path[k] == '[') {  // [12] -> []
      size_t e = k + 1;
      while (e < path.size() && std::isdigit(static_cast<unsigned char>(path[e]))) ++e;
      if (e > k + 1 && e < path.size() && path[e] == ']') k = e - 1;
    }
  }
  // materials.<beam type>.key -> materials.<type>.key
  for (const char* t : {"matrix.", "reinforcing.", "bond."}) {
    const std::string prefix = std::string("materials.") + t;
    if (out.rfind(prefix, 0) == 0) return "materials.<type>." + out.substr(prefix.size());
  }
  return out;
}

const CaseKey* find_case_key(const std::string& pattern) {
  for (const CaseKey& k : kCaseKeys)
    if (pattern == k.path) return &k;
  return nullptr;
}

AcceptedKeys::AcceptedKeys() { g_recording = this; }
AcceptedKeys::~AcceptedKeys() { g_recording = nullptr; }
void note_accepted_key(const std::string& pattern) {
  if (g_recording) g_recording->patterns.insert(pattern);
}

}  // namespace bp2d
