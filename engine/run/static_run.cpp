// SPDX-License-Identifier: MIT
#include "engine/run/static_run.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

#include <Eigen/SparseCholesky>
#include <nlohmann/json.hpp>

#include "engine/step/beam_kernel.h"
#include "engine/step/beams.h"
#include "engine/io/events.h"
#include "engine/step/failure.h"
#include "engine/io/fractal.h"
#include "engine/io/outputs.h"
#include "engine/run/run_loop.h"
#include "engine/setup/specimen.h"
#include "engine/run/static_solver.h"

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

// the mean rest height and vertical displacement of the particles within half a diameter of y
struct GaugeLine {
  double y0 = 0, uy = 0;
  int n = 0;
};
GaugeLine gauge_line(const Model& m, const Eigen::VectorXd& u, double y) {
  GaugeLine g;
  const double half = 0.5 * m.diameter();
  for (int p = 0; p < m.np(); ++p)
    if (std::abs(m.p_y0[p] - y) <= half) g.y0 += m.p_y0[p], g.uy += u[3 * p + 1], ++g.n;
  if (g.n > 0) g.y0 /= g.n, g.uy /= g.n;
  return g;
}

}  // namespace

CompressionModuli compression_moduli(const Model& m, const CaseSpec& c, double inset) {
  CompressionModuli r;
  State s;
  s.reset(m);
  const Ties ties = platen_ties(m);
  Eigen::SparseMatrix<double> K;
  Eigen::VectorXd f;
  assemble(m, s, ties, c.contact.normal_stiffness, c.contact.shear_stiffness, c.loading.platen_friction > 0, K, f);
  Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);
  if (ldlt.info() != Eigen::Success) return r;
  const Eigen::VectorXd u = ldlt.solve(f);
  if (ldlt.info() != Eigen::Success || !u.allFinite()) return r;
  double load1 = 0;  // the top platen's reaction per unit displacement [N/m]
  for (int p : ties.top) load1 += c.contact.normal_stiffness * (u[3 * p + 1] + 1.0);
  const double stress1 = load1 / (m.nominal_width * m.thickness);  // per unit displacement [Pa/m]
  r.apparent_Pa = stress1 * m.nominal_height;
  const double H = m.top - m.bottom;
  const GaugeLine low = gauge_line(m, u, m.bottom + inset * H), high = gauge_line(m, u, m.top - inset * H);
  r.gauge_length_m = high.y0 - low.y0;
  const double strain1 = (low.uy - high.uy) / r.gauge_length_m;  // shortening, per unit displacement
  if (low.n > 0 && high.n > 0 && r.gauge_length_m > 0 && strain1 > 0) r.interior_Pa = stress1 / strain1;
  return r;
}

void modulus_summary(const Model& m, const CaseSpec& c, double young_modulus_Pa, std::optional<CompressionModuli>& cache,
                     nlohmann::json& j) {
  j["apparent_modulus_Pa"] = young_modulus_Pa;
  if (c.loading.test != TestType::compression) {
    j["interior_modulus_Pa"] = nullptr;
    return;
  }
  // a sparse factorisation of the whole lattice: 10.8 s and 0.7 GB at 1e5 particles (a 60 mm cube
  // of 0.2 mm discs) where the run's own set-up takes 2 s, minutes and gigabytes at 1e6: solved
  // only for specimens small enough that it costs about a second
  if (m.np() > kInteriorModulusMaxParticles) {
    j["interior_modulus_Pa"] = nullptr;
    return;
  }
  if (!cache) cache = compression_moduli(m, c);
  j["interior_modulus_Pa"] = cache->interior_Pa > 0 ? nlohmann::json(cache->interior_Pa) : nlohmann::json(nullptr);
  j["interior_gauge_length_m"] = cache->gauge_length_m;
}

namespace {

class StaticSolver final : public RunSolver {
 public:
  StaticSolver(const CaseSpec& c, const RunOptions& o) : c_(c), o_(o), m_(build_specimen(c)) {
    s_.reset(m_);
    ties_ = platen_ties(m_);
  }

  const Model& model() const override { return m_; }
  State& state() override { return s_; }
  uint32_t kind() const override { return 1; }
  int64_t counter() const override { return event_; }
  int stop_check_every() const override { return 1; }
  double output_bytes() const override { return (c_.output.snapshots + 2) * (64 + 48.0 * m_.np() + m_.nb()) + 300.0 * m_.nb(); }

