// SPDX-License-Identifier: MIT
// What every run does around its solver, one header a concept: the exit codes, Ctrl-C and
// SIGTERM, the stop conditions, the step estimate, the provenance. This header only gathers
// them for engine/run/run.cpp (being split); new code includes the one it needs.
#pragma once

#include "engine/run/exit_codes.h"
#include "engine/run/provenance.h"
#include "engine/run/step_estimate.h"
#include "engine/run/stop_signals.h"
#include "engine/run/stopwatch.h"
