// SPDX-License-Identifier: MIT
// elastic_reference CASE.json DISPLACEMENT_M OUT.csv [--set key.path=value ...]
//
// The exact linear static answer of a case's intact lattice between its platens at a top-platen
// displacement: the reference the explicit dynamic solver of bp2d approaches under slow loading
// with failure off (tools/studies/study, docs/numerics.md).
//
// The specimen is bp2d's (same case parsing, overrides and build_specimen). The walls are modelled
// as bp2d's contact law is in the elastic regime (engine/step/contact.cpp, engine/step/contact_pair.h):
// every particle that touches a wall at rest (top platen: its top at m.top; bottom platen: its
// bottom at m.bottom; with loading.lateral_restraint the side walls at m.left, m.right) is tied to
// it by
//   - a normal spring kn along the wall normal n, whose rest length the top platen shortens by
//     the displacement: energy kn/2 (u.n - delta_wall)^2, delta_wall = delta on the top platen;
//   - when the wall's friction is > 0, a sticking tangential spring kt at the contact point
//     (centre - r n), whose slip is u.t - r theta (t = (-n_y, n_x), bp2d's tangent): energy
//     kt/2 (u.t - r theta)^2, which couples the tangential displacement and the rotation.
// The side walls' springs are scaled by loading.restraint_stiffness, as in bp2d. No dashpot: it
// carries no force at rest. Coulomb's cap is kept as bp2d keeps it under monotonic loading: a
// contact whose sticking spring would carry more than mu Fn slides, and then carries mu Fn against
// its slip and no tangential stiffness (an active set, iterated until no contact changes and the
// sliding forces have converged). A contact in tension (bp2d would open it) is only counted.
//
// With neither platen friction nor side walls nothing holds x: one particle's x is pinned and the
// rigid x translation is then removed so that the centre of mass stays where it was, which is
// what the dynamic run conserves (no external x force).
//
// Writes OUT.csv: particle,x0_m,y0_m,ux_m,uy_m,theta_rad (rest centres in world coordinates, as
// in model.bin) and prints one JSON object on stdout: the platen reaction [N] (compression
// positive), stress = reaction / (width x thickness), initial modulus = stress / (delta / height)
// with height = m.nominal_height, the contact counts, and the lowest natural frequency of the
// supported lattice (lumped masses), for choosing viscous damping rates.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <string>
#include <vector>

#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/core/model.h"
#include "engine/setup/specimen.h"
#include "engine/run/static_solver.h"

