// SPDX-License-Identifier: MIT
#include "engine/core/text.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace bp2d {

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

std::string human_duration(double s) {
  char buf[64];
  if (!std::isfinite(s) || s < 0) return "unknown";
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%.0fh%02.0fm", std::floor(s / 3600), std::floor(std::fmod(s, 3600) / 60));
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%.0fm%02.0fs", std::floor(s / 60), std::floor(std::fmod(s, 60)));
  else std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

}  // namespace bp2d
