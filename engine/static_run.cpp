// SPDX-License-Identifier: MIT
#include "engine/static_run.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/SparseCholesky>
#include <nlohmann/json.hpp>

#include "engine/beam_kernel.h"
#include "engine/beams.h"
#include "engine/failure.h"
#include "engine/fractal.h"
#include "engine/outputs.h"
#include "engine/run_control.h"
#include "engine/run_folder.h"
#include "engine/specimen.h"
#include "engine/static_solver.h"

namespace bp2d {
namespace {

// Platen ties: particles whose top (bottom) touches the top (bottom) platen at rest.
struct Ties {
  std::vector<int> top, bottom;
};

Ties platen_ties(const Model& m) {
  Ties t;
  const double tol = 1e-9 * (m.top - m.bottom);
  for (int p = 0; p < m.np(); ++p) {
    if (std::abs(m.p_y0[p] + m.p_radius[p] - m.top) < tol) t.top.push_back(p);
    if (std::abs(m.p_y0[p] - m.p_radius[p] - m.bottom) < tol) t.bottom.push_back(p);
  }
  return t;
}

// K of the intact beams plus the platen springs; f for a unit downward platen displacement.
void assemble(const Model& m, const State& s, const Ties& ties, double kn, double kt, bool friction,
              Eigen::SparseMatrix<double>& K, Eigen::VectorXd& f) {
  K = assemble_stiffness(m, &s.beam_status);
  std::vector<Eigen::Triplet<double>> extra;
  f = Eigen::VectorXd::Zero(3 * m.np());
  auto tie = [&](int p, double side, double platen_dy) {
    // normal spring on y; the platen end moves by platen_dy
    extra.emplace_back(3 * p + 1, 3 * p + 1, kn);
    f[3 * p + 1] += kn * platen_dy;
    if (!friction) return;
    // tangential spring at the contact point (x_p + side r theta... slip = ux - side r theta)
    const double r = m.p_radius[p];
    const double a = -side * r;  // d(slip)/d(theta)
    extra.emplace_back(3 * p, 3 * p, kt);
    extra.emplace_back(3 * p, 3 * p + 2, kt * a);
    extra.emplace_back(3 * p + 2, 3 * p, kt * a);
    extra.emplace_back(3 * p + 2, 3 * p + 2, kt * a * a);
  };
  for (int p : ties.top) tie(p, +1, -1.0);
  for (int p : ties.bottom) tie(p, -1, 0.0);
  Eigen::SparseMatrix<double> E(3 * m.np(), 3 * m.np());
  E.setFromTriplets(extra.begin(), extra.end());
  K += E;
  if (!friction && !ties.bottom.empty()) K.coeffRef(3 * ties.bottom[0], 3 * ties.bottom[0]) += kn;  // pin x
}

}  // namespace

RunResult run_static(const CaseSpec& c, const RunOptions& o) {
  const StopWatch watch(c.solver.max_wall_s);
  const std::string dir = output_dir(c, o);
  check_run_folder(dir, o.overwrite, output_flag(o));
  const Model m = build_specimen(c);
  State s;
  s.reset(m);
  const Ties ties = platen_ties(m);
  const RunFolder folder(dir, o.overwrite, output_flag(o));
  const nlohmann::json who = provenance(o.command_line);
  const double area = m.nominal_width * m.thickness;
  const double kn = c.contact.normal_stiffness, kt = c.contact.shear_stiffness;
  const bool friction = c.loading.platen_friction > 0;
  if (!o.quiet)
    std::fprintf(stderr, "bp2d %s: static lattice solver, %d particles, %d beams, %zu + %zu platen ties\n",
                 c.name.c_str(), m.np(), m.nb(), ties.top.size(), ties.bottom.size());

  RunResult r;
  r.particles = m.np();
  r.beams = m.nb();
  std::string status = "completed";
  int64_t event = 0;
  auto summary = [&](const std::string& now) {
    write_summary(dir + "/summary.json",
                      {{"case", c.name}, {"solver", "static"}, {"particles", m.np()}, {"beams", m.nb()},
                       {"steps", event}, {"dt_s", 0}, {"wall_s", watch.elapsed()}, {"peak_load_N", r.peak_load_N},
                       {"peak_stress_Pa", r.peak_load_N / area}, {"displacement_at_peak_m", r.displacement_at_peak_m},
                       {"broken_beams", s.broken_beams}, {"young_modulus_Pa", r.young_modulus_Pa},
                       {"stop_reason", r.stop_reason}, {"status", now}, {"provenance", who}});
  };
  const StopSignals signals;
  try {
    OutputWriter out(dir, m);
    out.write_json("case.json", to_json(c));
    summary("running");
    std::vector<Segment> segments;
    int next_snap = 0;
    const int nsnap = c.output.snapshots;
    Eigen::VectorXd u;
    auto set_state = [&](double delta) {
      for (int p = 0; p < m.np(); ++p) {
        s.ux[p] = delta * u[3 * p];
        s.uy[p] = delta * u[3 * p + 1];
        s.theta[p] = delta * u[3 * p + 2];
      }
      s.platen_displacement = delta;
    };
    out.curve({0, 0, 0, 0, 0, 0, 0});
    double last_delta = 0;
    for (; event < c.solver.max_steps; ++event) {
      if (std::string why = watch.stop_reason(); !why.empty()) { status = "interrupted"; r.stop_reason = why; break; }
      Eigen::SparseMatrix<double> K;
      Eigen::VectorXd f;
      assemble(m, s, ties, kn, kt, friction, K, f);
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);
      if (ldlt.info() != Eigen::Success) { r.stop_reason = "a mechanism: the remaining lattice carries no load"; break; }
      u = ldlt.solve(f);
      if (ldlt.info() != Eigen::Success || !u.allFinite() || (K * u - f).norm() > 1e-6 * f.norm()) {
        r.stop_reason = "a mechanism: the remaining lattice carries no load";
        break;
      }
      double load1 = 0;  // reaction of the top platen per unit displacement
      for (int p : ties.top) load1 += kn * (u[3 * p + 1] + 1.0);
      if (event == 0) r.young_modulus_Pa = load1 / area * m.nominal_height;  // the intact lattice's slope
      // the displacement at which each intact beam reaches Eq. 7
      double best = std::numeric_limits<double>::infinity();
      int b_best = -1;
      FailureCheck c_best{};
      for (int b = 0; b < m.nb(); ++b) {
        if (s.beam_status[b] != BeamStatus::intact) continue;
        const int i = m.b_i[b], j = m.b_j[b];
        const BeamForces bf = beam_forces(beam_constants(m, b), 1e-9 * (u[3 * j] - u[3 * i]),
                                          1e-9 * (u[3 * j + 1] - u[3 * i + 1]), 1e-9 * u[3 * i + 2], 1e-9 * u[3 * j + 2]);
        const FailureCheck fc = failure_check(c.failure.criterion, bf.N, bf.M_i, bf.M_j, m.b_area[b], m.b_modulus[b],
                                              m.b_eta[b], m.b_xi[b], m.b_tensile[b], m.b_compressive[b]);
        if (fc.ratio <= 0) continue;
        const double at = 1e-9 / fc.ratio;  // Eq. 7 is linear in the displacement
        if (at < best) best = at, b_best = b, c_best = fc;
      }
      // the load on the current (weakened) lattice where the last event happened, then up to this one
      const double from = std::max(last_delta, 0.0);
      if (event > 0) out.curve({event, 0, from, load1 * from, load1 * from / area, s.broken_beams, 0});
      if (b_best < 0 || !c.failure.enabled || best > c.loading.max_displacement) {
        const double end = c.loading.max_displacement;
        out.curve({event + 1, 0, end, load1 * end, load1 * end / area, s.broken_beams, 0});
        s.load = load1 * end;
        if (s.load > r.peak_load_N) r.peak_load_N = s.load, r.displacement_at_peak_m = end;
        set_state(end);
        r.stop_reason = "loading.max_displacement reached";
        break;
      }
      const double delta = std::max(best, from);  // a weaker lattice may fail at once: no going back
      s.load = load1 * delta;
      out.curve({event + 1, 0, delta, s.load, s.load / area, s.broken_beams, 0});
      if (s.load > r.peak_load_N) r.peak_load_N = s.load, r.displacement_at_peak_m = delta;
      set_state(delta);
      while (nsnap > 0 && next_snap <= nsnap && delta >= c.loading.max_displacement * next_snap / nsnap) {
        out.fractal(delta, s.load, std::to_string(out.snapshots_written()), crack_dimension(m, segments));
        out.snapshot(m, s);
        ++next_snap;
        summary("running");  // a killed run's summary says how far it got
      }
      s.step = event + 1;
      const BreakEvent e{b_best, c_best.sigma * (delta / best), c_best.mode};
      process_broken(m, s, {e});
      out.cracks(m, s, {e});
      segments.push_back(crack_segment(m, s, b_best));
      last_delta = delta;
    }
    if (event >= c.solver.max_steps && status == "completed") r.stop_reason = "solver.max_steps reached";
    if (nsnap > 0) {
      out.fractal(s.platen_displacement, s.load, std::to_string(out.snapshots_written()),
                  crack_dimension(m, segments));
      out.snapshot(m, s);
    }
    summary(status);
  } catch (const OutputError& e) {
    status = std::string("failed: ") + e.what();
    r.stop_reason = status;
    std::fprintf(stderr, "bp2d %s: %s; the run stopped at beam removal %lld\n", c.name.c_str(), status.c_str(),
                 static_cast<long long>(event));
    try {
      summary(status);
    } catch (const OutputError&) {
    }
  }
  r.peak_stress_Pa = r.peak_load_N / area;
  r.steps = event;
  r.broken_beams = s.broken_beams;
  r.status = status;
  r.wall_s = watch.elapsed();
  if (!o.quiet)
    std::fprintf(stderr, "bp2d %s: %s after %lld beam removals (%s), %.2f s; peak %.2f kN = %.2f MPa at %.4f mm\n",
                 c.name.c_str(), status.c_str(), static_cast<long long>(event), r.stop_reason.c_str(), r.wall_s,
                 r.peak_load_N * 1e-3, r.peak_stress_Pa * 1e-6, r.displacement_at_peak_m * 1e3);
  return r;
}

}  // namespace bp2d
