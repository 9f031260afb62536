// SPDX-License-Identifier: MIT
// ParaView output (output.vtk): at every snapshot stage a VTK XML PolyData file
// vtk/state_NNNN.vtp (binary, appended, zlib-compressed), and vtk/states.pvd, the collection
// that lists them with their times so ParaView plays the history. docs/outputs.md has the
// arrays; docs/usage.md "ParaView" says how to look at them.
//
// One PolyData per stage holds every element, told apart by the cell array `element`:
// particles are vertices (0), intact beams lines between their particles (1), broken beams
// their cracks, a line across the beam at its midpoint (2), platens and side walls rectangles
// (3). Cells come in that order (VTK's verts, lines, polys).
//
// The writer is bp2d's own, some 200 lines, not Debian's libvtk9-dev: that package pulls in
// some hundreds of MB of headers and libraries (Qt among them) for one file format, where the
// format itself is a documented XML head over zlib blocks. docs/outputs.md compares its files
// with those VTK's own vtkXMLPolyDataWriter writes of the same data.
#pragma once

#include <string>
#include <vector>

#include "engine/setup/case.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

class RunFolder;

class VtkWriter {
 public:
  // Creates dir/vtk. `time_of_stage`: the stage's time in the collection: the time [s] for
  // the dynamic solver, the platen displacement [m] for the static one (whose stages have no time).
  // Every file is journaled in `folder` (engine/run/run_folder.h) before it is created.
  VtkWriter(RunFolder& folder, const CaseSpec& c, const Model& m);
  // A resumed run: the stages written before the checkpoint (their times); later files removed.
  VtkWriter(RunFolder& folder, const CaseSpec& c, const Model& m, std::vector<double> stage_times);
  // Writes the next stage. Throws OutputError naming the file on a failed write.
  void stage(const State& s);
  const std::vector<double>& stage_times() const { return times_; }

 private:
  void write_collection() const;
  RunFolder& folder_;
  std::string dir_;
  const CaseSpec& c_;
  const Model& m_;
  std::vector<double> times_;
};

}  // namespace bp2d
