// SPDX-License-Identifier: MIT
// Readers for the files a bp2d run writes (docs/outputs.md). Of the engine only the binary files'
// layout (engine/io/run_format.h).
#pragma once

#include <cmath>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/run_format.h"

namespace bp2d::render {

// a file that is missing, truncated or not what its name says; what() names the file (and the
// line, "path:line: what", for a CSV file)
struct RunFileError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// model.bin and snapshots/snap_NNNN.bin, as engine/io/run_format.h defines them
using RunModel = run_format::ModelFile;
using RunSnapshot = run_format::SnapshotFile;

// a row of snapshots/index.csv
struct SnapshotEntry {
  int index = 0;
  int64_t step = 0;
  double time = 0, displacement = 0, load = 0;
  int64_t broken_beams = 0;
  std::string file;  // relative to the run folder
};

// a row of curve.csv
struct CurveRow {
  int64_t step = 0;
  double time = 0, displacement = 0, load = 0, stress = 0;
  int64_t broken_beams = 0;
  double kinetic_energy = 0;
  double lateral_strain = 0;  // biaxial: the side walls' inward travel over the width (0 without the column)
};

// a row of cracks.csv
struct CrackRow {
  int64_t step = 0;
  double time = 0, displacement = 0;
  int32_t beam = -1, i = -1, j = -1;
  double x = 0, y = 0;
  std::string type, mode;
  double sigma = 0;
};

// a row of fractal_boxes.csv
struct BoxCountRow {
  std::string stage;  // a snapshot's number, or "peak"
  double displacement = 0, eps = 0, boxes = 0;  // [m], box size [m], boxes holding crack
};

// a row of events.csv (acoustic-emission events); a magnitude absent from the file (an older
// run) is NaN
struct EventRow {
  int64_t id = 0, step = 0;
  double time = 0, x = 0, y = 0;  // [s], centroid [m]
  int64_t breaks = 0;
  double energy = 0, magnitude = NAN, moment = NAN, moment_magnitude = NAN;  // [J], energy M, M0 [N m], Mw
  std::string mode;
};

// The readers refuse a file that is not a regular file (a FIFO, a device), counts over the
// renderer's limits (checked against the file's size before anything is read), enum values out
// of their range (types, beam status), and non-finite geometry. Errors name the file, and the line
// of a CSV file. In a CSV file a last line with no newline (being written, or cut by an
// interrupted run) is skipped, and so is a row with nan or inf in a number a blown-up run
// writes; a field that is not a number, a wrong field count, or a value out of range is an error.
RunModel read_model(const std::string& path);
// checks the counts against the model
RunSnapshot read_snapshot(const std::string& path, const RunModel& m);
std::vector<SnapshotEntry> read_snapshot_index(const std::string& path);
std::vector<CurveRow> read_curve(const std::string& path);
std::vector<CrackRow> read_cracks(const std::string& path);

// The readers of a run folder's own files below (and load_run) read only inside it: a path that
// is absolute, holds "..", or leads through a symbolic link out of the folder is refused.
// fractal_boxes.csv of the run folder; empty when it has none
std::vector<BoxCountRow> read_box_counts(const std::string& run_dir);
// events.csv of the run folder; *missing = true (and empty) when it has none
std::vector<EventRow> read_events(const std::string& run_dir, bool* missing);
// summary.json's "case" (else case.json's "name"), cut to 255 bytes, and case.json's
// loading.lateral_restraint, read as JSON (a file that is not JSON is a RunFileError); empty /
// false when absent
std::string read_case_name(const std::string& run_dir);
bool read_lateral_restraint(const std::string& run_dir);
// loading.test from case.json ("compression" when absent: a run from before the key)
std::string read_test_type(const std::string& run_dir);
// loading.span from case.json [m]; 0 when absent
double read_span(const std::string& run_dir);

}  // namespace bp2d::render

namespace bp2d::render {

// a folder that holds no bp2d run (no model.bin, a model.bin of another kind, no snapshot index)
struct NotARunError : RunFileError {
  using RunFileError::RunFileError;
};

// what the images need from a run folder, read once
struct RunData {
  std::string dir, name;                 // name: the case name, else the folder's name
  RunModel model;
  std::vector<SnapshotEntry> snapshots;  // index.csv order
  std::vector<CurveRow> curve;           // empty without curve.csv
  std::vector<CrackRow> cracks;          // empty without cracks.csv
  bool lateral_restraint = false;
  // loading.test: "tension" draws the grips glued to the end rows, the top one moving up
  std::string test = "compression";
  // bending: the support particles (pin, roller) and the loading point's, from case.json's
  // loading.span as the engine picks them (engine/setup/lab_tests.cpp); -1 otherwise
  int support_pin = -1, support_roller = -1, load_point = -1;
  std::vector<int64_t> break_step;       // per beam, from cracks.csv; -1 when not listed
  int64_t first_break_step = 0;          // the stage colour ramp runs over these steps
  int64_t last_step = 1;
  double diameter = 0;                   // mean particle diameter [m]
};

// The failure peak of a curve, as the engine finds it (summary.json's failure_peak_*): the
// largest load before the load first falls 10 % below its running maximum with beams broken, on
// the envelope (the platen as far as it has ever been). Index into curve, or -1 when it never
// falls so (then the failure peak is the largest load, largest_load_row).
int failure_peak_row(const std::vector<CurveRow>& curve);
// the row of the largest load (the first of equal ones); -1 for an empty curve
int largest_load_row(const std::vector<CurveRow>& curve);

// throws NotARunError, or RunFileError for a damaged file; warnings (no curve.csv) go to stderr
RunData load_run(const std::string& dir);
// snapshot k of run.snapshots
RunSnapshot load_snapshot(const RunData& run, size_t k);

}  // namespace bp2d::render
