// SPDX-License-Identifier: MIT
// The run object both solvers share (engine/run/run.cpp): it sets up the output folder, asks its
// solver for one step at a time, checks the stop conditions that are not the physics' (a
// signal, solver.max_wall_s), writes checkpoints and summary.json, and resumes from a
// checkpoint. A solver (engine/run/dynamic_run.cpp, engine/run/static_run.cpp) knows only its own
// stepping, its stop conditions and its part of the summary and of the checkpoint; what every
// run records as it goes (curve rows, cracks, snapshots, peaks) is in RunRecord, written once
// (engine/run/run_loop.cpp).
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/run/checkpoint.h"
#include "engine/io/fractal.h"
#include "engine/io/outputs.h"
#include "engine/run/run.h"
#include "engine/io/vtk_output.h"

namespace bp2d {

// What a run has recorded so far, for both solvers; saved whole in every checkpoint.
struct RunRecord {
  const CaseSpec& c;
  const Model& m;
  double area = 0;                          // loaded section [m^2]
  OutputWriter* out = nullptr;
  VtkWriter* vtk = nullptr;                 // output.vtk
  std::vector<double> vtk_times;            // a resumed run's ParaView stages so far
  std::function<void()> refresh_summary;    // after every snapshot: a killed run's summary says how far it got
  RunResult r;                              // peaks, stop reason
  std::string status = "completed";
  std::vector<CurveRow> rows;               // every curve.csv row written
  std::vector<Segment> crack_segments;      // in break order
  std::vector<int64_t> crack_steps;
  int next_snap = 0;                        // the next of output.snapshots stages
  double output_s = 0;                      // wall time spent writing outputs [s]
  double vtk_s = 0;                         // of it, the ParaView files' (this process) [s]
  FractalDimension fractal_at_peak, fractal_final;
  // Snapshots at the load's marks (dynamic solver, output.snapshots > 0), beside the evenly spaced
  // ones, so that the stages around the peak can be drawn (docs/outputs.md "Snapshots at the
  // load's marks"): on the rise one each time a new maximum of the load has a stress past 1.25 x
  // the previous such one's (the first at 0.02 x the smallest tensile_strength; at most
  // kRiseMarks), so that one lies between 0.8 and 1 x any peak past the first; with beams broken,
  // on the envelope, one the first time the load falls 1 %, 10 % and 50 % below its running
  // maximum. A function of the curve rows alone: a resume replays them.
  struct LoadMarks {
    double max = 0, farthest = -1e300, rise_stress = 0;
    int rise = 0;    // rise marks taken
    int drops = 0;   // drop marks taken (0..3)
    // whether row (the next in order) passes a mark
    bool pass(const CurveRow& row, double start_stress);
  };
  static constexpr int kRiseMarks = 20;
  LoadMarks marks;
  double mark_start_stress() const;        // the first rise mark's stress [Pa]
  const State* state = nullptr;             // the solver's, for the snapshots at the marks
  int64_t last_snapshot_step = -1;          // this process's last snapshot

  RunRecord(const CaseSpec& c_, const Model& m_) : c(c_), m(m_), area(m_.nominal_width * m_.thickness) {}
  void write_row(const CurveRow& row);
  void record_breaks(const State& s, const std::vector<BreakEvent>& events);
  FractalDimension fractal_of(int64_t up_to_step) const;
  // whether the next snapshot stage is due at platen travel `displacement` (less `slack`)
  bool snapshot_due(double displacement, double slack) const;
  // a fractal.csv row of the cracks so far, the snapshot, the summary refresh
  void snapshot(const State& s, int64_t cracks_up_to_step);
  void save(ByteWriter& w) const;
  void restore(ByteReader& r);
};

// curve rows field by field (the struct has padding, whose bytes are not the state's)
// `group_values`: CurveRow::groups' length (4 per loaded group; 0 writes what it always has)
void put_rows(ByteWriter& w, const std::vector<CurveRow>& rows, size_t group_values = 0);
std::vector<CurveRow> get_rows(ByteReader& r, size_t group_values = 0);

class RunSolver {
 public:
  virtual ~RunSolver() = default;
  virtual const Model& model() const = 0;
  virtual State& state() = 0;
  virtual uint32_t kind() const = 0;             // CheckpointHeader::solver
  virtual int64_t counter() const = 0;            // steps (dynamic) or beam removals (static) so far
  virtual int stop_check_every() const = 0;       // counter values between checks of the clock and signals
  virtual void report_start() const = 0;          // the opening line
  virtual void start(RunRecord& rec) = 0;         // the first outputs of a fresh run
  // One step; returns the stop reason once the run is to stop ("" to go on) and sets rec.status
  // when it fails (a blow-up).
  virtual std::string advance(RunRecord& rec) = 0;
  virtual void finish(RunRecord& rec) = 0;        // the last state's outputs, the peak's fractal
  virtual void summary(const RunRecord& rec, nlohmann::json& j) const = 0;
  virtual void report_end(const RunRecord& rec, double wall_s) const = 0;
  virtual void save(ByteWriter& w) const = 0;
  virtual void restore(ByteReader& r) = 0;
  // the outputs expected, for the free-space check [bytes]
  virtual double output_bytes() const = 0;
};

std::unique_ptr<RunSolver> make_dynamic_solver(const CaseSpec& c, const RunOptions& o);
std::unique_ptr<RunSolver> make_static_solver(const CaseSpec& c, const RunOptions& o);

}  // namespace bp2d
