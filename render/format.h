// SPDX-License-Identifier: MIT
// Number formatting for labels (locale-independent, no exponents in the usual ranges).
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace bp2d::render {

inline std::string fixed(double v, int decimals) {
  char b[64];
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0;  // no "-0.000"
  std::snprintf(b, sizeof b, "%.*f", std::clamp(decimals, 0, 12), v);
  return b;
}

// `digits` significant digits
inline std::string sig(double v, int digits = 4) {
  if (v == 0 || !std::isfinite(v)) return fixed(v, 0);
  const int mag = static_cast<int>(std::floor(std::log10(std::abs(v))));
  return fixed(v, std::max(0, digits - 1 - mag));
}

// shortest of up to `digits` significant digits: 20, 2.5, 0.001
inline std::string general(double v, int digits = 4) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

// decimals to show a displacement of the order of ref_m in millimetres to three figures
inline int mm_decimals(double ref_m) {
  const double ref = std::abs(ref_m) * 1e3;
  if (!(ref > 0) || !std::isfinite(ref)) return 3;
  // clamped before the cast: a damaged file's 1e308 must not overflow the int
  return static_cast<int>(std::clamp(2 - std::floor(std::log10(ref)), 0.0, 6.0));
}
inline std::string mm(double metres, int decimals) { return fixed(metres * 1e3, decimals) + " mm"; }
// four significant digits, but never more than three decimals (a load of a few mN reads 0.000 kN,
// not a string of zeros that overflows the frame's header)
inline std::string kN(double newtons) {
  const double v = newtons / 1e3;
  return (std::abs(v) < 1 ? fixed(v, 3) : sig(v, 4)) + " kN";
}

// speed with a unit that keeps the number readable
inline std::string speed(double v) {
  const double a = std::abs(v);
  if (a >= 1) return sig(v, 3) + " m/s";
  if (a >= 1e-3) return sig(v * 1e3, 3) + " mm/s";
  return sig(v * 1e6, 3) + " \u00b5m/s";
}

// (a), (b), ... (z), then (27), (28), ...
inline std::string stage_tag(int k) {
  std::string s = "(";
  if (k < 26)
    s.push_back(static_cast<char>('a' + k));
  else
    s.append(std::to_string(k + 1));
  s.push_back(')');
  return s;
}

}  // namespace bp2d::render
