// SPDX-License-Identifier: MIT
#include "engine/run/run.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <optional>

#include <nlohmann/json.hpp>

#include "engine/step/loading.h"
#include "engine/io/manifest.h"
#include "engine/setup/mesostructure.h"
#include "engine/run/run_control.h"
#include "engine/run/run_folder.h"
#include "engine/run/run_loop.h"

namespace bp2d {

// ---- the run object ----

namespace {

// a signal before the output folder was touched: nothing to keep, exit 3
struct InterruptedBeforeOutputs {};

// One run, fresh or resumed, of either solver: the folder, the loop, checkpoints, the images,
// the summary.
class Run {
 public:
  Run(const CaseSpec& c, const RunOptions& o) : c_(c), o_(o), dir_(output_dir(c, o)) {
    // everything that can refuse the case happens before the output folder is touched
    if (o.resume) {
      check_resume_folder(dir_);
      const nlohmann::json before = summary_on_disk();
      if (before.value("status", "") == "completed")
        throw CaseError("--resume " + dir_ + ": the run completed (summary.json), so it has no checkpoint left; nothing to resume");
      if (before.value("stage", "") == "images") {
        // the simulation's outputs are whole (manifest.json says how they were): only the images are left
        resume_images(before);
        return;
      }
      try {
        checkpoint_ = read_checkpoint(dir_);
      } catch (const CheckpointError& e) {
        throw CaseError(std::string("--resume ") + e.what());
      }
      if (checkpoint_->header.case_hash != case_hash(c))
        throw CaseError("--resume " + dir_ + ": the case is not the one the run started with (" + dir_ +
                        "/case.json, the run's --set overrides); resume with that case unchanged, or start again with --overwrite");
    } else {
      check_run_folder(dir_, o.overwrite, output_flag(o));  // before the build: a bad folder fails fast
    }
    solver_ = c.solver.type == SolverType::static_lattice ? make_static_solver(c, o) : make_dynamic_solver(c, o);
    if (o.test_signal != 0 && o.test_signal_at == -3) std::raise(o.test_signal);  // tests only
    if (StopSignals::requested()) throw InterruptedBeforeOutputs{};  // Ctrl-C during the build
    if (o.resume) {
      if (checkpoint_->header.model_hash != model_hash(solver_->model()) || checkpoint_->header.solver != solver_->kind())
        throw CaseError("--resume " + checkpoint_->file + ": the specimen built from the case now is not the run's "
                        "(another bp2d version?); resume with the bp2d that started the run, or start again with --overwrite");
      folder_.emplace(dir_, RunFolder::Resume{});
    } else {
      const double images = image_bytes(), all = output_bytes();
      if (images > 0.5 * all)
        check_free_space(dir_, all, "output.frames / output.image_width",
                         "draw fewer or smaller images (or none, and bp2d render later), or choose another --out");
      else
        check_free_space(dir_, all, "output.snapshots", "lower output.snapshots (or raise output.curve_every), or choose another --out");
      folder_.emplace(dir_, o.overwrite, output_flag(o));
      for (const char* f : {"case.json", "summary.json", kCheckpointFiles[0], kCheckpointFiles[1], kManifestFile})
        folder_->will_write(f);
    }
  }

