// SPDX-License-Identifier: MIT
#include "engine/run.h"

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/fractal.h"
#include "engine/health.h"
#include "engine/mesostructure.h"
#include "engine/outputs.h"
#include "engine/run_control.h"
#include "engine/run_folder.h"
#include "engine/simulation.h"
#include "engine/specimen.h"
#include "engine/static_run.h"

namespace bp2d {
namespace {

using Clock = std::chrono::steady_clock;

// Initial slope of stress against strain: least squares over the pre-peak samples between 10%
// and 50% of the peak stress (secant at the last such sample if fewer than three).
double initial_modulus(const std::vector<CurveRow>& rows, double height, int64_t peak_step, double peak_stress) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int n = 0;
  double last_e = 0, last_s = 0;
  for (const CurveRow& r : rows) {
    if (r.step > peak_step) break;
    if (r.stress_Pa < 0.1 * peak_stress || r.stress_Pa > 0.5 * peak_stress) continue;
    const double e = r.displacement_m / height;
    sx += e, sy += r.stress_Pa, sxx += e * e, sxy += e * r.stress_Pa, ++n;
    last_e = e, last_s = r.stress_Pa;
  }
  if (n >= 3) {
    const double den = n * sxx - sx * sx;
    if (den > 0) return (n * sxy - sx * sy) / den;
  }
  return last_e > 0 ? last_s / last_e : 0.0;
}

// The failure peak: the largest load before the load first falls 10 % below its running maximum
// with beams broken. A broken specimen can jam and climb past it later (README "Known limit"),
// so the largest load of the run is not always the strength. Index into rows, or -1.
int failure_peak(const std::vector<CurveRow>& rows) {
  int best = -1;
  for (size_t k = 0; k < rows.size(); ++k) {
    if (best < 0 || rows[k].load_N > rows[best].load_N) best = static_cast<int>(k);
    if (best >= 0 && rows[k].broken_beams > 0 && rows[k].load_N < 0.9 * rows[best].load_N) return best;
  }
  return -1;
}

}  // namespace

std::string output_dir(const CaseSpec& c, const RunOptions& o) { return o.out_dir.empty() ? "out/" + c.name : o.out_dir; }
std::string output_flag(const RunOptions& o) { return o.out_dir.empty() ? "the default folder (name)" : "--out"; }

