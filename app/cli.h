// SPDX-License-Identifier: MIT
// bp2d's command line: bp2d CASE.json [--out DIR] [--set key.path=value ...] [--quiet] [--force]
#pragma once

namespace bp2d {

// Returns the process exit code: 0 done (also when interrupted), 1 run failed, 2 bad input.
int cli_main(int argc, const char* const* argv);

}  // namespace bp2d
