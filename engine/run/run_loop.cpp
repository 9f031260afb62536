// SPDX-License-Identifier: MIT
// What every run records as it goes, for both solvers (engine/run/run_loop.h): the curve rows,
// the cracks and their fractal dimension, the snapshots (evenly spaced and at the load's marks),
// and their part of a checkpoint. The run object that drives it is in engine/run/run.cpp.
#include "engine/run/run_loop.h"

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/step/loading.h"

namespace bp2d {

bool RunRecord::LoadMarks::pass(const CurveRow& row, double start_stress) {
  bool due = false;
  // on the rise: a new maximum past the next rung of the ladder
  if (rise < kRiseMarks && row.load_N >= max && row.load_N > 0 &&
      row.stress_Pa >= (rise == 0 ? start_stress : 1.25 * rise_stress))
    ++rise, rise_stress = row.stress_Pa, due = true;
  // only a fall with beams broken on the envelope (the platen as far as it has ever been): no
  // cyclic unloading
  static constexpr double kFalls[] = {0.99, 0.9, 0.5};
  if (row.broken_beams > 0 && row.displacement_m >= farthest && drops < 3 && row.load_N < kFalls[drops] * max) {
    while (drops < 3 && row.load_N < kFalls[drops] * max) ++drops;
    due = true;
  }
  max = std::max(max, row.load_N);
  farthest = std::max(farthest, row.displacement_m);
  return due;
}

void RunRecord::write_row(const CurveRow& row) {
  out->curve(row);
  rows.push_back(row);
  // a snapshot at a mark of the load, unless one is of this very step or an evenly spaced one is
  // due at it
  if (marks.pass(row, mark_start_stress()) && state && c.solver.type == SolverType::dynamic && c.output.snapshots > 0 &&
      state->step != last_snapshot_step && !snapshot_due(loading_progress(c.loading, *state), 1e-15))
    snapshot(*state, state->step);
}

double RunRecord::mark_start_stress() const {
  double ft = INFINITY;
  for (const Material& m : c.materials) ft = std::min(ft, m.tensile_strength);
  return 0.02 * ft;
}

void RunRecord::record_breaks(const State& s, const std::vector<BreakEvent>& events) {
  out->cracks(m, s, events);
  for (const BreakEvent& e : events) {
    crack_segments.push_back(crack_segment(m, s, e.beam));
    crack_steps.push_back(s.step);
  }
}

FractalDimension RunRecord::fractal_of(int64_t up_to_step) const {
  std::vector<Segment> set;
  for (size_t k = 0; k < crack_segments.size() && crack_steps[k] <= up_to_step; ++k) set.push_back(crack_segments[k]);
  return crack_dimension(m, set);
}

bool RunRecord::snapshot_due(double displacement, double slack) const {
  const int n = c.output.snapshots;
  return n > 0 && next_snap <= n && displacement >= c.loading.max_displacement * next_snap / n - slack;
}

void RunRecord::snapshot(const State& s, int64_t cracks_up_to_step) {
  last_snapshot_step = s.step;
  out->fractal(s.platen_displacement, s.load, std::to_string(out->snapshots_written()), fractal_of(cracks_up_to_step));
  out->snapshot(m, s);
  if (vtk) {
    const auto t0 = std::chrono::steady_clock::now();
    vtk->stage(s);
    vtk_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (refresh_summary) refresh_summary();
}

void put_rows(ByteWriter& w, const std::vector<CurveRow>& rows, size_t group_values) {
  std::vector<int64_t> step(rows.size());
  std::vector<double> t(rows.size()), d(rows.size()), load(rows.size()), stress(rows.size()), ke(rows.size());
  std::vector<int32_t> broken(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const CurveRow& r = rows[k];
    step[k] = r.step, t[k] = r.time_s, d[k] = r.displacement_m, load[k] = r.load_N, stress[k] = r.stress_Pa;
    broken[k] = r.broken_beams, ke[k] = r.kinetic_energy_J;
  }
  w.put_vector(step);
  for (const auto* v : {&t, &d, &load, &stress}) w.put_vector(*v);
  w.put_vector(broken);
  w.put_vector(ke);
  // energy rows: a flag and the nine terms, field by field
  std::vector<uint8_t> valid(rows.size());
  // failure.law "cohesive": a tenth term, the damage's (Eq. 7's runs write the nine they always have)
  const bool damage = std::any_of(rows.begin(), rows.end(), [](const CurveRow& r) { return r.energy.has_damage; });
  const size_t per = damage ? 10 : 9;
  std::vector<double> terms(per * rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const EnergyRow& e = rows[k].energy;
    valid[k] = e.valid;
    const double v[10] = {e.work,     e.beam_elastic, e.contact_elastic, e.kinetic,       e.damping,
                          e.friction, e.dashpot,      e.released,        e.into_contacts, e.damage};
    std::copy(v, v + per, terms.begin() + per * k);
  }
  w.put_vector(valid);
  w.put_vector(terms);
  std::vector<double> cmod(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) cmod[k] = rows[k].cmod_m;
  w.put_vector(cmod);
  std::vector<double> lateral(2 * rows.size());
  for (size_t k = 0; k < rows.size(); ++k) lateral[2 * k] = rows[k].lateral_stress_Pa, lateral[2 * k + 1] = rows[k].lateral_strain;
  w.put_vector(lateral);
  if (group_values == 0) return;
  std::vector<double> groups;
  for (const CurveRow& row : rows) groups.insert(groups.end(), row.groups.begin(), row.groups.end());
  w.put_vector(groups);
}

std::vector<CurveRow> get_rows(ByteReader& r, size_t group_values) {
  const std::vector<int64_t> step = r.get_vector<int64_t>();
  const auto n = static_cast<int64_t>(step.size());
  const std::vector<double> t = r.get_vector<double>(n), d = r.get_vector<double>(n), load = r.get_vector<double>(n),
                            stress = r.get_vector<double>(n);
  const std::vector<int32_t> broken = r.get_vector<int32_t>(n);
  const std::vector<double> ke = r.get_vector<double>(n);
  const std::vector<uint8_t> valid = r.get_vector<uint8_t>(n);
  const std::vector<double> terms = r.get_vector<double>();
  if (terms.size() != static_cast<size_t>(9 * n) && terms.size() != static_cast<size_t>(10 * n))
    r.fail("energy rows of " + std::to_string(terms.size()) + " terms where 9 or 10 per row belong");
  const size_t per = n > 0 ? terms.size() / n : 9;
  const std::vector<double> cmod = r.get_vector<double>(n);
  const std::vector<double> lateral = r.get_vector<double>(2 * n);
  const std::vector<double> groups = group_values ? r.get_vector<double>(static_cast<int64_t>(group_values) * n) : std::vector<double>{};
  std::vector<CurveRow> rows(step.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    rows[k] = {step[k], t[k], d[k], load[k], stress[k], broken[k], ke[k]};
    if (group_values) rows[k].groups.assign(groups.begin() + group_values * k, groups.begin() + group_values * (k + 1));
    rows[k].cmod_m = cmod[k];
    rows[k].lateral_stress_Pa = lateral[2 * k], rows[k].lateral_strain = lateral[2 * k + 1];
    EnergyRow& e = rows[k].energy;
    const double* v = terms.data() + per * k;
    e.valid = valid[k] != 0;
    e.work = v[0], e.beam_elastic = v[1], e.contact_elastic = v[2], e.kinetic = v[3];
    e.damping = v[4], e.friction = v[5], e.dashpot = v[6], e.released = v[7], e.into_contacts = v[8];
    if (per == 10) e.has_damage = e.valid, e.damage = v[9];
  }
  return rows;
}

void RunRecord::save(ByteWriter& w) const {
  for (double v : {r.peak_load_N, r.peak_stress_Pa, r.displacement_at_peak_m, r.young_modulus_Pa}) w.put(v);
  put_rows(w, rows, 4 * m.curve_groups.size());
  std::vector<double> seg(4 * crack_segments.size());
  for (size_t k = 0; k < crack_segments.size(); ++k) {
    const Segment& g = crack_segments[k];
    seg[4 * k] = g.x0, seg[4 * k + 1] = g.y0, seg[4 * k + 2] = g.x1, seg[4 * k + 3] = g.y1;
  }
  w.put_vector(seg);
  w.put_vector(crack_steps);
  w.put(static_cast<int32_t>(next_snap));
  w.put(output_s);
  w.put_vector(vtk ? vtk->stage_times() : std::vector<double>{});
}

void RunRecord::restore(ByteReader& in) {
  for (double* v : {&r.peak_load_N, &r.peak_stress_Pa, &r.displacement_at_peak_m, &r.young_modulus_Pa}) *v = in.get<double>();
  rows = get_rows(in, 4 * m.curve_groups.size());
  if (rows.empty()) in.fail("no curve rows");
  marks = {};
  for (const CurveRow& row : rows) marks.pass(row, mark_start_stress());  // the marks passed so far
  const std::vector<double> seg = in.get_vector<double>();
  if (seg.size() % 4) in.fail("a cut crack segment");
  crack_segments.resize(seg.size() / 4);
  for (size_t k = 0; k < crack_segments.size(); ++k)
    crack_segments[k] = {seg[4 * k], seg[4 * k + 1], seg[4 * k + 2], seg[4 * k + 3]};
  crack_steps = in.get_vector<int64_t>(static_cast<int64_t>(crack_segments.size()));
  next_snap = in.get<int32_t>();
  output_s = in.get<double>();
  vtk_times = in.get_vector<double>();
}

}  // namespace bp2d