RunResult run_case(const CaseSpec& c, const RunOptions& o) {
  if (c.solver.type == SolverType::static_lattice) return run_static(c, o);
  const StopWatch watch(c.solver.max_wall_s);
  const std::string dir = output_dir(c, o);
  check_run_folder(dir, o.overwrite, output_flag(o));  // before the build: a bad folder fails fast
  // everything that can refuse the case happens before the output folder is touched
  SimulationOptions so;
  so.force_dt = o.force;
  so.lazy_bodies = o.lazy_bodies;
  Simulation sim(build_specimen(c), c, so);
  const Model& m = sim.model();
  State& s = sim.state();
  const double dt = sim.dt();
  check_platen_travel(c, dt);
  const int64_t steps_expected = expected_steps(c, dt);
  {
    // what the run will write: snapshots, curve rows, a crack row per beam, model.bin
    const double snapshot = 64 + 48.0 * m.np() + m.nb(), rows = static_cast<double>(steps_expected) / c.output.curve_every;
    const double bytes = (c.output.snapshots + 2) * snapshot + (rows + 2) * 130 + 140.0 * m.nb() + 25.0 * m.np() + 9.0 * m.nb();
    check_free_space(dir, bytes, "output.snapshots");
  }
  const RunFolder folder(dir, o.overwrite, output_flag(o));
  const nlohmann::json who = provenance(o.command_line);
  double wall_expected = -1;  // from the first hundred steps

  const double area = m.nominal_width * m.thickness;  // loaded section [m^2]
  if (!o.quiet)
    std::fprintf(stderr, "bp2d %s: %d particles, %d beams, %d voids; dt = %.3g s = %.2f x critical (%.3g s, %s)\n",
                 c.name.c_str(), m.np(), m.nb(), m.voids_placed, dt, dt / sim.stability().dt_crit,
                 sim.stability().dt_crit, sim.stability().limiting_mode.c_str());

  double output_s = 0;  // wall time spent writing outputs
  FractalDimension fractal_at_peak, fractal_final;
  CurveRow failure{0, 0, 0, 0, 0, 0, 0};  // see failure_peak()
  RunResult r;
  r.particles = m.np();
  r.beams = m.nb();
  auto summary = [&](const std::string& status) {
    nlohmann::json j = {
        {"case", c.name}, {"particles", m.np()}, {"beams", m.nb()}, {"voids", m.voids_placed},
        {"steps", s.step}, {"dt_s", dt}, {"dt_critical_s", sim.stability().dt_crit},
        {"dt_limiting_mode", sim.stability().limiting_mode},
        {"dt_granular_bound_s", sim.stability().dt_contacts},
        {"wall_s", watch.elapsed()},
        {"estimated_steps", steps_expected}, {"estimated_wall_s", wall_expected},
        {"peak_load_N", r.peak_load_N}, {"peak_stress_Pa", r.peak_stress_Pa},
        {"displacement_at_peak_m", r.displacement_at_peak_m}, {"broken_beams", s.broken_beams},
        {"young_modulus_Pa", r.young_modulus_Pa}, {"final_displacement_m", s.platen_displacement},
        {"failure_peak_load_N", failure.load_N}, {"failure_peak_stress_Pa", failure.stress_Pa},
        {"displacement_at_failure_peak_m", failure.displacement_m},
        {"box2d_bodies", sim.contact_stats().bodies}, {"box2d_units_per_metre", sim.units_per_metre()},
        {"stop_reason", r.stop_reason}, {"status", status},
        {"fractal_dimension_at_peak", fractal_at_peak.D}, {"fractal_r2_at_peak", fractal_at_peak.r2},
        {"fractal_dimension_final", fractal_final.D}, {"fractal_r2_final", fractal_final.r2},
        {"stage_wall_s", {{"beams", sim.times().beams}, {"failure", sim.times().failure},
                          {"contact", sim.times().contact}, {"integration", sim.times().integration},
                          {"output", output_s}}},
        {"provenance", who},
    };
    j.update(mesostructure_summary(m, s));  // phases, beams per type, pre-broken beams, aggregates
    write_summary(dir + "/summary.json", j);
  };

  const StopSignals signals;
  const bool tty = !o.quiet && isatty(STDERR_FILENO);
  std::string status = "completed";
  try {
    OutputWriter out(dir, m);
    out.write_json("case.json", to_json(c));
    summary("running");

    const HealthLimits limits = health_limits(m, c.loading.velocity);
    double work_in = 0;  // by the top platen [J]
    std::vector<CurveRow> rows;
    std::vector<Segment> crack_segments;   // in break order
    std::vector<int64_t> crack_steps;
    auto fractal_of = [&](int64_t up_to_step) {
      std::vector<Segment> set;
      for (size_t k = 0; k < crack_segments.size() && crack_steps[k] <= up_to_step; ++k) set.push_back(crack_segments[k]);
      return crack_dimension(m, set);
    };
    // a snapshot also refreshes the summary, so a killed run's says how far it got
    auto snapshot = [&] {
      out.fractal(s.platen_displacement, s.load, std::to_string(out.snapshots_written()), fractal_of(s.step));
      out.snapshot(m, s);
      summary("running");
    };
    std::optional<CurveRow> pending_peak;  // the peak row, if not yet written
    int64_t peak_step = 0;
    auto row_now = [&] {
      // load and displacement of the same force pass (the platen has moved on since)
      return CurveRow{s.step, s.time, s.load_displacement, s.load, s.load / area, s.broken_beams, s.kinetic_energy(m)};
    };
    auto write_row = [&](const CurveRow& row) {
      out.curve(row);
      rows.push_back(row);
    };
    const int every = c.output.curve_every;
    const int nsnap = c.output.snapshots;
    int next_snap = 0;
    auto snap_due = [&] {
      return nsnap > 0 && next_snap <= nsnap &&
             s.platen_displacement >= c.loading.max_displacement * next_snap / nsnap - 1e-15;
    };
    auto last_progress = Clock::now();
    int64_t last_progress_step = 0;
    const double loop_t0 = watch.elapsed();

    write_row(row_now());
    if (snap_due()) snapshot(), ++next_snap;
    while (true) {
      if (s.step % 16 == 0) {
        if (std::string why = watch.stop_reason(); !why.empty()) { status = "interrupted"; r.stop_reason = why; break; }
      }
      if (s.platen_displacement >= c.loading.max_displacement) { r.stop_reason = "loading.max_displacement reached"; break; }
      if (s.step >= c.solver.max_steps) { r.stop_reason = "solver.max_steps reached"; break; }
      if (c.loading.stop_load_fraction > 0 && r.peak_load_N > 0 && s.step > peak_step &&
          s.load < c.loading.stop_load_fraction * r.peak_load_N && s.platen_displacement > 1.5 * r.displacement_at_peak_m) {
        r.stop_reason = "load fell below loading.stop_load_fraction of the peak";
        break;
      }
      sim.step();
      work_in += s.load * s.platen_velocity * dt;
      if (std::string why = check_health(m, s, sim.contact_stats(), limits, work_in); !why.empty()) {
        status = why;
        r.stop_reason = why;
        if (!o.quiet) std::fprintf(stderr, "%sbp2d %s: %s\n", tty ? "\n" : "", c.name.c_str(), why.c_str());
        break;
      }
      if (s.step == 100 && steps_expected > 200) {
        // the estimate a user needs before committing hours to a run
        wall_expected = (watch.elapsed() - loop_t0) / 100 * static_cast<double>(steps_expected);
        if (!o.quiet) {
          std::fprintf(stderr, "bp2d %s: about %lld steps, about %s (from the first 100 steps)%s\n", c.name.c_str(),
                       static_cast<long long>(steps_expected), human_duration(wall_expected).c_str(),
                       wall_expected > 3600 ? "; solver.max_wall_s or Ctrl-C stops it cleanly with every output kept" : "");
        }
      }
      const auto to0 = Clock::now();
      if (!sim.breaks().empty()) {
        out.cracks(m, s, sim.breaks());
        for (const BreakEvent& e : sim.breaks()) {
          crack_segments.push_back(crack_segment(m, s, e.beam));
          crack_steps.push_back(s.step);
        }
      }
      if (s.load > r.peak_load_N) {
        r.peak_load_N = s.load;
        r.peak_stress_Pa = s.load / area;
        r.displacement_at_peak_m = s.load_displacement;
        peak_step = s.step;
        pending_peak = row_now();
      }
      if (s.step % every == 0) {
        CurveRow row = row_now();
        if (pending_peak && pending_peak->step < row.step) write_row(*pending_peak);
        pending_peak.reset();
        write_row(row);
      }
      while (snap_due()) snapshot(), ++next_snap;
      output_s += std::chrono::duration<double>(Clock::now() - to0).count();
      if (tty && s.step % 64 == 0) {
        const auto now = Clock::now();
        const double since = std::chrono::duration<double>(now - last_progress).count();
        if (since >= c.output.progress_interval) {
          const double rate = (s.step - last_progress_step) / since;
          const double left_steps = (c.loading.max_displacement - s.platen_displacement) /
                                    (c.loading.velocity * dt);
          std::fprintf(stderr, "\r  %.4f mm  %8.2f kN  %6d broken  %8.3g steps/s  %6.0f s left   ",
                       s.platen_displacement * 1e3, s.load * 1e-3, s.broken_beams, rate, left_steps / rate);
          last_progress = now;
          last_progress_step = s.step;
        }
      }
    }
    if (tty) std::fprintf(stderr, "\r%100s\r", "");

    // the last state: its row, the peak row if still unwritten, and a final snapshot
    if (pending_peak && pending_peak->step < s.step) write_row(*pending_peak);
    if (rows.back().step != s.step) write_row(row_now());
    if (nsnap > 0) snapshot();
    fractal_final = fractal_of(s.step);

    // the initial slope is fitted below the strength: the failure peak where there is one
    if (const int k = failure_peak(rows); k >= 0) failure = rows[k];
    r.young_modulus_Pa = failure.load_N > 0
                             ? initial_modulus(rows, m.nominal_height, failure.step, failure.stress_Pa)
                             : initial_modulus(rows, m.nominal_height, peak_step, r.peak_stress_Pa);
    // the crack pattern at the strength: the failure peak where there is one
    if (failure.load_N > 0) {
      fractal_at_peak = fractal_of(failure.step);
      out.fractal(failure.displacement_m, failure.load_N, "peak", fractal_at_peak);
    } else {
      fractal_at_peak = fractal_of(peak_step);
      out.fractal(r.displacement_at_peak_m, r.peak_load_N, "peak", fractal_at_peak);
    }
    summary(status);
  } catch (const OutputError& e) {
    // a write failed (a full disk, a size limit): the run stops and says so wherever it still can
    status = std::string("failed: ") + e.what();
    r.stop_reason = status;
    if (tty) std::fprintf(stderr, "\n");
    std::fprintf(stderr, "bp2d %s: %s; the run stopped at step %lld\n", c.name.c_str(), status.c_str(),
                 static_cast<long long>(s.step));
    try {
      summary(status);
    } catch (const OutputError&) {
    }
  }
  r.steps = s.step;
  r.broken_beams = s.broken_beams;
  r.status = status;
  r.wall_s = watch.elapsed();
  if (!o.quiet) {
    if (status.rfind("failed", 0) == 0)
      std::fprintf(stderr, "bp2d %s: stopped at step %lld, %.2f s; every output up to it kept in %s\n", c.name.c_str(),
                   static_cast<long long>(s.step), r.wall_s, dir.c_str());
    else
      std::fprintf(stderr,
                   "bp2d %s: %s after %lld steps (%s), %.2f s; peak %.2f kN = %.2f MPa at %.4f mm; E0 = %.2f GPa; "
                   "%d beams broken; outputs in %s\n",
                   c.name.c_str(), status.c_str(), static_cast<long long>(s.step), r.stop_reason.c_str(), r.wall_s,
                   r.peak_load_N * 1e-3, r.peak_stress_Pa * 1e-6, r.displacement_at_peak_m * 1e3,
                   r.young_modulus_Pa * 1e-9, s.broken_beams, dir.c_str());
    const StageTimes& t = sim.times();
    std::fprintf(stderr, "bp2d %s: stages: beams %.2f s, failure %.2f s, contact %.2f s, integration %.2f s, output %.2f s\n",
                 c.name.c_str(), t.beams, t.failure, t.contact, t.integration, output_s);
  }
  return r;
}

}  // namespace bp2d
