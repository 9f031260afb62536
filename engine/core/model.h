// SPDX-License-Identifier: MIT
// The model: what was built. Constant during a run (cf. MuJoCo's mjModel).
// Arrays are element-prefixed: p_* per particle (np), b_* per beam (nb). SI units throughout.
#pragma once

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

namespace bp2d {

enum class ParticleType : uint8_t { matrix = 0, reinforcing = 1 };
enum class BeamType : uint8_t { matrix = 0, reinforcing = 1, bond = 2 };
inline constexpr int kBeamTypes = 3;
inline constexpr int kParticleTypes = 2;

// How the strengths of one beam type scatter from beam to beam (engine/setup/strength_law.h).
enum class StrengthLaw : uint8_t { uniform = 0, gaussian = 1, weibull = 2 };
const char* to_string(StrengthLaw l);

// Why a beam is broken before the run starts (Model::b_prebroken).
enum class Prebroken : uint8_t { no = 0, voids = 1, notch = 2, bond = 3 };
inline constexpr int kPrebrokenSources = 4;

const char* to_string(ParticleType t);
const char* to_string(BeamType t);

// The cohesive-frictional damage law's own parameters of one beam type (failure.law "cohesive",
// engine/step/cohesive_law.h, docs/model_cohesive.md). Its tensile cut-off ft and compression cap
// fc are the material's tensile_strength and compressive_strength (same meaning: the strength of
// the section's extreme fibre); eta and xi are Eq. 7's and not used by it.
enum class Softening : uint8_t { hordijk = 0, linear = 1 };
const char* to_string(Softening s);
struct CohesiveMaterial {
  bool enabled = false;              // failure.law is "cohesive" (set by the case parser)
  double cohesion = 62e6;            // c: shear strength at zero normal stress [Pa]
  double friction = 0.5;             // mu: Mohr-Coulomb friction coefficient on the compressive normal stress [-]
  double fracture_energy = 100;      // G_F: mode I energy to full damage per section area [N/m = J/m^2]
  double fracture_energy_shear = 1000;  // G_II: mode II energy to full damage per section area [N/m]
  Softening softening = Softening::hordijk;  // the softening curve's shape
  double fracture_energy_compression = 0;  // G_c: the cap's softening energy per area, 0: crushed at once [N/m]
  // beta: the share of the inelastic deformation kept as permanent on unloading (0: secant) [-]
  double plastic_fraction = 0;
};

// Elastic and strength properties of one beam type (Table 1, Eq. 2 and Eq. 7).
struct Material {
  double E = 28e9;                        // Young's modulus [Pa]
  double G = 13e9;                        // shear modulus [Pa]
  double tensile_strength = 31e6;         // Eq. 7 threshold, tension fibre [Pa]
  double compressive_strength = 250e6;    // Eq. 7 threshold, compression fibre [Pa]
  // eta = 1.7, xi = 1.32: found by inverse analysis so that the Table 1 cube peaks at the paper's
  // 30 MPa (docs/model.md "Calibration")
  double eta = 1.7;                       // Eq. 7 scaling of the axial stress [-]
  double xi = 1.32;                       // Eq. 7 scaling of the bending stress [-]
  // strength law, one factor per beam scaling both strengths (engine/setup/strength_law.h)
  StrengthLaw strength_law = StrengthLaw::uniform;
  double strength_scatter = 0.0;          // uniform: relative half-width of the scatter [-]
  double strength_cv = 0.0;               // gaussian: coefficient of variation, truncated at kGaussianFloor [-]
  double weibull_modulus = 0.0;           // weibull: modulus m; the strengths above are the scale [-]
  double stiffness_cv = 0.0;              // gaussian scatter of E (and G with it, G/E kept) per beam [-]
  CohesiveMaterial cohesive;              // failure.law "cohesive" only
};

// Fixed degrees of freedom (bit mask in p_fixed).
enum FixedDof : uint8_t { kFixX = 1, kFixY = 2, kFixTheta = 4 };

struct Model {
  std::string name;
  double thickness = 0.05;     // plane thickness d of the beam section [m]

  // All positions below are in the specimen's own frame, whose origin sits at (origin_x,
  // origin_y) in the world: the double state never carries a large offset, so a specimen far
  // from the origin computes the very same numbers. Box2D sees the specimen frame too; only
  // the output files see world coordinates (add the origin).
  double origin_x = 0, origin_y = 0;   // [m]

