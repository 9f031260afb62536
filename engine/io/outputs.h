// SPDX-License-Identifier: MIT
// Output files of a run, streamed and flushed as the run goes, so an interrupted or failed run
// keeps everything it wrote. Every write is checked: a full disk or a file size limit throws
// OutputError naming the file, never a run that says `completed` over cut files. Layout of the
// files: docs/outputs.md.
#pragma once

#include <array>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "engine/step/energy.h"
#include "engine/io/events.h"
#include "engine/step/failure.h"
#include "engine/io/fractal.h"
#include "engine/io/hashed_file.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

struct CurveRow {
  int64_t step;
  double time_s, displacement_m, load_N, stress_Pa;
  int broken_beams;
  double kinetic_energy_J;
  EnergyRow energy{};  // energy.csv's row (dynamic runs)
  double cmod_m = NAN;  // bending: the crack mouth opening, curve.csv's last column [m]
  // biaxial: the side walls' mean stress [Pa] and the lateral strain, curve.csv's last columns
  double lateral_stress_Pa = NAN, lateral_strain = NAN;
  std::vector<double> groups{};  // loading.groups: per loaded group fx, fy [N], ux, uy [m] (GroupLoads::values)
  // failure.law "cohesive": curve.csv's last columns (with_damage)
  bool damage = false;
  int beams_damaged = 0, beams_softened = 0;  // intact beams with D > 0, with D >= 0.5
  int beams_damaged_shear = 0;  // of the damaged, those whose damage is mostly mode II (removed_in_shear's rule)
  double damage_I_J = 0, damage_II_J = 0;     // the damage's dissipation so far in mode I, mode II [J]
};

// failure.law "cohesive": the row's damage columns from the state (nothing with Eq. 7)
void with_damage(const State& s, CurveRow& row);

// a write that failed: what() is "<file>: <reason>"
struct OutputError : std::runtime_error {
  OutputError(const std::string& file, int err);
};

class RunFolder;

// Where each streamed file ends: a checkpoint keeps these, and a resumed run cuts each file
// back to them (what a killed run wrote after its checkpoint is written again, the same). The
// hashes tell a resume that the bytes before each offset, the snapshots and model.bin are still
// the ones the run wrote.
struct OutputOffsets {
  uint64_t curve = 0, cracks = 0, fractal = 0, fractal_boxes = 0, index = 0, energy = 0, events = 0;
  int32_t snapshots = 0;
  std::array<uint64_t, 7> hash{};      // FNV-1a of each streamed file up to its offset, in the order above
  std::vector<uint64_t> snapshot_hash;  // of each whole snapshot file
  uint64_t model_hash = 0;              // of model.bin
};

class OutputWriter {
 public:
  // Creates snapshots/ in the run folder (made by RunFolder, which journals every file this
  // writer creates) and opens curve.csv, energy.csv, events.csv, cracks.csv, fractal.csv,
  // fractal_boxes.csv, snapshots/index.csv; writes model.bin.
  OutputWriter(RunFolder& folder, const Model& m);
  // Reopens a run's files cut back to `at`, removes the snapshots from `at.snapshots` on, and
  // writes model.bin again when it is missing or not the run's (it is made from `m`, the same
  // bytes). Check resume_problem first: this cuts the files.
  OutputWriter(RunFolder& folder, const OutputOffsets& at, const Model& m);
  // Why the files of `dir` cannot be cut back to `at` (one missing, shorter, or with other bytes
  // before its offset; a snapshot missing or changed: changed since), or empty if they can;
  // touches nothing.
  static std::string resume_problem(const std::string& dir, const OutputOffsets& at);
  OutputOffsets offsets();
  // a curve.csv row, and its energy.csv row if it has one
  void curve(const CurveRow& r);
  void cracks(const Model& m, const State& s, const std::vector<BreakEvent>& events);
  // one events.csv row (engine/io/events.h)
  void event(const AeEvent& e);
  void snapshot(const Model& m, const State& s);
  // one fractal.csv row and the box counts behind it in fractal_boxes.csv; stage is the
  // snapshot index, or "peak" for the crack pattern at the peak load
  void fractal(double displacement, double load, const std::string& stage, const FractalDimension& f);
  // Written whole to a temporary file, then renamed over summary.json.
  void summary(const nlohmann::json& j);
  void write_json(const std::string& name, const nlohmann::json& j);
  const std::string& dir() const { return dir_; }
  int snapshots_written() const { return snapshots_; }
  // flushes and closes every streamed file, checked (the run's end: the manifest hashes them next)
  void close_checked();
  bool rewrote_model = false;  // a resume found model.bin missing or changed and wrote it again

 private:
  std::array<HashedFile*, 7> streamed();  // in the order of OutputOffsets (and its hash)
  RunFolder& folder_;
  std::string dir_;
  HashedFile curve_, cracks_, index_, fractal_, fractal_boxes_, energy_, events_;
  int snapshots_ = 0;
  std::vector<uint64_t> snapshot_hash_;
  uint64_t model_hash_ = 0;
};

// model.bin; returns its FNV-1a
uint64_t write_model_file(const std::string& path, const Model& m);
// Written whole to path.tmp, checked, then renamed over path: a reader sees the old or the new.
void write_json_atomic(const std::string& path, const nlohmann::json& j);
// summary.json: atomically where it can (fsynced once it is final: a status other than running or
// rendering, engine/io/write_atomic.h); on a full disk rewritten in place, since the blocks of
// the file already there still take what fits in them (a few KB in a 4 KB block) where a new
// file gets none, so a run that failed on a full disk can still say so.
void write_summary(const std::string& path, const nlohmann::json& j);

}  // namespace bp2d
