// SPDX-License-Identifier: MIT
// bp2d calibrate CASE.json [--target-modulus E] --target-strength S [--target-fractal D] [--target-ratio ft/fc]
// Inverse analysis on real runs, every material scaled by common factors (their ratios kept): the
// beams' E until the simulated initial modulus matches, Eq. 7's eta and xi scaled together until
// the simulated failure peak matches, both within 2 %; with --target-fractal, xi/eta too, until
// the box-counting dimension of the cracks at the peak matches.
#pragma once

namespace bp2d {

int calibrate_main(int argc, const char* const* argv);

}  // namespace bp2d