namespace bp2d::elastic {

// One wall contact of a particle at rest.
struct WallSpring {
  int p;             // particle
  int wall;          // 0 top, 1 bottom, 2 left, 3 right
  double nx, ny;     // wall normal, pointing to the particles
  double kn, kt;     // kt = 0: frictionless wall, no tangential spring
  double mu;         // the wall's Coulomb coefficient
  double shift;      // delta_wall: how far the wall has moved along -n [m]
  bool sliding = false;  // past mu Fn: carries sign * mu Fn along t instead of the spring
  double sign = 0;       // direction of the sliding force along t
};

struct Result {
  std::vector<double> u;           // 3 np: x, y, theta per particle
  std::vector<WallSpring> springs;
  double load_top = 0, load_bottom = 0;  // compression positive [N]
  double stress = 0, strain = 0, modulus = 0;
  int top = 0, bottom = 0, side = 0;
  int pinned = -1;                 // particle whose x was pinned, -1 if none
  int tension = 0;                 // contacts in tension, which bp2d would open
  int sliding = 0;                 // contacts past mu Fn, carried at mu Fn
  int iterations = 0;              // of the sliding active set
  double max_ft_over_mu_fn = 0;    // over the sticking contacts
  double residual = 0;             // max |K u - f| over the free DOFs, relative to max |f|
  double omega1 = 0;               // lowest natural frequency [rad/s]
  bool ok = false;
};

inline double normal_force(const WallSpring& w, const std::vector<double>& u) {
  return w.kn * (w.shift - (u[3 * w.p] * w.nx + u[3 * w.p + 1] * w.ny));
}
inline double tangential_force(const WallSpring& w, const std::vector<double>& u, double r) {
  const double tx = -w.ny, ty = w.nx;
  return -w.kt * (u[3 * w.p] * tx + u[3 * w.p + 1] * ty - r * u[3 * w.p + 2]);
}

std::vector<WallSpring> wall_springs(const Model& m, const CaseSpec& c, double delta) {
  std::vector<WallSpring> out;
  const double kn = c.contact.normal_stiffness, kt = c.contact.shear_stiffness;
  const double rs = c.loading.restraint_stiffness;
  const double mu_p = c.loading.platen_friction, mu_r = c.loading.restraint_friction;
  for (int p = 0; p < m.np(); ++p) {
    const double r = m.p_radius[p], tol = 1e-6 * r;
    const double x = m.p_x0[p], y = m.p_y0[p];
    if (std::abs(y + r - m.top) <= tol) out.push_back({p, 0, 0, -1, kn, mu_p > 0 ? kt : 0.0, mu_p, delta});
    if (std::abs(y - r - m.bottom) <= tol) out.push_back({p, 1, 0, 1, kn, mu_p > 0 ? kt : 0.0, mu_p, 0.0});
    if (c.loading.lateral_restraint) {
      if (std::abs(x - r - m.left) <= tol) out.push_back({p, 2, 1, 0, rs * kn, mu_r > 0 ? rs * kt : 0.0, mu_r, 0.0});
      if (std::abs(x + r - m.right) <= tol) out.push_back({p, 3, -1, 0, rs * kn, mu_r > 0 ? rs * kt : 0.0, mu_r, 0.0});
    }
  }
  return out;
}

// Tangential force on the particle along t: the sticking spring's, or the sliding contact's
// mu Fn (Fn from the same displacements) in its direction.
inline double contact_tangential(const WallSpring& w, const std::vector<double>& u, double r) {
  return w.sliding ? w.sign * w.mu * std::max(0.0, normal_force(w, u)) : tangential_force(w, u, r);
}

namespace detail {

struct Linear {
  Eigen::SparseMatrix<double> K;   // beams and wall springs, all DOFs
  std::vector<int> index;          // DOF -> free index, -1 pinned
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt;
  Eigen::VectorXd mass;            // lumped, free DOFs
  int pinned = -1;
  bool ok = false;
};

// Assembles and factors the supported lattice with the current sticking/sliding split.
void factor(const Model& m, const std::vector<WallSpring>& springs, const Eigen::SparseMatrix<double>& kb, Linear& L) {
  const int n = 3 * m.np();
  std::vector<Eigen::Triplet<double>> trip;
  for (int col = 0; col < kb.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(kb, col); it; ++it) trip.emplace_back(it.row(), it.col(), it.value());
  bool x_held = false;
  for (const WallSpring& w : springs) {
    const int d[3] = {3 * w.p, 3 * w.p + 1, 3 * w.p + 2};
    const double kt = w.sliding ? 0.0 : w.kt;
    const double bn[3] = {w.nx, w.ny, 0.0};                     // normal gap gradient
    const double bt[3] = {-w.ny, w.nx, -m.p_radius[w.p]};       // slip gradient: u.t - r theta
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        const double k = w.kn * bn[a] * bn[b] + kt * bt[a] * bt[b];
        if (k != 0) trip.emplace_back(d[a], d[b], k);
      }
    if (w.nx != 0 || kt * w.ny != 0) x_held = true;
  }
  L.K.resize(n, n);
  L.K.setFromTriplets(trip.begin(), trip.end());
  // nothing holds x: pin the x of the particle nearest the centre
  L.pinned = -1;
  if (!x_held) {
    const double cx = 0.5 * (m.left + m.right), cy = 0.5 * (m.bottom + m.top);
    double best = INFINITY;
    for (int p = 0; p < m.np(); ++p) {
      const double d = std::hypot(m.p_x0[p] - cx, m.p_y0[p] - cy);
      if (d < best) best = d, L.pinned = p;
    }
  }
  L.index.assign(n, -1);
  int nf = 0;
  for (int d = 0; d < n; ++d)
    if (d != 3 * L.pinned) L.index[d] = nf++;
  std::vector<Eigen::Triplet<double>> tf;
  for (int col = 0; col < L.K.outerSize(); ++col)
    for (Eigen::SparseMatrix<double>::InnerIterator it(L.K, col); it; ++it)
      if (L.index[it.row()] >= 0 && L.index[it.col()] >= 0)
        tf.emplace_back(L.index[it.row()], L.index[it.col()], it.value());
  Eigen::SparseMatrix<double> Kf(nf, nf);
  Kf.setFromTriplets(tf.begin(), tf.end());
  L.ldlt.compute(Kf);
  L.ok = L.ldlt.info() == Eigen::Success;
  L.mass.resize(nf);
  for (int d = 0; d < n; ++d)
    if (L.index[d] >= 0) L.mass[L.index[d]] = d % 3 == 2 ? m.p_inertia[d / 3] : m.p_mass[d / 3];
}

// The load: the top platen's kn delta, and the sliding contacts' forces at the displacements u.
Eigen::VectorXd load(const Model& m, const std::vector<WallSpring>& springs, const std::vector<double>& u) {
  Eigen::VectorXd f = Eigen::VectorXd::Zero(3 * m.np());
  for (const WallSpring& w : springs) {
    f[3 * w.p] += w.kn * w.shift * w.nx;
    f[3 * w.p + 1] += w.kn * w.shift * w.ny;
    if (!w.sliding) continue;
    const double r = m.p_radius[w.p], ft = contact_tangential(w, u, r);
    f[3 * w.p] += ft * -w.ny;
    f[3 * w.p + 1] += ft * w.nx;
    f[3 * w.p + 2] += -r * ft;
  }
  return f;
}

}  // namespace detail

