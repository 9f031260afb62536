// SPDX-License-Identifier: MIT
// The vector-lane loops of the beam and integration stages (engine/step/beams.cpp,
// engine/step/integrator.cpp) are built twice: for AVX2 and for the x86-64 baseline (SSE2). The two
// give the same bits (IEEE operations round the same in any lane width; -ffp-contract=off, so
// no FMA), and the AVX2 one runs where the processor has it. A test forces the baseline to
// check that a machine without AVX2 writes the same bytes.
#pragma once

namespace bp2d {

bool lanes_use_avx2();                 // the processor has AVX2 and the baseline is not forced
void force_baseline_lanes(bool force);  // tests: run the baseline build on this machine

}  // namespace bp2d
