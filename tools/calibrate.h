// SPDX-License-Identifier: MIT
// bp2d calibrate CASE.json --target-modulus E --target-strength S [--target-ratio ft/fc]
// Inverse analysis on real runs: the beams' E until the simulated initial modulus matches, then
// Eq. 7's eta and xi scaled together until the simulated peak stress matches, both within 2 %.
#pragma once

namespace bp2d {

int calibrate_main(int argc, const char* const* argv);

}  // namespace bp2d
