// SPDX-License-Identifier: MIT
// Numbers and times in the messages bp2d prints (errors, the progress lines), written one way.
#pragma once

#include <string>

namespace bp2d {

// x as std::ostream writes it by default (6 significant digits): "0.0005", "2.6e+08"
std::string fmt(double x);

// A duration for people: "1h05m" from an hour, "2m07s" from a minute, "12.3s" below; "unknown"
// for a negative (not yet known) or non-finite one. The run's estimate and the sweep's time left.
std::string human_duration(double seconds);

}  // namespace bp2d