  RunResult go() {
    if (images_only_) return go_images();
    const Model& m = solver_->model();
    RunRecord rec(c_, m);
    rec.state = &solver_->state();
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
        for (uint64_t& h : at.hash) h = in.get<uint64_t>();
        at.snapshot_hash = in.get_vector<uint64_t>(at.snapshots);
        at.model_hash = in.get<uint64_t>();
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
    // the supports stand on particles: a span asked for between two of them is not the one used
    // (said once the run begins, whatever the verbosity: a refused case gets its one line only)
    if (c_.loading.test == TestType::bending && c_.loading.span > 0 &&
        std::abs(m.span_used - c_.loading.span) > 1e-9 * c_.loading.span)
      std::fprintf(stderr,
                   "bp2d %s: warning: loading.span %.6g m asked, %.6g m used: the supports stand on the nearest bottom "
                   "particles (summary.json span_used_m)\n",
                   c_.name.c_str(), c_.loading.span, m.span_used);
    if (checkpoint_ && !o_.quiet)
      std::fprintf(stderr, "bp2d %s: resuming at %lld from %s\n", c_.name.c_str(),
                   static_cast<long long>(solver_->counter()), checkpoint_->file.c_str());

    RunResult& r = rec.r;
    bool outputs_whole = false;  // every output but the images written: the image stage may begin
    bool write_failed = false;   // a full disk: no image is tried after it
    try {
      std::optional<OutputWriter> out;
      std::optional<VtkWriter> vtk;
      if (checkpoint_) {
        out.emplace(*folder_, at, m);
        if (out->rewrote_model && !o_.quiet)
          std::fprintf(stderr, "bp2d %s: %s/model.bin was missing or changed; written again from the model\n", c_.name.c_str(), dir_.c_str());
        rec.out = &*out;
        if (c_.output.vtk) rec.vtk = &vtk.emplace(*folder_, c_, m, rec.vtk_times);
        checkpoint_.reset();  // its payload is in memory twice otherwise
        summary(rec, "running");
      } else {
        out.emplace(*folder_, m);
        rec.out = &*out;
        if (c_.output.vtk) rec.vtk = &vtk.emplace(*folder_, c_, m);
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
            // said whatever the verbosity: under --quiet too, a stop is not only in summary.json
            std::fprintf(stderr, "%sbp2d %s: %s at %lld; checkpoint written (%.3g MB in %.3g s): bp2d --resume %s continues the run\n",
                         o_.quiet ? "" : "\n", c_.name.c_str(), why.c_str(), static_cast<long long>(solver_->counter()),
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
        if (o_.after_step && !o_.after_step(solver_->model(), solver_->state(), solver_->counter())) {
          rec.status = "interrupted";
          r.stop_reason = "stopped by the caller (RunOptions::after_step)";
          checkpoint(rec);
          break;
        }
        // tests only: a signal at a chosen step, after its outputs and before its checkpoint
        if (o_.test_signal != 0 && solver_->counter() == o_.test_signal_at) std::raise(o_.test_signal);
      }
      // a failure (a blow-up) is said whatever the verbosity: the solver says it unless --quiet
      if (o_.quiet && rec.status != "completed" && rec.status != "interrupted")
        std::fprintf(stderr, "bp2d %s: %s\n", c_.name.c_str(), rec.status.c_str());
      solver_->finish(rec);
      out->close_checked();
      if (rec.status == "completed") {
        // the simulation's outputs are whole: the manifest records them before any image is drawn
        // (an image an earlier `bp2d render` left is not theirs: it joins after the image stage)
        write_manifest(dir_, /*images=*/false);
        outputs_whole = true;
      } else {
        summary(rec, rec.status);
      }
    } catch (const OutputError& e) {
      // a write failed (a full disk, a size limit): the run stops and says so wherever it still can
      rec.status = std::string("failed: ") + e.what();
      r.stop_reason = rec.status;
      write_failed = true;
      std::fprintf(stderr, "\nbp2d %s: %s; the run stopped at %lld\n", c_.name.c_str(), rec.status.c_str(),
                   static_cast<long long>(solver_->counter()));
      try {
        summary(rec, rec.status);
      } catch (const OutputError&) {
      }
    }
    const bool simulated = rec.status == "completed" || rec.status == "interrupted";  // no blow-up, no failed write
    r.particles = m.np();
    r.beams = m.nb();
    r.steps = solver_->counter();
    r.broken_beams = solver_->state().broken_beams;
    r.wall_s = wall_before_ + watch_.elapsed();
    if (outputs_whole) {
      rec.status = finish_stage(summary_json(rec, "completed"), r);
    } else if (o_.draw_images && !StopSignals::requested() && !write_failed) {
      // a failed run, or one stopped by solver.max_wall_s: its images show how far it got (a
      // Ctrl-C asked to stop now; bp2d --resume, or bp2d render, draws them later)
      draw_after_stop(summary_json(rec, rec.status), r);
    }
    r.status = rec.status;
    solver_->report_end(rec, r.wall_s);
    if (!o_.quiet && simulated) report_peaks(rec);
    if (!o_.quiet) std::fprintf(stderr, "bp2d %s: outputs in %s\n", c_.name.c_str(), dir_.c_str());
    return r;
  }

 private:
  // The strength in the one vocabulary of the summary and the plots: the failure peak (the
  // largest load before the first 10 % fall: failure_peak_*) in the test's own stress, and the
  // largest load of the run (peak_*) when it is another.
  void report_peaks(const RunRecord& rec) {
    const nlohmann::json j = summary_json(rec, rec.status);
    if (!j.contains("failure_peak_load_N") || rec.rows.empty()) return;  // the static solver has none
    const char* stress = c_.loading.test == TestType::tension     ? "tensile stress"
                         : c_.loading.test == TestType::brazilian ? "splitting tensile stress 2P/(\u03c0Dt)"
                         : c_.loading.test == TestType::bending   ? "flexural stress 3PL/(2th\u00b2)"
                         : c_.loading.test == TestType::biaxial   ? "axial compressive stress"
                                                                  : "compressive stress";
    const double fp = j.value("failure_peak_load_N", 0.0), big = rec.r.peak_load_N;
    char line[512];
    if (fp > 0)
      std::snprintf(line, sizeof line, "failure peak %.2f kN = %.3g MPa %s at %.4f mm (the largest load before the first 10 %% fall)",
                    fp * 1e-3, j.value("failure_peak_stress_Pa", 0.0) * 1e-6, stress,
                    j.value("displacement_at_failure_peak_m", 0.0) * 1e3);
    else
      std::snprintf(line, sizeof line, "no failure peak (the load never fell 10 %% below its maximum)");
    std::string out = line;
    if (fp <= 0 || big > fp) {
      std::snprintf(line, sizeof line, "; largest load %.2f kN = %.3g MPa at %.4f mm", big * 1e-3, rec.r.peak_stress_Pa * 1e-6,
                    rec.r.displacement_at_peak_m * 1e3);
      out += line;
    }
    std::fprintf(stderr, "bp2d %s: %s\n", c_.name.c_str(), out.c_str());
  }

  // what the run will write: the solver's outputs, two checkpoints, the ParaView files, the images
  double output_bytes() const {
    const Model& m = solver_->model();
    const double checkpoint = 200.0 * m.np() + 12.0 * m.nb() + 40.0 * c_.output.snapshots + 1e4;
    // the snapshots at the load's marks (RunRecord::LoadMarks), beside the solver's evenly spaced ones
    const double marks = c_.output.snapshots > 0 ? (RunRecord::kRiseMarks + 3) * (64 + 48.0 * m.np() + m.nb()) : 0.0;
    const double vtk = c_.output.vtk ? (c_.output.snapshots + 2) * (120.0 * m.np() + 60.0 * m.nb()) : 0.0;
    return solver_->output_bytes() + marks + 2 * checkpoint + vtk + image_bytes();
  }

  // An RGB PNG is at most its raw pixels (a few hundred bytes of framing aside): a crack and a
  // velocity frame a stage, the sheet, three plots; a video about a frame's raw size in all.
  double image_bytes() const {
    if (!o_.draw_images) return 0;
    const Model& m = solver_->model();
    const double w = c_.output.image_width, aspect = m.nominal_width > 0 ? m.nominal_height / m.nominal_width : 1.0;
    const double frame = 3.0 * w * w * std::max(aspect, 0.1) + 1e4;
    return (2.0 * c_.output.frames + 2) * frame + 3 * (3.0 * std::max(w, 480.0) * std::max(w, 480.0) * 0.75 + 1e4) +
           (c_.output.video ? frame : 0.0);
  }

  nlohmann::json summary_on_disk() const {
    try {
      return read_json_file(dir_ + "/summary.json");
    } catch (const std::exception&) {
      return nlohmann::json::object();
    }
  }

  // --resume of a run killed while its images were drawn: check what it wrote, then draw them
  void resume_images(const nlohmann::json& before) {
    const std::string case_file = dir_ + "/case.json";
    try {
      if (case_hash(parse_case(read_json_file(case_file))) != case_hash(c_))
        throw CaseError("--resume " + dir_ + ": the case is not the one the run started with (" + case_file +
                        "); resume with that case unchanged, or start again with --overwrite");
    } catch (const CaseError& e) {
      if (std::string(e.what()).rfind("--resume", 0) == 0) throw;
      throw CaseError("--resume " + case_file + ": " + e.what());
    }
    nlohmann::json manifest;
    try {
      manifest = read_json_file(dir_ + "/" + kManifestFile);
    } catch (const CaseError&) {
      throw CaseError("--resume " + dir_ + "/" + kManifestFile + ": missing or damaged, so the outputs cannot be checked; start again with --overwrite");
    }
    if (manifest.contains("files") && manifest["files"].is_object())
      for (const auto& [rel, v] : manifest["files"].items())
        if (const std::string why = manifest_problem(dir_, rel); !why.empty())
          throw CaseError("--resume " + why + "; start again with --overwrite");
    folder_.emplace(dir_, RunFolder::Resume{});
    images_only_ = true;
    finished_summary_ = before;
  }

  RunResult go_images() {
    RunResult r;
    nlohmann::json j = finished_summary_;
    if (!o_.quiet) std::fprintf(stderr, "bp2d %s: the simulation is whole; drawing its images\n", c_.name.c_str());
    j["provenance"]["images_resumed"] = provenance(o_.command_line)["started_utc"];
    r.status = finish_stage(j, r);
    r.steps = j.value("steps", int64_t{0});
    r.particles = j.value("particles", 0), r.beams = j.value("beams", 0), r.broken_beams = j.value("broken_beams", 0);
    r.peak_load_N = j.value("peak_load_N", 0.0), r.peak_stress_Pa = j.value("peak_stress_Pa", 0.0);
    r.wall_s = j.value("wall_s", 0.0);
    if (!o_.quiet) std::fprintf(stderr, "bp2d %s: outputs in %s\n", c_.name.c_str(), dir_.c_str());
    return r;
  }

  // Draws the images (when asked for) under the status `rendering`, then makes the run
  // `completed`: manifest, checkpoints removed, summary, in that order, so that a kill at any
  // point leaves a run that --resume finishes. Returns the final status.
  std::string finish_stage(nlohmann::json j, RunResult& r) {
    // the simulation's own stop reason, kept aside while the image stage may say another
    if (!j.contains("simulation_stop_reason")) j["simulation_stop_reason"] = j.value("stop_reason", "");
    try {
      if (o_.draw_images) {
        j["status"] = "rendering";
        j["stage"] = "images";
        write_summary(dir_ + "/summary.json", j);
        if (o_.test_signal != 0 && o_.test_signal_at == -2) std::raise(o_.test_signal);
        std::string error;
        const int rc = draw(j, r, error);
        if (rc == kExitInterrupted) {
          j["status"] = "interrupted";
          j["stop_reason"] = "a signal while the images were drawn; bp2d --resume " + dir_ + " draws them";
        } else if (rc != 0) {
          j["status"] = "failed: " + (error.empty() ? std::string("the images could not be drawn") : error);
          j["stop_reason"] = j["status"];
        }
        if (rc != 0) {
          r.stop_reason = j["stop_reason"];
          std::fprintf(stderr, "bp2d %s: %s\n", c_.name.c_str(), j["stop_reason"].get<std::string>().c_str());
          write_summary(dir_ + "/summary.json", j);
          return j["status"];
        }
        extend_manifest(dir_);  // now with the images
      }
      remove_checkpoints(dir_);  // a completed run has nothing to resume
      j["status"] = "completed";
      j["stage"] = "done";
      j["stop_reason"] = j["simulation_stop_reason"];
      j.erase("simulation_stop_reason");
      write_summary(dir_ + "/summary.json", j);
      return "completed";
    } catch (const OutputError& e) {
      const std::string status = std::string("failed: ") + e.what();
      std::fprintf(stderr, "bp2d %s: %s\n", c_.name.c_str(), status.c_str());
      r.stop_reason = status;
      j["status"] = status;
      j["stop_reason"] = status;
      try {
        write_summary(dir_ + "/summary.json", j);
      } catch (const OutputError&) {
      }
      return status;
    }
  }

  // the images of a run that did not complete; its status stays
  // the images, timed into r and the summary's stage_wall_s; draw_images's exit code
  int draw(nlohmann::json& j, RunResult& r, std::string& error) {
    const auto t0 = std::chrono::steady_clock::now();
    const int rc = o_.draw_images(*folder_, error);
    r.render_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    j["stage_wall_s"]["render"] = r.render_s;
    return rc;
  }

  void draw_after_stop(nlohmann::json j, RunResult& r) {
    std::string error;
    const int rc = draw(j, r, error);
    if (rc != 0 && rc != kExitInterrupted && !error.empty()) std::fprintf(stderr, "bp2d %s: the images: %s\n", c_.name.c_str(), error.c_str());
    try {
      write_summary(dir_ + "/summary.json", j);
    } catch (const OutputError& e) {
      std::fprintf(stderr, "bp2d %s: %s\n", c_.name.c_str(), e.what());
    }
  }

  nlohmann::json summary_json(const RunRecord& rec, const std::string& status) {
    const Model& m = solver_->model();
    const State& s = solver_->state();
    nlohmann::json j = {
        {"case", c_.name}, {"solver", c_.solver.type == SolverType::static_lattice ? "static" : "dynamic"},
        {"particles", m.np()}, {"beams", m.nb()}, {"voids", m.voids_placed}, {"steps", solver_->counter()},
        {"wall_s", wall_before_ + watch_.elapsed()}, {"peak_load_N", rec.r.peak_load_N},
        {"peak_stress_Pa", rec.r.peak_stress_Pa}, {"displacement_at_peak_m", rec.r.displacement_at_peak_m},
        {"broken_beams", s.broken_beams}, {"young_modulus_Pa", rec.r.young_modulus_Pa},
        {"final_displacement_m", s.platen_displacement}, {"stop_reason", rec.r.stop_reason}, {"status", status},
        {"stage", "simulation"},
        {"fractal_dimension_at_peak", rec.fractal_at_peak.D}, {"fractal_r2_at_peak", rec.fractal_at_peak.r2},
        {"fractal_dimension_final", rec.fractal_final.D}, {"fractal_r2_final", rec.fractal_final.r2},
        {"fractal_eps_min_m_at_peak", rec.fractal_at_peak.eps_min}, {"fractal_eps_max_m_at_peak", rec.fractal_at_peak.eps_max},
        {"fractal_sizes_at_peak", rec.fractal_at_peak.sizes}, {"fractal_eps_min_m_final", rec.fractal_final.eps_min},
        {"fractal_eps_max_m_final", rec.fractal_final.eps_max}, {"fractal_sizes_final", rec.fractal_final.sizes},
        {"provenance", who_},
    };
    solver_->summary(rec, j);
    j["stage_wall_s"]["checkpoint"] = checkpoint_s_;
    if (rec.vtk) j["stage_wall_s"]["vtk"] = rec.vtk_s;
    if (!j.contains("particles_by_type")) j.update(mesostructure_summary(m, s));
    return j;
  }

  void summary(const RunRecord& rec, const std::string& status) { write_summary(dir_ + "/summary.json", summary_json(rec, status)); }

  // at the top of the loop, between steps: everything the next step and every later output need
  void checkpoint(RunRecord& rec) {
    if (solver_->counter() == last_checkpoint_at_) return;  // this very state is on disk already
    const auto t0 = watch_.elapsed();
    ByteWriter w;
    const OutputOffsets at = rec.out->offsets();
    for (uint64_t v : {at.curve, at.cracks, at.fractal, at.fractal_boxes, at.index, at.energy, at.events}) w.put(v);
    w.put(at.snapshots);
    for (uint64_t h : at.hash) w.put(h);
    w.put_vector(at.snapshot_hash);
    w.put(at.model_hash);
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
  bool images_only_ = false;          // --resume of a run whose images were being drawn
  nlohmann::json finished_summary_;   // its summary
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
  // Ctrl-C and SIGTERM are a clean stop from the first moment: during the build, the steps and
  // the images alike
  const StopSignals signals;
  try {
    Run run(c, o);
    return run.go();
  } catch (const InterruptedBeforeOutputs&) {
    std::fprintf(stderr, "bp2d %s: interrupted while the specimen was built; nothing written\n", c.name.c_str());
    RunResult r;
    r.status = "interrupted";
    r.stop_reason = "a signal while the specimen was built";
    return r;
  }
}

}  // namespace bp2d