  void report_start() const override {
    if (!o_.quiet)
      std::fprintf(stderr, "bp2d %s: static lattice solver, %d particles, %d beams, %zu + %zu platen ties\n",
                   c_.name.c_str(), m_.np(), m_.nb(), ties_.top.size(), ties_.bottom.size());
  }

  void start(RunRecord& rec) override { rec.write_row({0, 0, 0, 0, 0, 0, 0}); }

  std::string advance(RunRecord& rec) override {
    const double area = rec.area;
    const double kn = c_.contact.normal_stiffness, kt = c_.contact.shear_stiffness;
    const bool friction = c_.loading.platen_friction > 0;
    RunResult& r = rec.r;
    const auto t0 = std::chrono::steady_clock::now();
    Eigen::SparseMatrix<double> K;
    Eigen::VectorXd f;
    assemble(m_, s_, ties_, kn, kt, friction, K, f);
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(K);
    if (ldlt.info() != Eigen::Success) return "a mechanism: the remaining lattice carries no load";
    const Eigen::VectorXd u = ldlt.solve(f);
    solve_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    if (ldlt.info() != Eigen::Success || !u.allFinite() || (K * u - f).norm() > 1e-6 * f.norm())
      return "a mechanism: the remaining lattice carries no load";
    auto set_state = [&](double delta) {
      for (int p = 0; p < m_.np(); ++p) {
        s_.ux[p] = delta * u[3 * p];
        s_.uy[p] = delta * u[3 * p + 1];
        s_.theta[p] = delta * u[3 * p + 2];
      }
      s_.platen_displacement = delta;
    };
    double load1 = 0;  // reaction of the top platen per unit displacement
    for (int p : ties_.top) load1 += kn * (u[3 * p + 1] + 1.0);
    if (event_ == 0) r.young_modulus_Pa = load1 / area * m_.nominal_height;  // the intact lattice's slope
    // the displacement at which each intact beam reaches Eq. 7: its stresses at a probe of
    // kProbe [m] (small enough that the co-rotational kernel is linear to round-off), scaled
    constexpr double kProbe = 1e-9;
    double best = std::numeric_limits<double>::infinity();
    int b_best = -1;
    FailureCheck c_best{};
    for (int b = 0; b < m_.nb(); ++b) {
      if (s_.beam_status[b] != BeamStatus::intact) continue;
      const int i = m_.b_i[b], j = m_.b_j[b];
      const BeamForces bf = beam_forces(beam_constants(m_, b), kProbe * (u[3 * j] - u[3 * i]),
                                        kProbe * (u[3 * j + 1] - u[3 * i + 1]), kProbe * u[3 * i + 2], kProbe * u[3 * j + 2]);
      const FailureCheck fc = failure_check(c_.failure.criterion, bf.N, bf.M_i, bf.M_j, m_.beam_area(b), m_.beam_modulus(b),
                                            m_.beam_eta(b), m_.beam_xi(b), m_.beam_tensile(b), m_.beam_compressive(b));
      if (fc.ratio <= 0) continue;
      const double at = kProbe / fc.ratio;  // Eq. 7 is linear in the displacement
      if (at < best) best = at, b_best = b, c_best = fc;
    }
    auto note_peak = [&](double delta) {
      if (s_.load <= r.peak_load_N) return;
      r.peak_load_N = s_.load, r.peak_stress_Pa = s_.load / area, r.displacement_at_peak_m = delta;
      peak_cracks_to_ = event_;  // the cracks before this removal's
    };
    // the load on the current (weakened) lattice where the last event happened, then up to this one
    const double from = std::max(last_delta_, 0.0);
    if (event_ > 0) rec.write_row({event_, 0, from, load1 * from, load1 * from / area, s_.broken_beams, 0});
    if (b_best < 0 || !c_.failure.enabled || best > c_.loading.max_displacement) {
      const double end = c_.loading.max_displacement;
      rec.write_row({event_ + 1, 0, end, load1 * end, load1 * end / area, s_.broken_beams, 0});
      s_.load = load1 * end;
      note_peak(end);
      set_state(end);
      return "loading.max_displacement reached";
    }
    const double delta = std::max(best, from);  // a weaker lattice may fail at once: no going back
    s_.load = load1 * delta;
    rec.write_row({event_ + 1, 0, delta, s_.load, s_.load / area, s_.broken_beams, 0});
    note_peak(delta);
    set_state(delta);
    while (rec.snapshot_due(delta, 0)) rec.snapshot(s_, INT64_MAX), ++rec.next_snap;
    s_.step = event_ + 1;
    // the Eq. 7 stress at delta: the probe's, scaled by delta over the probe (at delta = best it is
    // the beam's strength; past it, in an avalanche, more)
    const BreakEvent e{b_best, c_best.sigma * (delta / kProbe), c_best.mode};
    // acoustic emission: an avalanche (the removals at one platen displacement, the weakened
    // lattice failing with no more load) is the static solver's time window; a removal that needed
    // more load starts another, so the open events close. In it, breaks join as in a dynamic run,
    // the removal counter standing in for the step.
    if (delta > from) for (const AeEvent& ev : events_.close_all()) rec.out->event(ev);
    {
      const int i = m_.b_i[b_best], j = m_.b_j[b_best];
      const double dux = s_.ux[j] - s_.ux[i], duy = s_.uy[j] - s_.uy[i];
      const MomentTensor mt = beam_break_moment(m_, b_best, dux, duy, s_.theta[i], s_.theta[j]);
      const Break br{s_.step, m_.origin_x + 0.5 * (m_.p_x0[i] + s_.ux[i] + m_.p_x0[j] + s_.ux[j]),
                     m_.origin_y + 0.5 * (m_.p_y0[i] + s_.uy[i] + m_.p_y0[j] + s_.uy[j]),
                     beam_energy(beam_constants(m_, b_best), dux, duy, s_.theta[i], s_.theta[j]),
                     c_best.mode == BeamStatus::broken_tension, mt.xx, mt.xy, mt.yy};
      events_.add({br}, 0.0);
      for (const AeEvent& ev : events_.close_before(s_.step)) rec.out->event(ev);
    }
    process_broken(m_, s_, {e});
    rec.record_breaks(s_, {e});
    last_delta_ = delta;
    if (++event_ >= c_.solver.max_steps) return "solver.max_steps reached";
    return {};
  }

