// SPDX-License-Identifier: MIT
#include "tools/calibrate.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/case.h"
#include "engine/run.h"

namespace bp2d {
namespace {

using json = nlohmann::json;

const char* kUsage =
    "usage: bp2d calibrate CASE.json --target-modulus E --target-strength S [--target-ratio ft/fc]\n"
    "                      [--out DIR] [--tolerance 0.02] [--max-runs 30]\n"
    "Adjusts the beams' E (with G/E kept) until the initial modulus of stress against platen strain\n"
    "matches E [Pa], then Eq. 7's eta and xi by one factor (their ratio kept) until the peak stress\n"
    "matches S [Pa]; with\n"
    "--target-ratio the compressive strength is set to tensile_strength / ratio first. Writes the\n"
    "calibrated case to DIR/calibrated.json (default out/<name>_calibration/).\n";

struct Calibrator {
  json base;
  std::string dir;
  int runs = 0;
  double wall = 0;

  double xi_over_eta = 1;
  double max_displacement = 0;  // of the case as given [m]

  // One real run of the case with the given beam E and eta = k (xi = k x xi/eta); returns
  // (E0, peak stress).
  std::pair<double, double> run(double E, double G, double k, bool failure) {
    json j = base;
    for (const char* t : {"matrix", "reinforcing", "bond"}) {
      if (!j["materials"].contains(t) && std::string(t) != "matrix") continue;
      j["materials"][t]["E"] = E;
      j["materials"][t]["G"] = G;
      j["materials"][t]["eta"] = k;
      j["materials"][t]["xi"] = k * xi_over_eta;
    }
    j["failure"]["enabled"] = failure;
    j["output"]["snapshots"] = 0;
    j["output"]["frames"] = 0;
    j["output"]["video"] = false;
    if (!failure) {
      // the initial modulus needs only the elastic start: a tenth of the run, enough rows to fit
      j["loading"]["max_displacement"] = 0.1 * max_displacement;
    }
    const CaseSpec spec = parse_case(j);
    RunOptions o;
    o.quiet = true;
    o.out_dir = dir + "/run";
    o.overwrite = true;  // each trial replaces the last
    const auto t0 = std::chrono::steady_clock::now();
    RunResult r = run_case(spec, o);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++runs;
    // with failure off the fit runs over 10-50 % of the last stress: the elastic start
    return {r.young_modulus_Pa, r.peak_stress_Pa};
  }
};

// A finite number, the whole argument: "1e400", "nan", "inf", "2x" and "" are refused.
bool parse_double(const char* s, double& out) {
  char* end = nullptr;
  out = std::strtod(s, &end);
  return end && end != s && *end == 0 && std::isfinite(out);
}

// One flag's number: its range and an example for the message.
struct NumberFlag {
  const char* name;
  double* value;
  double lo, hi;  // lo excluded, hi included
  bool integer;
  const char* range;  // as the message says it
  const char* example;
};

}  // namespace

int calibrate_main(int argc, const char* const* argv) {
  auto bad = [](const std::string& msg) {
    std::fprintf(stderr, "bp2d: error: %s\n", CaseError(msg).what());  // one line, whatever it quotes
    return 2;
  };
  std::string case_path, out_dir;
  double target_E = 0, target_S = 0, ratio = 0, tol = 0.02, max_runs = 30;
  const NumberFlag flags[] = {
      {"--target-modulus", &target_E, 0, INFINITY, false, "a number > 0 [Pa]", "12.8e9"},
      {"--target-strength", &target_S, 0, INFINITY, false, "a number > 0 [Pa]", "30e6"},
      {"--target-ratio", &ratio, 0, INFINITY, false, "a number > 0", "0.124"},
      {"--tolerance", &tol, 0, 0.5, false, "a number > 0 and <= 0.5", "0.02"},
      {"--max-runs", &max_runs, 0, 1000, true, "a whole number from 1 to 1000", "30"},
  };
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    const NumberFlag* flag = nullptr;
    for (const NumberFlag& f : flags)
      if (arg == f.name) flag = &f;
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (flag) {
      double v = 0;
      const std::string wanted = arg + " needs " + flag->range + ", e.g. " + arg + " " + flag->example;
      if (a + 1 >= argc) return bad(wanted);
      const std::string text = argv[++a];
      if (!parse_double(text.c_str(), v) || !(v > flag->lo && v <= flag->hi) || !std::isnormal(v) ||
          (flag->integer && std::floor(v) != v))
        return bad(wanted + "; got " + clip(text));
      *flag->value = v;
    } else if (arg == "--out") {
      if (a + 1 >= argc || argv[a + 1][0] == 0) return bad("--out needs a folder, e.g. --out out/cal");
      out_dir = argv[++a];
    } else if (!arg.empty() && arg[0] != '-' && case_path.empty()) {
      case_path = arg;
    } else {
      return bad("calibrate: unexpected argument " + clip(arg) + "; see bp2d calibrate --help");
    }
  }
  if (case_path.empty() || target_E <= 0 || target_S <= 0)
    return bad("calibrate needs CASE.json, --target-modulus E > 0 and --target-strength S > 0 [Pa]");
  try {
    Calibrator c;
    c.base = read_json_file(case_path);
    const CaseSpec spec0 = parse_case(c.base);  // validates the case before any run
    c.max_displacement = spec0.loading.max_displacement;
    c.dir = out_dir.empty() ? "out/" + spec0.name + "_calibration" : out_dir;
    // the folder is checked and made before the first run: a file in its place is bad input,
    // not an exception half-way through
    {
      namespace fs = std::filesystem;
      std::error_code ec;
      if (fs::exists(c.dir, ec) && !fs::is_directory(c.dir, ec))
        throw CaseError("--out: " + c.dir + " exists and is not a folder; give a folder");
      fs::create_directories(c.dir, ec);
      if (ec || !fs::is_directory(c.dir)) throw CaseError("--out: cannot make the folder " + c.dir + " (" + ec.message() + "); give another");
    }
    if (!c.base.contains("materials")) c.base["materials"] = json::object();
    if (!c.base["materials"].contains("matrix")) c.base["materials"]["matrix"] = json::object();
    const Material& m0 = spec0.materials[0];
    if (ratio > 0) {
      for (auto& [type, mat] : c.base["materials"].items())
        mat["compressive_strength"] = spec0.materials[0].tensile_strength / ratio;
      std::fprintf(stderr, "calibrate: compressive strength set to %.4g Pa (ft/fc = %.4g)\n",
                   m0.tensile_strength / ratio, ratio);
    }
    const double g_over_e = m0.G / m0.E;
    c.xi_over_eta = m0.xi / m0.eta;

    // 1. modulus: the lattice alone is linear in the beams' E (the closed form), but the platen
    //    contacts in series are not: a proportional first step, then secant steps on E0(E)
    double E = m0.E, k = m0.eta;
    double E0 = c.run(E, g_over_e * E, k, false).first;
    if (!(E0 > 0)) throw CaseError("--target-modulus: the case's run gives no initial modulus; check the case runs (bp2d CASE.json)");
    std::fprintf(stderr, "calibrate: run %2d  E = %.4g Pa -> initial modulus %.4g Pa (target %.4g)\n", c.runs, E, E0,
                 target_E);
    double E_prev = E, E0_prev = E0;
    E = E * target_E / E0;  // first guess: proportional
    while (c.runs < max_runs) {
      E0 = c.run(E, g_over_e * E, k, false).first;
      std::fprintf(stderr, "calibrate: run %2d  E = %.4g Pa -> initial modulus %.4g Pa (%.2f%% off)\n", c.runs, E, E0,
                   100 * (E0 / target_E - 1));
      if (std::abs(E0 / target_E - 1) <= tol / 2) break;
      const double slope = (E0 - E0_prev) / (E - E_prev);
      E_prev = E, E0_prev = E0;
      E = slope > 0 ? E + (target_E - E0) / slope : E * target_E / E0;
      if (!(E > 0)) throw CaseError("--target-modulus: not reachable: the platen contacts' compliance caps the modulus");
    }

    // 2. strength: the peak falls with k (measured ~ k^-1.1 near Table 1); secant on log S(log k)
    auto [E0k, S] = c.run(E, g_over_e * E, k, true);
    std::fprintf(stderr, "calibrate: run %2d  eta = %.4g, xi = %.4g -> peak %.4g Pa (%.2f%% off)\n", c.runs, k, k * c.xi_over_eta, S,
                 100 * (S / target_S - 1));
    double k_prev = k, S_prev = S;
    k = k * S / target_S;
    while (std::abs(S / target_S - 1) > tol / 2 && c.runs < max_runs) {
      std::tie(E0k, S) = c.run(E, g_over_e * E, k, true);
      std::fprintf(stderr, "calibrate: run %2d  eta = %.4g, xi = %.4g -> peak %.4g Pa (%.2f%% off)\n", c.runs, k, k * c.xi_over_eta, S,
                   100 * (S / target_S - 1));
      if (std::abs(S / target_S - 1) <= tol / 2) break;
      const double a = (std::log(S) - std::log(S_prev)) / (std::log(k) - std::log(k_prev));
      k_prev = k, S_prev = S;
      // the peak of a brittle lattice is not smooth in k: fall back to proportional steps when
      // the local slope is not a falling one
      k = (std::isfinite(a) && a < -0.2) ? k * std::pow(target_S / S, 1.0 / a) : k * S / target_S;
      if (!(k > 0)) throw CaseError("--target-strength: no factor k reaches it");
    }
    const bool ok_E = std::abs(E0k / target_E - 1) <= tol, ok_S = std::abs(S / target_S - 1) <= tol;

    json out = c.base;
    for (auto& [type, mat] : out["materials"].items()) {
      mat["E"] = E;
      mat["G"] = g_over_e * E;
      mat["eta"] = k;
      mat["xi"] = k * c.xi_over_eta;
    }
    out["$comment"] = "calibrated by bp2d calibrate: initial modulus " + std::to_string(E0k) + " Pa, peak " +
                      std::to_string(S) + " Pa";
    const std::string path = c.dir + "/calibrated.json";
    std::ofstream file(path);
    file << out.dump(2) << '\n';
    if (!file.flush()) {
      std::fprintf(stderr, "bp2d: error: cannot write %s\n", CaseError(path).what());
      return 1;
    }
    std::fprintf(stderr,
                 "calibrate: %s after %d runs, %.1f s: E = %.4g Pa, G = %.4g Pa, eta = %.4g, xi = %.4g; initial modulus %.4g Pa "
                 "(%.2f%%), peak %.4g Pa (%.2f%%); wrote %s\n",
                 ok_E && ok_S ? "matched" : "NOT matched", c.runs, c.wall, E, g_over_e * E, k, k * c.xi_over_eta, E0k,
                 100 * (E0k / target_E - 1), S, 100 * (S / target_S - 1), path.c_str());
    return ok_E && ok_S ? 0 : 1;
  } catch (const CaseError& e) {
    std::fprintf(stderr, "bp2d: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {  // a run that failed in a way not its input's fault: never abort
    std::fprintf(stderr, "bp2d: error: calibrate: %s\n", CaseError(e.what()).what());
    return 1;
  }
}

}  // namespace bp2d