  // particles (np)
  std::vector<double> p_x0, p_y0;      // rest centre, specimen frame [m]
  std::vector<double> p_radius;        // [m]
  std::vector<double> p_mass;          // [kg]
  std::vector<double> p_inertia;       // polar moment of inertia [kg m^2]
  std::vector<ParticleType> p_type;
  std::vector<int32_t> p_tag;          // an imported packing's tag column (engine/setup/packing_file.h); empty: none
  std::vector<uint8_t> p_fixed;        // FixedDof mask (tests, static solves, grips)
  // loading.test tension: the end rows glued to the platens (fixed; the top one moves with its
  // platen); bending: the two supports (bottom) and the loading point (top), engine/setup/lab_tests.h
  std::vector<int32_t> grip_bottom, grip_top;
  int grip_sense = 1;                  // the top grip moves up (tension, +1) or down (bending, -1)
  bool lateral_columns = false;  // biaxial: curve.csv's lateral_stress_Pa and lateral_strain
  std::vector<std::string> curve_groups;  // loading.groups: the loaded groups' names, curve.csv's group columns
  int32_t cmod_left = -1, cmod_right = -1;  // bending: the bottom particles across the mid-span (CMOD)
  double span_used = 0;                // bending: between the pin and the roller at rest [m]
  // bending on bearing plates (loading.bearing_strip_width): the pin's and the roller's particles,
  // each a plate that turns (rock_support_plates); empty: one particle each
  std::vector<std::vector<int32_t>> support_plates;

  // beams (nb); i < j, in build order. Only what differs from beam to beam is stored per beam:
  // the rest vector, the section and the Eq. 7 values are read through the accessors below,
  // which compute them with add_beam's own expressions (the same bits as storing them).
  std::vector<int32_t> b_i, b_j;
  std::vector<BeamType> b_type;
  // A beam's rest length and Eq. 2 constants, its Section. In a regular lattice the beams of a
  // material share a few of them (the hexagonal block of 1e6 particles: 112 distinct by their
  // bits), so each distinct one is kept once in `sections` and a beam holds its index: 2 B for
  // the 32 the beam stage read a beam every step. More distinct ones than the index can name (a
  // large random packing's, a stiffness scatter's): then sections holds one per beam, in beam
  // order, and b_section is empty.
  struct Section {
    double length;  // rest length l [m]
    double alpha;   // EA/l [N/m]            (Eq. 2)
    double s;       // EI/l [N m]            (Eq. 2)
    double beta;    // 14.4 EI/(G A l^2) [-] (Eq. 2)
  };
  static constexpr size_t kMaxSharedSections = 65536;  // uint16_t's indices
  std::vector<Section> sections;
  std::vector<uint16_t> b_section;     // per beam, into sections; empty: beam b's is sections[b]
  std::vector<uint8_t> b_strength;     // index into strengths: the beam's Eq. 7 record
  // strength law factor of each beam, scaling both strengths (engine/setup/strength_law.h); empty
  // while no beam is scattered (then every factor is 1)
  std::vector<double> b_strength_factor;
  std::vector<Prebroken> b_prebroken;  // broken before step 0 (voids in mode "break", notches, bond fraction)

  // The distinct Eq. 7 records of the beams, before any strength law: in practice one per
  // material (at most kMaxStrengths).
  struct Strength {
    double eta, xi;                    // Eq. 7 scaling factors [-]
    double tensile, compressive;       // strengths [Pa]
  };
  static constexpr int kMaxStrengths = 256;
  std::vector<Strength> strengths;
  // failure.law "cohesive": each record's cohesive-frictional parameters (parallel to strengths;
  // a record is told apart by both). Brittle (Eq. 7) runs: every entry's `enabled` is false.
  std::vector<CohesiveMaterial> cohesive;
  bool damage_law() const { return !cohesive.empty() && cohesive[0].enabled; }
  bool crush_law() const {  // a record with the compression cap's softening (compression_cap.h)
    for (const CohesiveMaterial& c : cohesive) if (c.enabled && c.fracture_energy_compression > 0) return true;
    return false;
  }
  // and some record with a plastic part (State::beam_plastic_*)
  bool plastic_law() const {
    for (const CohesiveMaterial& c : cohesive)
      if (c.enabled && c.plastic_fraction > 0) return true;
    return false;
  }

  // Section depth h of every beam: the paper's 0.618 l, or 0.618 (r_i + r_j) on random packings
  // (engine/setup/specimen.cpp link_triangulation), where l is not the discs' diameter. Set before the
  // first add_beam: alpha, s and beta are computed from it there.
  enum class Depth : uint8_t { chord = 0, radii = 1 };
  Depth beam_depth_rule = Depth::chord;

  // particle -> beams adjacency (CSR): beams of particle p are adj_beam[adj_start[p] .. adj_start[p+1])
  std::vector<int32_t> adj_start, adj_beam;

