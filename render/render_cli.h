// SPDX-License-Identifier: MIT
// bp2d render OUTDIR [--frames N] [--at d1,d2,...] [--video] [--width W] [--height H]
//                    [--magnify M] [--crack-colour mode|stage|type] [--full-velocity] [--no-velocity]
//                    [--fps F] [--quiet]
#pragma once

namespace bp2d {

// argv as main() got it, with argv[1] == "render" (argv starting at "render" works too).
// Returns the exit code: 0 done, 2 bad arguments or not a run folder (one line "bp2d: error:
// ..." on stderr), 1 a file could not be read or written.
int render_main(int argc, const char* const* argv);

}  // namespace bp2d