  void finish(RunRecord& rec) override {
    for (const AeEvent& ev : events_.close_all()) rec.out->event(ev);
    if (c_.output.snapshots > 0) rec.snapshot(s_, INT64_MAX);
    rec.fractal_final = rec.fractal_of(INT64_MAX);
    rec.fractal_at_peak = rec.fractal_of(peak_cracks_to_);
  }

  void summary(const RunRecord& rec, nlohmann::json& j) const override {
    j.update({{"dt_s", 0}, {"stage_wall_s", {{"solve", solve_s_}, {"output", rec.output_s}}}});
    modulus_summary(m_, c_, rec.r.young_modulus_Pa, moduli_, j);
    ae_summary(events_, j);
  }

  void report_end(const RunRecord& rec, double wall_s) const override {
    if (o_.quiet) return;
    const RunResult& r = rec.r;
    std::fprintf(stderr, "bp2d %s: %s after %lld beam removals (%s), %.2f s; largest load %.2f kN = %.2f MPa at %.4f mm\n",
                 c_.name.c_str(), rec.status.c_str(), static_cast<long long>(event_), r.stop_reason.c_str(), wall_s,
                 r.peak_load_N * 1e-3, r.peak_stress_Pa * 1e-6, r.displacement_at_peak_m * 1e3);
  }

  void save(ByteWriter& w) const override {
    save_state(w, s_);
    w.put(event_);
    w.put(last_delta_);
    w.put(solve_s_);
    w.put(peak_cracks_to_);
    events_.save(w);
  }
  void restore(ByteReader& r) override {
    load_state(r, m_, s_);
    event_ = r.get<int64_t>();
    last_delta_ = r.get<double>();
    solve_s_ = r.get<double>();
    peak_cracks_to_ = r.get<int64_t>();
    events_.restore(r);
  }

 private:
  const CaseSpec& c_;
  RunOptions o_;
  Model m_;
  State s_;
  Ties ties_;
  int64_t event_ = 0;       // beams removed so far
  double last_delta_ = 0;   // platen displacement of the last removal [m]
  double solve_s_ = 0;      // wall time of assembly and factorisation [s]
  int64_t peak_cracks_to_ = 0;  // the crack pattern at the peak: the cracks of steps up to this
  EventClusterer events_{m_.diameter()};  // acoustic emission (events.csv)
  mutable std::optional<CompressionModuli> moduli_;  // summary.json's interior modulus, solved once
};

}  // namespace

std::unique_ptr<RunSolver> make_static_solver(const CaseSpec& c, const RunOptions& o) {
  return std::make_unique<StaticSolver>(c, o);
}

}  // namespace bp2d