Result solve(const Model& m, const CaseSpec& c, double delta) {
  Result res;
  const int n = 3 * m.np();
  res.springs = wall_springs(m, c, delta);
  for (const WallSpring& w : res.springs) {
    res.top += w.wall == 0;
    res.bottom += w.wall == 1;
    res.side += w.wall >= 2;
  }
  const Eigen::SparseMatrix<double> kb = assemble_stiffness(m);
  detail::Linear L;
  std::vector<double> u(n, 0.0);
  Eigen::VectorXd f;
  bool refactor = true;
  for (res.iterations = 1; res.iterations <= 200; ++res.iterations) {
    if (refactor) detail::factor(m, res.springs, kb, L);
    if (!L.ok) return res;
    f = detail::load(m, res.springs, u);
    Eigen::VectorXd ff(L.ldlt.rows());
    for (int d = 0; d < n; ++d)
      if (L.index[d] >= 0) ff[L.index[d]] = f[d];
    const Eigen::VectorXd uf = L.ldlt.solve(ff);
    if (!uf.allFinite()) return res;
    std::vector<double> next(n, 0.0);
    for (int d = 0; d < n; ++d)
      if (L.index[d] >= 0) next[d] = uf[L.index[d]];
    double change = 0, size = 1e-300;
    for (int d = 0; d < n; ++d) change = std::max(change, std::abs(next[d] - u[d])), size = std::max(size, std::abs(next[d]));
    u = next;
    // the active set: a sticking contact past mu Fn slides; a sliding one whose slip turned
    // against its force sticks again
    refactor = false;
    for (WallSpring& w : res.springs) {
      if (w.kt <= 0) continue;
      const double r = m.p_radius[w.p], fn = std::max(0.0, normal_force(w, u));
      if (!w.sliding) {
        const double ft = tangential_force(w, u, r);
        if (std::abs(ft) > w.mu * fn * (1 + 1e-12)) w.sliding = true, w.sign = ft > 0 ? 1.0 : -1.0, refactor = true;
      } else {
        const double slip = u[3 * w.p] * -w.ny + u[3 * w.p + 1] * w.nx - r * u[3 * w.p + 2];
        if (slip * w.sign > 0) w.sliding = false, refactor = true;  // friction opposes the slip
      }
    }
    if (!refactor && change <= 1e-13 * size) break;
  }
  res.pinned = L.pinned;
  // residual of the free equations at the final set
  f = detail::load(m, res.springs, u);
  Eigen::VectorXd ue = Eigen::Map<const Eigen::VectorXd>(u.data(), n);
  const Eigen::VectorXd rk = L.K * ue - f;
  double worst = 0;
  for (int d = 0; d < n; ++d)
    if (L.index[d] >= 0) worst = std::max(worst, std::abs(rk[d]));
  res.residual = worst / std::max(1e-300, f.cwiseAbs().maxCoeff());
  if (res.pinned >= 0) {  // centre of mass back where it was
    double mx = 0, mt = 0;
    for (int p = 0; p < m.np(); ++p) mx += m.p_mass[p] * u[3 * p], mt += m.p_mass[p];
    for (int p = 0; p < m.np(); ++p) u[3 * p] -= mx / mt;
  }
  res.u = u;

  for (const WallSpring& w : res.springs) {
    const double fn = normal_force(w, res.u);
    if (w.wall == 0) res.load_top += fn;        // the top platen's reaction, as bp2d's s.load
    if (w.wall == 1) res.load_bottom += fn;
    if (fn < 0) ++res.tension;
    if (w.sliding) ++res.sliding;
    if (w.kt > 0 && !w.sliding) {
      const double ft = tangential_force(w, res.u, m.p_radius[w.p]);
      res.max_ft_over_mu_fn = std::max(res.max_ft_over_mu_fn, std::abs(ft) / std::max(1e-300, w.mu * std::max(fn, 0.0)));
    }
  }
  res.stress = res.load_top / (m.nominal_width * m.thickness);
  res.strain = delta / m.nominal_height;
  res.modulus = res.strain != 0 ? res.stress / res.strain : 0.0;

  // lowest eigenvalue of K x = w^2 M x (lumped M) by inverse iteration on the factor above
  const int nf = static_cast<int>(L.mass.size());
  Eigen::VectorXd x = Eigen::VectorXd::Ones(nf);
  for (int d = 0; d < nf; ++d) x[d] += 0.001 * std::sin(1.0 + d);  // not orthogonal to the lowest mode
  double lambda = 0;
  for (int it = 0; it < 300; ++it) {
    const Eigen::VectorXd y = L.ldlt.solve(L.mass.cwiseProduct(x));
    const double num = y.dot(L.mass.cwiseProduct(x));  // y' K y
    const double den = y.dot(L.mass.cwiseProduct(y));  // y' M y
    const double next = num / den;                      // Rayleigh quotient of y
    x = y / std::sqrt(den);
    const bool done = it > 10 && std::abs(next - lambda) <= 1e-12 * next;
    lambda = next;
    if (done) break;
  }
  res.omega1 = std::sqrt(lambda);
  res.ok = res.residual <= 1e-9 && res.iterations <= 200;
  return res;
}

}  // namespace bp2d::elastic

