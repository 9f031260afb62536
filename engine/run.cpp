// SPDX-License-Identifier: MIT
#include "engine/run.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/mesostructure.h"
#include "engine/run_control.h"
#include "engine/run_folder.h"
#include "engine/run_loop.h"

namespace bp2d {

// ---- what every run records ----

void RunRecord::write_row(const CurveRow& row) {
  out->curve(row);
  rows.push_back(row);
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
  out->fractal(s.platen_displacement, s.load, std::to_string(out->snapshots_written()), fractal_of(cracks_up_to_step));
  out->snapshot(m, s);
  if (vtk) {
    const auto t0 = std::chrono::steady_clock::now();
    vtk->stage(s);
    vtk_s += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  if (refresh_summary) refresh_summary();
}

void put_rows(ByteWriter& w, const std::vector<CurveRow>& rows) {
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
  std::vector<double> terms(9 * rows.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    const EnergyRow& e = rows[k].energy;
    valid[k] = e.valid;
    const double v[9] = {e.work,     e.beam_elastic, e.contact_elastic, e.kinetic,      e.damping,
                         e.friction, e.dashpot,      e.released,        e.into_contacts};
    std::copy(v, v + 9, terms.begin() + 9 * k);
  }
  w.put_vector(valid);
  w.put_vector(terms);
  std::vector<double> cmod(rows.size());
  for (size_t k = 0; k < rows.size(); ++k) cmod[k] = rows[k].cmod_m;
  w.put_vector(cmod);
  std::vector<double> lateral(2 * rows.size());
  for (size_t k = 0; k < rows.size(); ++k) lateral[2 * k] = rows[k].lateral_stress_Pa, lateral[2 * k + 1] = rows[k].lateral_strain;
  w.put_vector(lateral);
}

std::vector<CurveRow> get_rows(ByteReader& r) {
  const std::vector<int64_t> step = r.get_vector<int64_t>();
  const auto n = static_cast<int64_t>(step.size());
  const std::vector<double> t = r.get_vector<double>(n), d = r.get_vector<double>(n), load = r.get_vector<double>(n),
                            stress = r.get_vector<double>(n);
  const std::vector<int32_t> broken = r.get_vector<int32_t>(n);
  const std::vector<double> ke = r.get_vector<double>(n);
  const std::vector<uint8_t> valid = r.get_vector<uint8_t>(n);
  const std::vector<double> terms = r.get_vector<double>(9 * n);
  const std::vector<double> cmod = r.get_vector<double>(n);
  const std::vector<double> lateral = r.get_vector<double>(2 * n);
  std::vector<CurveRow> rows(step.size());
  for (size_t k = 0; k < rows.size(); ++k) {
    rows[k] = {step[k], t[k], d[k], load[k], stress[k], broken[k], ke[k]};
    rows[k].cmod_m = cmod[k];
    rows[k].lateral_stress_Pa = lateral[2 * k], rows[k].lateral_strain = lateral[2 * k + 1];
    EnergyRow& e = rows[k].energy;
    const double* v = terms.data() + 9 * k;
    e.valid = valid[k] != 0;
    e.work = v[0], e.beam_elastic = v[1], e.contact_elastic = v[2], e.kinetic = v[3];
    e.damping = v[4], e.friction = v[5], e.dashpot = v[6], e.released = v[7], e.into_contacts = v[8];
  }
  return rows;
}

void RunRecord::save(ByteWriter& w) const {
  for (double v : {r.peak_load_N, r.peak_stress_Pa, r.displacement_at_peak_m, r.young_modulus_Pa}) w.put(v);
  put_rows(w, rows);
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
  rows = get_rows(in);
  if (rows.empty()) in.fail("no curve rows");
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

// ---- the run object ----

namespace {

// One run, fresh or resumed, of either solver: the folder, the loop, checkpoints, the summary.
class Run {
 public:
  Run(const CaseSpec& c, const RunOptions& o) : c_(c), o_(o), dir_(output_dir(c, o)) {
    // everything that can refuse the case happens before the output folder is touched
    if (o.resume) {
      check_resume_folder(dir_);
      try {
        checkpoint_ = read_checkpoint(dir_);
      } catch (const CheckpointError& e) {
        if (completed())
          throw CaseError("--resume " + dir_ + ": the run completed (summary.json), so it has no checkpoint left; nothing to resume");
        throw CaseError(std::string("--resume ") + e.what());
      }
      if (checkpoint_->header.case_hash != case_hash(c))
        throw CaseError("--resume " + dir_ + ": the case is not the one the run started with (" + dir_ +
                        "/case.json, the run's --set overrides); resume with that case unchanged, or start again with --overwrite");
    } else {
      check_run_folder(dir_, o.overwrite, output_flag(o));  // before the build: a bad folder fails fast
    }
    solver_ = c.solver.type == SolverType::static_lattice ? make_static_solver(c, o) : make_dynamic_solver(c, o);
    if (o.resume) {
      if (checkpoint_->header.model_hash != model_hash(solver_->model()) || checkpoint_->header.solver != solver_->kind())
        throw CaseError("--resume " + checkpoint_->file + ": the specimen built from the case now is not the run's "
                        "(another bp2d version?); resume with the bp2d that started the run, or start again with --overwrite");
      folder_.emplace(dir_, RunFolder::Resume{});
    } else {
      check_free_space(dir_, output_bytes(), "output.snapshots");
      folder_.emplace(dir_, o.overwrite, output_flag(o));
    }
  }

  RunResult go() {
    const Model& m = solver_->model();
    RunRecord rec(c_, m);
    rec.refresh_summary = [&] { summary(rec, "running"); };
    who_ = provenance(o_.command_line);
    OutputOffsets at;
    if (checkpoint_) {
      // parsed whole before any output is touched: a payload that does not fit changes nothing
      try {
        ByteReader in(checkpoint_->payload.data(), checkpoint_->payload.size(), checkpoint_->file);
        at.curve = in.get<uint64_t>(), at.cracks = in.get<uint64_t>(), at.fractal = in.get<uint64_t>();
        at.fractal_boxes = in.get<uint64_t>(), at.index = in.get<uint64_t>(), at.energy = in.get<uint64_t>();
        at.events = in.get<uint64_t>();
        at.snapshots = in.get<int32_t>();
        wall_before_ = in.get<double>();
        rec.restore(in);
        solver_->restore(in);
        if (!in.done()) in.fail("bytes left after the state");
      } catch (const CheckpointError& e) {
        throw CaseError(std::string("--resume ") + e.what());
      }
      if (const std::string why = OutputWriter::resume_problem(dir_, at); !why.empty())
        throw CaseError("--resume " + why + "; the outputs do not match the checkpoint: start again with --overwrite");
      sequence_ = checkpoint_->header.sequence + 1;
      last_checkpoint_at_ = solver_->counter();
      who_["resumed_at"] = solver_->counter();
      who_["resumed_from"] = checkpoint_->file;
    }
    solver_->report_start();
    if (checkpoint_ && !o_.quiet)
      std::fprintf(stderr, "bp2d %s: resuming at %lld from %s\n", c_.name.c_str(),
                   static_cast<long long>(solver_->counter()), checkpoint_->file.c_str());

    const StopSignals signals;
    RunResult& r = rec.r;
    try {
      std::optional<OutputWriter> out;
      std::optional<VtkWriter> vtk;
      if (checkpoint_) {
        out.emplace(dir_, at);
        rec.out = &*out;
        if (c_.output.vtk) rec.vtk = &vtk.emplace(dir_, c_, m, rec.vtk_times);
        checkpoint_.reset();  // its payload is in memory twice otherwise
        summary(rec, "running");
      } else {
        out.emplace(dir_, m);
        rec.out = &*out;
        if (c_.output.vtk) rec.vtk = &vtk.emplace(dir_, c_, m);
        out->write_json("case.json", to_json(c_));
        summary(rec, "running");
        solver_->start(rec);
      }
      last_checkpoint_wall_ = watch_.elapsed();
      while (true) {
        const int64_t k = solver_->counter();
        if (k % solver_->stop_check_every() == 0) {
          if (std::string why = watch_.stop_reason(); !why.empty()) {
            // the run can go on from here: bp2d --resume
            rec.status = "interrupted";
            r.stop_reason = why;
            checkpoint(rec);
            if (!o_.quiet)
              std::fprintf(stderr, "\nbp2d %s: %s at %lld; checkpoint written (%.3g MB in %.3g s): bp2d --resume %s continues the run\n",
                           c_.name.c_str(), why.c_str(), static_cast<long long>(solver_->counter()),
                           last_checkpoint_bytes_ * 1e-6, last_checkpoint_s_, dir_.c_str());
            break;
          }
          if (c_.output.checkpoint_every > 0 && watch_.elapsed() - last_checkpoint_wall_ >= c_.output.checkpoint_every)
            checkpoint(rec);
        }
        if (c_.output.checkpoint_every_steps > 0 && k % c_.output.checkpoint_every_steps == 0) checkpoint(rec);
        if (std::string why = solver_->advance(rec); !why.empty()) {
          r.stop_reason = why;
          break;
        }
        // tests only: a signal at a chosen step, after its outputs and before its checkpoint
        if (o_.test_signal != 0 && solver_->counter() == o_.test_signal_at) std::raise(o_.test_signal);
      }
      solver_->finish(rec);
      summary(rec, rec.status);
      if (rec.status == "completed") remove_checkpoints(dir_);  // a completed run has nothing to resume
    } catch (const OutputError& e) {
      // a write failed (a full disk, a size limit): the run stops and says so wherever it still can
      rec.status = std::string("failed: ") + e.what();
      r.stop_reason = rec.status;
      std::fprintf(stderr, "\nbp2d %s: %s; the run stopped at %lld\n", c_.name.c_str(), rec.status.c_str(),
                   static_cast<long long>(solver_->counter()));
      try {
        summary(rec, rec.status);
      } catch (const OutputError&) {
      }
    }
    r.particles = m.np();
    r.beams = m.nb();
    r.steps = solver_->counter();
    r.broken_beams = solver_->state().broken_beams;
    r.status = rec.status;
    r.wall_s = wall_before_ + watch_.elapsed();
    solver_->report_end(rec, r.wall_s);
    if (!o_.quiet) std::fprintf(stderr, "bp2d %s: outputs in %s\n", c_.name.c_str(), dir_.c_str());
    return r;
  }

 private:
  // what the run will write: the solver's outputs, two checkpoints, the ParaView files
  double output_bytes() const {
    const Model& m = solver_->model();
    const double checkpoint = 200.0 * m.np() + 12.0 * m.nb() + 40.0 * c_.output.snapshots + 1e4;
    const double vtk = c_.output.vtk ? (c_.output.snapshots + 2) * (120.0 * m.np() + 60.0 * m.nb()) : 0.0;
    return solver_->output_bytes() + 2 * checkpoint + vtk;
  }

  // a completed run removes its checkpoints
  bool completed() const {
    try {
      return read_json_file(dir_ + "/summary.json").value("status", "") == "completed";
    } catch (const std::exception&) {
      return false;
    }
  }

  void summary(const RunRecord& rec, const std::string& status) {
    const Model& m = solver_->model();
    const State& s = solver_->state();
    nlohmann::json j = {
        {"case", c_.name}, {"solver", c_.solver.type == SolverType::static_lattice ? "static" : "dynamic"},
        {"particles", m.np()}, {"beams", m.nb()}, {"voids", m.voids_placed}, {"steps", solver_->counter()},
        {"wall_s", wall_before_ + watch_.elapsed()}, {"peak_load_N", rec.r.peak_load_N},
        {"peak_stress_Pa", rec.r.peak_stress_Pa}, {"displacement_at_peak_m", rec.r.displacement_at_peak_m},
        {"broken_beams", s.broken_beams}, {"young_modulus_Pa", rec.r.young_modulus_Pa},
        {"final_displacement_m", s.platen_displacement}, {"stop_reason", rec.r.stop_reason}, {"status", status},
        {"fractal_dimension_at_peak", rec.fractal_at_peak.D}, {"fractal_r2_at_peak", rec.fractal_at_peak.r2},
        {"fractal_dimension_final", rec.fractal_final.D}, {"fractal_r2_final", rec.fractal_final.r2},
        {"provenance", who_},
    };
    solver_->summary(rec, j);
    j["stage_wall_s"]["checkpoint"] = checkpoint_s_;
    if (rec.vtk) j["stage_wall_s"]["vtk"] = rec.vtk_s;
    if (!j.contains("particles_by_type")) j.update(mesostructure_summary(m, s));
    write_summary(dir_ + "/summary.json", j);
  }

  // at the top of the loop, between steps: everything the next step and every later output need
  void checkpoint(RunRecord& rec) {
    if (solver_->counter() == last_checkpoint_at_) return;  // this very state is on disk already
    const auto t0 = watch_.elapsed();
    ByteWriter w;
    const OutputOffsets at = rec.out->offsets();
    for (uint64_t v : {at.curve, at.cracks, at.fractal, at.fractal_boxes, at.index, at.energy, at.events}) w.put(v);
    w.put(at.snapshots);
    w.put(wall_before_ + watch_.elapsed());
    rec.save(w);
    solver_->save(w);
    CheckpointHeader h;
    h.solver = solver_->kind();
    h.case_hash = case_hash(c_);
    h.model_hash = model_hash(solver_->model());
    h.sequence = sequence_++;
    write_checkpoint(dir_, h, w.bytes());
    last_checkpoint_at_ = solver_->counter();
    last_checkpoint_wall_ = watch_.elapsed();
    last_checkpoint_s_ = last_checkpoint_wall_ - t0;
    last_checkpoint_bytes_ = static_cast<double>(w.bytes().size());
    checkpoint_s_ += last_checkpoint_s_;
  }

  const CaseSpec& c_;
  RunOptions o_;
  std::string dir_;
  StopWatch watch_{c_.solver.max_wall_s};
  std::optional<LoadedCheckpoint> checkpoint_;  // --resume: the one to continue from
  std::unique_ptr<RunSolver> solver_;
  std::optional<RunFolder> folder_;
  nlohmann::json who_;
  double wall_before_ = 0;            // wall time of the run before this process [s]
  uint64_t sequence_ = 0;             // of the next checkpoint
  int64_t last_checkpoint_at_ = -1;   // counter of the last checkpoint
  double last_checkpoint_wall_ = 0;
  double last_checkpoint_s_ = 0, last_checkpoint_bytes_ = 0;  // the last one's write time [s] and payload [bytes]
  double checkpoint_s_ = 0;           // wall time of every checkpoint of this process [s]
};

}  // namespace

std::string output_dir(const CaseSpec& c, const RunOptions& o) { return o.out_dir.empty() ? "out/" + c.name : o.out_dir; }
std::string output_flag(const RunOptions& o) { return o.out_dir.empty() ? "the default folder (name)" : "--out"; }

RunResult run_case(const CaseSpec& c, const RunOptions& o) {
  Run run(c, o);
  return run.go();
}

}  // namespace bp2d