  // specimen frame: the lattice occupies [left, right] x [bottom, top] (particle extents) [m]
  double left = 0, right = 0, bottom = 0, top = 0;
  double nominal_width = 0;    // width used for stress (specimen.width) [m]
  double nominal_height = 0;   // platen gap at rest, used for strain [m]
  int lattice_neighbours = 6;  // coordination of an interior particle (hexagonal packing)
  // irregular lattices: per particle, the intact beams with which it can touch no particle it
  // is not bonded to (its rest beams when its ring of triangles is closed, else never: INT32_MAX);
  // empty: lattice_neighbours for every particle
  std::vector<int32_t> p_enclosing_beams;
  double nominal_diameter = 0;  // the packing's (mean) particle diameter; 0: 2 p_radius[0] [m]
  bool random_packing = false;  // built by engine/setup/packing.h (polydisperse, triangulated)
  double packing_fraction = 0;  // area of the discs over the specimen's [-]
  int rattlers_removed = 0;     // random packing: discs no beam reached, left out
  int voids_placed = 0;
  std::vector<double> void_x, void_y, void_r;  // carved voids [m]
  // aggregates (engine/setup/mesostructure.h): circles whose particles are reinforcing [m]; the grading
  // fraction each was drawn from
  std::vector<double> agg_x, agg_y, agg_r;
  std::vector<int32_t> agg_fraction;
  double aggregate_area_fraction = 0;  // their area over the specimen's width x height [-]
  // mesostructure.phase_image (engine/setup/phase_image.h), for summary.json: the image's share of each
  // phase (matrix, reinforcing, void) over the specimen's pixels, and the disc area its void phase left out
  struct PhaseImageRecord { bool given = false; double image_share[3] = {0, 0, 0}; int64_t pixels = 0; double void_area = 0; int void_sites = 0; };
  PhaseImageRecord phase_image;

  int np() const { return static_cast<int>(p_x0.size()); }
  int nb() const { return static_cast<int>(b_i.size()); }
  double min_mass() const;

  void add_particle(double x, double y, double radius, double density, ParticleType type);
  // Adds the beam i-j (either order), section from the plane thickness and beam_depth_rule, Eq. 2
  // constants and Eq. 7 values from m.
  int add_beam(int i, int j, BeamType type, const Material& m);
  // Fewer intact beams than this and particle p may touch a particle it is not bonded to.
  int enclosing_beams(int p) const { return p_enclosing_beams.empty() ? lattice_neighbours : p_enclosing_beams[p]; }
  double diameter() const { return nominal_diameter > 0 ? nominal_diameter : p_radius.empty() ? 0 : 2 * p_radius[0]; }
  // Index of record r in strengths, appended if no record has its bits.
  uint8_t strength_record(const Strength& r, const CohesiveMaterial& c = {});
  // Sets beam b's strength law factor (once): its strengths become the record's times f.
  void set_strength_factor(int b, double f);
  // One section per beam, in beam order, and no index (what too many distinct sections give).
  void unshare_sections();
  // Rebuilds the adjacency lists and lets go of the sections' lookup; call after the last add_beam.
  void finish();

  int section_of(int b) const { return b_section.empty() ? b : b_section[b]; }
  const Section& beam_section(int b) const { return sections[section_of(b)]; }
  double beam_length(int b) const { return beam_section(b).length; }
  double beam_alpha(int b) const { return beam_section(b).alpha; }
  double beam_s(int b) const { return beam_section(b).s; }
  double beam_beta(int b) const { return beam_section(b).beta; }
  // Beam b's values, computed as add_beam computed them when they were stored per beam.
  double beam_dx0(int b) const { return p_x0[b_j[b]] - p_x0[b_i[b]]; }  // rest vector x_j - x_i [m]
  double beam_dy0(int b) const { return p_y0[b_j[b]] - p_y0[b_i[b]]; }
  // section depth h [m] of a beam i-j of rest length l, by beam_depth_rule
  double section_depth(int i, int j, double l) const {
    return beam_depth_rule == Depth::radii ? 0.618 * (p_radius[i] + p_radius[j]) : 0.618 * l;
  }
  double beam_depth(int b) const { return section_depth(b_i[b], b_j[b], beam_length(b)); }
  double beam_area(int b) const { return thickness * beam_depth(b); }  // A = d h [m^2]
  double beam_modulus(int b) const {  // section modulus W = d h^2 / 6 [m^3]
    const double h = beam_depth(b);
    return thickness * h * h / 6.0;
  }
  double beam_eta(int b) const { return strengths[b_strength[b]].eta; }
  double beam_xi(int b) const { return strengths[b_strength[b]].xi; }
  // x 1.0 for an unscattered beam is exact: the record's value itself
  double beam_strength_factor(int b) const { return b_strength_factor.empty() ? 1.0 : b_strength_factor[b]; }
  double beam_tensile(int b) const { return strengths[b_strength[b]].tensile * beam_strength_factor(b); }  // [Pa]
  double beam_compressive(int b) const { return strengths[b_strength[b]].compressive * beam_strength_factor(b); }
  const CohesiveMaterial& beam_cohesive(int b) const { return cohesive[b_strength[b]]; }
  // The other end of adjacency entry k of particle p.
  int other_end(int k, int p) const {
    const int b = adj_beam[k];
    return b_i[b] == p ? b_j[b] : b_i[b];
  }

 private:
  // add_beam's: the section's bits -> its index in sections, while they are shared
  struct SectionBits {
    uint64_t v[4];
    bool operator==(const SectionBits&) const = default;
  };
  struct SectionHash {
    size_t operator()(const SectionBits& k) const;
  };
  std::unordered_map<SectionBits, uint16_t, SectionHash> section_lookup_;
  void add_section(const Section& s);
};

}  // namespace bp2d
