// SPDX-License-Identifier: MIT
// Imported packings (specimen.packing {"file": ...}): one disc per row of a CSV file, columns
// x, y, r [m] and optionally phase (matrix, reinforcing, void) and tag (an integer), in the
// specimen frame. Beams by the random packing's rule (engine/setup/packing.h: the regular
// triangulation's edges whose gap is within bond_gap (r_i + r_j)). `bp2d export-packing` writes a
// built specimen (a run folder's model.bin) the same way, so that a packing round-trips.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace bp2d {

enum class DiscPhase : uint8_t { matrix = 0, reinforcing = 1, void_ = 2 };

struct ImportedPacking {
  std::string file;                // as given (case.json: as resolved)
  double overlap_tolerance = 1e-6; // largest overlap accepted between two discs, over r_i + r_j [-]
  std::vector<double> x, y, r;     // [m]
  std::vector<DiscPhase> phase;
  std::vector<int32_t> tag;        // empty: no tag column
  bool operator==(const ImportedPacking&) const = default;
};

// Reads the file; throws CaseError naming `key` and the row (1-based line number) of a bad row.
void read_packing_file(const std::string& path, const std::string& key, ImportedPacking& p);
// The same from text (tests).
void parse_packing_csv(const std::string& text, const std::string& key, ImportedPacking& p);
// Refuses two discs overlapping by more than the tolerance (CaseError naming both rows).
void check_packing_overlaps(const ImportedPacking& p, const std::string& key);

// `bp2d export-packing OUTDIR discs.csv`: the particles of OUTDIR/model.bin in the specimen frame
// (OUTDIR/case.json's origin taken off), x, y, r, phase, with every digit (%.17g). Returns the
// exit code; errors on stderr, one line.
int export_packing_main(int argc, const char* const* argv);

}  // namespace bp2d