#ifndef BP2D_ELASTIC_REFERENCE_NO_MAIN
int main(int argc, char** argv) {
  using namespace bp2d;
  if (argc < 4) {
    std::fprintf(stderr, "usage: elastic_reference CASE.json DISPLACEMENT_M OUT.csv [--set key.path=value ...]\n");
    return 2;
  }
  try {
    nlohmann::json j = read_json_file(argv[1]);
    for (int k = 4; k < argc; ++k) {
      const std::string a = argv[k];
      if (a == "--set" && k + 1 < argc) {
        apply_override(j, argv[++k]);
      } else if (a.rfind("--set=", 0) == 0) {
        apply_override(j, a.substr(6));
      } else {
        std::fprintf(stderr, "elastic_reference: unknown argument %s\n", a.c_str());
        return 2;
      }
    }
    const CaseSpec c = parse_case(j);
    const Model m = build_specimen(c);
    const double delta = std::stod(argv[2]);
    const elastic::Result r = elastic::solve(m, c, delta);
    if (r.u.empty()) {
      std::fprintf(stderr, "elastic_reference: the supported lattice is singular (a mechanism)\n");
      return 1;
    }
    std::ofstream out(argv[3]);
    if (!out) {
      std::fprintf(stderr, "elastic_reference: cannot write %s\n", argv[3]);
      return 2;
    }
    out << "particle,x0_m,y0_m,ux_m,uy_m,theta_rad\n" << std::setprecision(17);
    for (int p = 0; p < m.np(); ++p)
      out << p << ',' << m.origin_x + m.p_x0[p] << ',' << m.origin_y + m.p_y0[p] << ',' << r.u[3 * p] << ','
          << r.u[3 * p + 1] << ',' << r.u[3 * p + 2] << '\n';
    std::vector<int> sliding;
    for (const elastic::WallSpring& w : r.springs)
      if (w.sliding) sliding.push_back(w.p);
    nlohmann::json o = {
        {"case", c.name}, {"particles", m.np()}, {"beams", m.nb()},
        {"displacement_m", delta}, {"height_m", m.nominal_height}, {"strain", r.strain},
        {"reaction_N", r.load_top}, {"bottom_reaction_N", r.load_bottom},
        {"stress_Pa", r.stress}, {"modulus_Pa", r.modulus},
        {"top_contacts", r.top}, {"bottom_contacts", r.bottom}, {"side_contacts", r.side},
        {"tangential_springs", c.loading.platen_friction > 0}, {"pinned_x_particle", r.pinned},
        {"contacts_in_tension", r.tension}, {"contacts_sliding", r.sliding}, {"sliding_particles", sliding},
        {"active_set_iterations", r.iterations},
        {"max_ft_over_mu_fn", r.max_ft_over_mu_fn},
        {"relative_residual", r.residual}, {"fundamental_rad_s", r.omega1}, {"ok", r.ok},
    };
    std::printf("%s\n", o.dump(2).c_str());
    return r.ok ? 0 : 1;
  } catch (const CaseError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "elastic_reference: %s\n", e.what());
    return 2;
  }
}
#endif
