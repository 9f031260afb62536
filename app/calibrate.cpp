// SPDX-License-Identifier: MIT
#include "app/calibrate.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/run/run.h"
#include "engine/run/run_control.h"

namespace bp2d {
namespace {

using json = nlohmann::json;

const char* kUsage =
    "usage: bp2d calibrate CASE.json [--target-modulus E [--modulus apparent|interior]] --target-strength S\n"
    "                      [--target-fractal D]\n"
    "                      [--target-tensile FT [--tension-case FILE] [--tensile-knob xi-eta|bond]\n"
    "                      [--tensile-tolerance 0.05]] [--target-ratio ft/fc] [--seeds N] [--out DIR]\n"
    "                      [--tolerance 0.02] [--fractal-tolerance 0.05] [--max-runs R]\n"
    "Inverse analysis on real runs. Every material (matrix, reinforcing, bond) is scaled by common\n"
    "factors: the ratios between the materials and each one's own G/E and xi/eta are kept.\n"
    "  --target-modulus E      the beams' E and G by one factor until the initial modulus matches E [Pa]\n"
    "                          (E is left as given without it)\n"
    "  --modulus M             which modulus --target-modulus fits: apparent (default; stress against\n"
    "                          the platen strain, summary.json's apparent_modulus_Pa = young_modulus_Pa,\n"
    "                          the platen contacts in series with the lattice) or interior (against the\n"
    "                          strain between gauge lines a quarter height in from the platens,\n"
    "                          interior_modulus_Pa: the lattice's own, as a laboratory strain gauge)\n"
    "  --target-strength S     Eq. 7's eta and xi by one factor k until the failure peak matches S [Pa]\n"
    "  --target-fractal D      with --target-strength, a second knob: xi/eta (every material's xi by\n"
    "                          one factor), an outer secant/bisection on xi/eta for summary.json's\n"
    "                          fractal_dimension_at_peak around the inner fit of k for the peak\n"
    "  --target-tensile FT     with --target-strength, fit on two tests: the case's peak (compression)\n"
    "                          to S and the same materials' direct-tension peak to FT [Pa], by an outer\n"
    "                          secant/bisection on a second knob around the inner fit of k for S\n"
    "  --tension-case FILE     the direct-tension specimen: FILE with its materials replaced by the\n"
    "                          case's (default: the case itself with loading.test = tension, its loading\n"
    "                          replaced by a pull to 0.25 % strain at the case's velocity, ramped over\n"
    "                          0.1 ms, e.g. cases/tension.json)\n"
    "  --tensile-knob K        the second knob: xi-eta (default; every material's xi/eta by one factor,\n"
    "                          the homogeneous lattice's ft/fc follows it) or bond (the bond beams'\n"
    "                          strengths by one factor: the ITZ of a meso-structure, materials.bond)\n"
    "  --tensile-tolerance T   relative, for FT (default 0.05: the tension peak is noisier over seeds)\n"
    "  --target-ratio ft/fc    the beams' compressive strengths set first, the matrix's to\n"
    "                          tensile_strength / ratio, the others' by the same factor (a beam-level\n"
    "                          ratio, not the specimens' ft/fc: for that give --target-tensile)\n"
    "  --seeds N               each evaluation is the mean over the case's seed and the N-1 next ones\n"
    "                          (default 1); the spread over them is reported (D is noisy across seeds)\n"
    "  --tolerance T           relative, for the modulus and the peak (default 0.02)\n"
    "  --fractal-tolerance T   absolute, for D (default 0.05)\n"
    "  --max-runs R            no new fitting step past R runs in all (each fit makes its first\n"
    "                          evaluation regardless; default 30, 60 with --target-fractal, times N)\n"
    "Writes the calibrated case (the closest point when not matched) to DIR/calibrated.json\n"
    "(default out/<name>_calibration/). Exit 0 when matched, 1 when NOT matched, 2 on bad input.\n";

// An interrupted or failed run ends the calibration with the run's own exit code.
struct RunStopped {
  int code;
  std::string message;
};

// One evaluation: the mean over the seeds, and the spread.
struct Eval {
  double fm = 1, fs = 1, q = 1;  // the knobs: modulus, strength and second (xi/eta or bond) factors
  double E0 = 0, S = 0, D = 0;
  double S_lo = 0, S_hi = 0, D_lo = 0, D_hi = 0;
  double T = 0, T_lo = 0, T_hi = 0;  // the direct-tension peak, when measured (T > 0)
};

struct Calibrator {
  json base;
  std::array<Material, kBeamTypes> mat0;  // every material as the case gives it (inherited ones filled in)
  std::string dir;
  int runs = 0, seeds = 1;
  uint64_t seed0 = 1;
  double wall = 0;
  double max_displacement = 0;  // of the case as given [m]
  bool q_is_bond = false;       // the second knob scales the bond's strengths instead of xi
  bool interior = false;        // --modulus interior: E0 is summary.json's interior_modulus_Pa
  json tension_base;            // --tension-case as read (null: the case itself, pulled)

  // The case with every material scaled: E and G by fm, eta by fs, xi by fs x q (or, with the
  // bond knob, xi by fs and the bond's two strengths by q). A material the file leaves out
  // inherits the matrix's, scaled with it.
  json scaled(double fm, double fs, double q) const {
    json j = base;
    for (int t = 0; t < kBeamTypes; ++t) {
      const std::string key = to_string(static_cast<BeamType>(t));
      if (t > 0 && !j["materials"].contains(key)) continue;
      const Material& m = mat0[t];
      j["materials"][key]["E"] = m.E * fm;
      j["materials"][key]["G"] = m.G * fm;
      if (m.cohesive.enabled) {  // failure.law "cohesive" has no eta, xi: its strengths / fs, its ft / q too
        j["materials"][key]["tensile_strength"] = m.tensile_strength / (fs * (q_is_bond ? 1 : q));
        j["materials"][key]["compressive_strength"] = m.compressive_strength / fs;
        j["materials"][key]["cohesion"] = m.cohesive.cohesion / fs;
      } else {
        j["materials"][key]["eta"] = m.eta * fs;
        j["materials"][key]["xi"] = m.xi * fs * (q_is_bond ? 1 : q);
      }
      if (q_is_bond && t == static_cast<int>(BeamType::bond)) {
        const double f = m.cohesive.enabled ? q / fs : q;
        j["materials"][key]["tensile_strength"] = m.tensile_strength * f;
        j["materials"][key]["compressive_strength"] = m.compressive_strength * f;
        if (m.cohesive.enabled) j["materials"][key]["cohesion"] = m.cohesive.cohesion * f;
      }
    }
    return j;
  }

  // The direct-tension specimen of the scaled case j: --tension-case with j's materials, or j
  // itself pulled between glued end rows to 0.25 % strain (cases/tension.json's 0.15 mm on 60 mm),
  // ramped over 0.1 ms against the start's shock, at the case's speed.
  json tension_case(const json& j) const {
    if (!tension_base.is_null()) {
      json t = tension_base;
      t["materials"] = j["materials"];
      return t;
    }
    json t = j;
    const CaseSpec spec = parse_case(j);
    json l = {{"test", "tension"}, {"velocity", spec.loading.velocity}, {"ramp_time", 1e-4},
              {"max_displacement", 2.5e-3 * spec.specimen.height}};
    if (j.contains("loading") && j["loading"].contains("stop_load_fraction")) l["stop_load_fraction"] = j["loading"]["stop_load_fraction"];
    t["loading"] = l;
    return t;
  }

  // One real run; returns (E0, strength, D): the failure peak where the run has one, else the
  // largest stress, and the crack pattern's box-counting dimension there.
  std::array<double, 3> run_one(json j, bool failure, uint64_t seed, const char* folder = "/run") {
    j["seed"] = seed;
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
    o.out_dir = dir + folder;
    o.overwrite = true;  // each trial replaces the last
    const auto t0 = std::chrono::steady_clock::now();
    RunResult r = run_case(spec, o);
    wall += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ++runs;
    if (r.status != "completed")
      throw RunStopped{exit_code(r.status), "calibrate: run " + std::to_string(runs) + " (seed " + std::to_string(seed) +
                                                ") ended " + r.status + "; its outputs are in " + o.out_dir};
    double S = r.peak_stress_Pa, D = 0, E0 = interior ? 0 : r.young_modulus_Pa;
    std::ifstream in(o.out_dir + "/summary.json");
    const json s = json::parse(in, nullptr, false);
    if (s.is_object()) {
      if (interior && s.contains("interior_modulus_Pa") && s["interior_modulus_Pa"].is_number())
        E0 = s["interior_modulus_Pa"].get<double>();
      if (s.contains("failure_peak_stress_Pa") && s["failure_peak_stress_Pa"].is_number() &&
          s["failure_peak_stress_Pa"].get<double>() > 0)
        S = s["failure_peak_stress_Pa"].get<double>();
      if (s.contains("fractal_dimension_at_peak") && s["fractal_dimension_at_peak"].is_number()) {
        D = s["fractal_dimension_at_peak"].get<double>();
        if (!std::isfinite(D)) D = 0;  // no pattern to measure
      }
    }
    return {E0, S, D};
  }

  // The mean over the seeds (with failure off the fit runs over 10-50 % of the last stress: the
  // elastic start).
  Eval eval(double fm, double fs, double q, bool failure) {
    const json j = scaled(fm, fs, q);
    Eval e{fm, fs, q};
    e.S_lo = e.D_lo = INFINITY;
    e.S_hi = e.D_hi = -INFINITY;
    for (int i = 0; i < seeds; ++i) {
      // seeds stay within the case's 0..INT64_MAX
      const uint64_t s = seed0 <= uint64_t(INT64_MAX) - uint64_t(seeds) ? seed0 + i : seed0 - i;
      const auto [E0, S, D] = run_one(j, failure, s);
      e.E0 += E0 / seeds, e.S += S / seeds, e.D += D / seeds;
      e.S_lo = std::min(e.S_lo, S), e.S_hi = std::max(e.S_hi, S);
      e.D_lo = std::min(e.D_lo, D), e.D_hi = std::max(e.D_hi, D);
    }
    return e;
  }

  // The direct-tension peak at e's knobs, the mean over the same seeds as e's.
  void eval_tension(Eval& e) {
    const json j = tension_case(scaled(e.fm, e.fs, e.q));
    e.T = 0, e.T_lo = INFINITY, e.T_hi = -INFINITY;
    for (int i = 0; i < seeds; ++i) {
      const uint64_t s = seed0 <= uint64_t(INT64_MAX) - uint64_t(seeds) ? seed0 + i : seed0 - i;
      const double T = run_one(j, true, s, "/run_tension")[1];
      e.T += T / seeds, e.T_lo = std::min(e.T_lo, T), e.T_hi = std::max(e.T_hi, T);
    }
  }

  // matrix values, as reported
  double E(const Eval& e) const { return mat0[0].E * e.fm; }
  double eta(const Eval& e) const { return mat0[0].eta * e.fs; }
  double xi_factor(const Eval& e) const { return e.fs * (q_is_bond ? 1 : e.q); }
  double xi(const Eval& e) const { return mat0[0].xi * xi_factor(e); }
};

// "" with one seed, else " [a, b] over N seeds"
std::string spread(const Calibrator& c, double lo, double hi, const char* fmt) {
  if (c.seeds == 1) return "";
  char a[64], b[64];
  std::snprintf(a, sizeof a, fmt, lo);
  std::snprintf(b, sizeof b, fmt, hi);
  return std::string(" [") + a + ", " + b + "] over " + std::to_string(c.seeds) + " seeds";
}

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
  std::string case_path, out_dir, tension_path, knob = "xi-eta", modulus = "apparent";
  double target_E = 0, target_S = 0, target_D = 0, target_T = 0, ratio = 0, tol = 0.02, tol_D = 0.05, tol_T = 0.05,
         max_runs = 0, seeds = 1;
  const NumberFlag flags[] = {
      {"--target-modulus", &target_E, 0, INFINITY, false, "a number > 0 [Pa]", "12.8e9"},
      {"--target-strength", &target_S, 0, INFINITY, false, "a number > 0 [Pa]", "30e6"},
      {"--target-fractal", &target_D, 0, 2, false, "a box-counting dimension > 0 and <= 2", "1.3"},
      {"--target-tensile", &target_T, 0, INFINITY, false, "a number > 0 [Pa]", "3e6"},
      {"--tensile-tolerance", &tol_T, 0, 0.5, false, "a number > 0 and <= 0.5", "0.05"},
      {"--target-ratio", &ratio, 0, INFINITY, false, "a number > 0", "0.124"},
      {"--tolerance", &tol, 0, 0.5, false, "a number > 0 and <= 0.5", "0.02"},
      {"--fractal-tolerance", &tol_D, 0, 1, false, "a number > 0 and <= 1", "0.05"},
      {"--max-runs", &max_runs, 0, 1000, true, "a whole number from 1 to 1000", "30"},
      {"--seeds", &seeds, 0, 100, true, "a whole number from 1 to 100", "3"},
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
    } else if (arg == "--tension-case") {
      if (a + 1 >= argc || argv[a + 1][0] == 0)
        return bad("--tension-case needs a case file, e.g. --tension-case cases/tension.json");
      tension_path = argv[++a];
    } else if (arg == "--tensile-knob") {
      const std::string v = a + 1 < argc ? argv[a + 1] : "";
      if (v != "xi-eta" && v != "bond")
        return bad("--tensile-knob needs xi-eta or bond, e.g. --tensile-knob bond" + (a + 1 < argc ? "; got " + clip(v) : ""));
      knob = argv[++a];
    } else if (arg == "--modulus") {
      const std::string v = a + 1 < argc ? argv[a + 1] : "";
      if (v != "apparent" && v != "interior")
        return bad("--modulus needs apparent or interior, e.g. --modulus interior" + (a + 1 < argc ? "; got " + clip(v) : ""));
      modulus = argv[++a];
    } else if (arg == "--out") {
      if (a + 1 >= argc || argv[a + 1][0] == 0) return bad("--out needs a folder, e.g. --out out/cal");
      out_dir = argv[++a];
    } else if (!arg.empty() && arg[0] != '-' && case_path.empty()) {
      case_path = arg;
    } else {
      return bad("calibrate: unexpected argument " + clip(arg) + "; see bp2d calibrate --help");
    }
  }
  if (case_path.empty() || target_S <= 0)
    return bad("calibrate needs CASE.json and --target-strength S > 0 [Pa] (with --target-modulus E, --target-fractal D "
               "or both); see bp2d calibrate --help");
  const bool fit_E = target_E > 0, fit_D = target_D > 0, fit_T = target_T > 0;
  if (fit_T && fit_D)
    return bad("--target-tensile and --target-fractal both need the second knob; give one of them");
  if (!fit_T && (!tension_path.empty() || knob != "xi-eta"))
    return bad("--tension-case and --tensile-knob go with --target-tensile FT, e.g. --target-tensile 3e6");
  if (!fit_E && modulus != "apparent")
    return bad("--modulus goes with --target-modulus E, e.g. --target-modulus 22e9 --modulus interior");
  if (max_runs == 0) max_runs = (fit_D || fit_T ? 60 : 30) * seeds;
  try {
    Calibrator c;
    c.seeds = static_cast<int>(seeds);
    c.base = read_json_file(case_path);
    CaseSpec spec0 = parse_case(c.base);  // validates the case before any run
    c.q_is_bond = knob == "bond";
    c.interior = modulus == "interior";
    // the two moduli differ by the platens' compliance (12.8 against 22 GPa on the 60 mm cube)
    const char* modulus_name = c.interior ? "interior modulus" : "apparent modulus";
    const char* modulus_key = c.interior ? "interior_modulus_Pa" : "apparent_modulus_Pa";
    if (!tension_path.empty()) {
      c.tension_base = read_json_file(tension_path);
      const CaseSpec t = parse_case(c.tension_base);
      if (t.loading.test != TestType::tension)
        throw CaseError("--tension-case: " + clip(tension_path) + " is not a direct-tension case; give one with loading.test "
                        "\"tension\" (e.g. cases/tension.json)");
    }
    if (c.q_is_bond && !(c.base.contains("materials") && c.base["materials"].contains("bond")))
      throw CaseError("--tensile-knob bond: the case has no materials.bond to scale; give a meso-structure case with a "
                      "bond material, or --tensile-knob xi-eta");
    c.max_displacement = spec0.loading.max_displacement;
    c.seed0 = spec0.seed;
    c.dir = out_dir.empty() ? "out/" + spec0.name + "_calibration" : out_dir;
    const Material& m0 = spec0.materials[0];
    if (!(m0.eta > 0 || m0.xi > 0))
      throw CaseError("--target-strength: materials.matrix has eta = xi = 0, so no factor on them moves the peak; give "
                      "eta or xi > 0");
    if (fit_D && !(m0.eta > 0 && m0.xi > 0))
      throw CaseError("--target-fractal: the fit moves materials.matrix's xi/eta, which needs eta > 0 and xi > 0");
    if (fit_T && !c.q_is_bond && !(m0.eta > 0 && m0.xi > 0))
      throw CaseError("--target-tensile: the fit moves materials.matrix's xi/eta, which needs eta > 0 and xi > 0 (or "
                      "--tensile-knob bond)");
    if (!c.base.contains("materials")) c.base["materials"] = json::object();
    if (fit_T) parse_case(c.tension_case(c.base));  // the tension specimen is valid too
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
    if (ratio > 0) {
      // the matrix's compressive strength to ft / ratio, every other one by the same factor
      const double f = m0.tensile_strength / ratio / m0.compressive_strength;
      for (int t = 0; t < kBeamTypes; ++t) {
        const std::string key = to_string(static_cast<BeamType>(t));
        if (t == 0 || c.base["materials"].contains(key))
          c.base["materials"][key]["compressive_strength"] = spec0.materials[t].compressive_strength * f;
      }
      std::fprintf(stderr, "calibrate: compressive strength set to %.4g Pa (ft/fc = %.4g), every material's scaled by %.4g\n",
                   m0.tensile_strength / ratio, ratio, f);
      spec0 = parse_case(c.base);
    }
    c.mat0 = spec0.materials;
    // the second knob's value as given: the matrix's xi/eta, or 1 (the bond's strengths as given)
    const double r0 = c.q_is_bond ? 1 : (fit_D || fit_T) ? m0.xi / m0.eta : 0;
    const char* knob_name = c.q_is_bond ? "bond strength factor" : "xi/eta";

    // 1. modulus: the lattice alone is linear in the beams' E (the closed form), but the platen
    //    contacts in series are not: a proportional first step, then secant steps on E0(E)
    double fm = 1;
    if (fit_E) {
      std::fprintf(stderr, "calibrate: fitting the %s (summary.json's %s; --modulus %s)\n", modulus_name, modulus_key,
                   modulus.c_str());
      Eval e = c.eval(fm, 1, 1, false);
      if (!(e.E0 > 0))
        throw CaseError(std::string("--target-modulus: the case's run gives no ") + modulus_name +
                        (c.interior ? " (a compression test has one)" : "") + "; check the case runs (bp2d CASE.json)");
      std::fprintf(stderr, "calibrate: run %2d  E = %.4g Pa -> %s %.4g Pa (target %.4g)\n", c.runs, c.E(e), modulus_name, e.E0,
                   target_E);
      double f_prev = fm, E0_prev = e.E0;
      fm = fm * target_E / e.E0;  // first guess: proportional
      while (c.runs + c.seeds <= max_runs) {
        e = c.eval(fm, 1, 1, false);
        std::fprintf(stderr, "calibrate: run %2d  E = %.4g Pa -> %s %.4g Pa (%.2f%% off)\n", c.runs, c.E(e), modulus_name,
                     e.E0, 100 * (e.E0 / target_E - 1));
        if (std::abs(e.E0 / target_E - 1) <= tol / 2) break;
        const double slope = (e.E0 - E0_prev) / (fm - f_prev);
        f_prev = fm, E0_prev = e.E0;
        fm = slope > 0 ? fm + (target_E - e.E0) / slope : fm * target_E / e.E0;
        if (!(fm > 0)) throw CaseError("--target-modulus: not reachable: the platen contacts' compliance caps the modulus");
      }
    }

    // 2. strength at a given xi/eta factor q: the peak falls with k (measured ~ k^-1.1 near
    //    Table 1); secant on log S(log k). Every evaluation is kept for the closest point.
    std::vector<Eval> all;
    auto report = [&](const Eval& e) {
      std::string line = "calibrate: run " + std::string(c.runs < 10 ? " " : "") + std::to_string(c.runs) + "  ";
      char buf[400];
      if (fit_D || fit_T)
        std::snprintf(buf, sizeof buf, "%s = %.4g, ", knob_name, r0 * e.q), line += buf;
      std::snprintf(buf, sizeof buf, "eta = %.4g, xi = %.4g -> peak %.4g Pa (%.2f%% off)", c.eta(e), c.xi(e), e.S,
                    100 * (e.S / target_S - 1));
      line += buf + spread(c, e.S_lo, e.S_hi, "%.4g");
      if (fit_D) {
        std::snprintf(buf, sizeof buf, ", D %.3f (target %.3f)", e.D, target_D);
        line += buf + spread(c, e.D_lo, e.D_hi, "%.3f");
      }
      std::fprintf(stderr, "%s\n", line.c_str());
    };
    auto peak_ok = [&](const Eval& e, double t) { return std::abs(e.S / target_S - 1) <= t; };
    // at most `evals` evaluations (all: unbounded but by --max-runs), from the factor fs; returns
    // the evaluation whose peak came closest (the last of equals)
    auto fit_k = [&](double q, double fs, int evals) {
      Eval e = c.eval(fm, fs, q, true), closest = e;
      all.push_back(e);
      report(e);
      double k_prev = fs, S_prev = e.S;
      // the bracket so far: the largest k whose peak is above the target, the smallest below
      double k_above = 0, k_below = INFINITY;
      auto bracket = [&](const Eval& x) {
        if (x.S > target_S) k_above = std::max(k_above, x.fs);
        else k_below = std::min(k_below, x.fs);
      };
      bracket(e);
      fs = fs * e.S / target_S;
      int n = 1;
      while (!peak_ok(e, tol / 2) && c.runs + c.seeds <= max_runs && n < evals) {
        e = c.eval(fm, fs, q, true);
        all.push_back(e);
        report(e);
        ++n;
        if (std::abs(e.S / target_S - 1) <= std::abs(closest.S / target_S - 1)) closest = e;
        if (peak_ok(e, tol / 2)) break;
        const double a = (std::log(e.S) - std::log(S_prev)) / (std::log(fs) - std::log(k_prev));
        k_prev = fs, S_prev = e.S;
        // the peak of a brittle lattice is not smooth in k: fall back to proportional steps when
        // the local slope is not a falling one
        fs = (std::isfinite(a) && a < -0.2) ? fs * std::pow(target_S / e.S, 1.0 / a) : fs * e.S / target_S;
        if (!(fs > 0) || !std::isfinite(fs)) throw CaseError("--target-strength: no factor k reaches it");
        // a noisy peak (a meso-structure's failure sequence flips with k) throws the secant about:
        // once the target is bracketed, a step out of the bracket's middle 80 % is a bisection
        bracket(e);
        if (k_above > 0 && std::isfinite(k_below) && k_above < k_below) {
          const double t = std::log(fs / k_above) / std::log(k_below / k_above);
          if (!(t >= 0.1 && t <= 0.9)) fs = std::sqrt(k_above * k_below);
        }
      }
      return closest;
    };

    Eval best;
    std::string why;  // why not matched, when not
    auto tensile_ok = [&](const Eval& e) { return std::abs(e.T / target_T - 1) <= tol_T; };
    if (fit_T) {
      // 3'. the second knob for the direct-tension peak. Both peaks scale nearly as 1/k, so ft/fc
      //     is the second knob's alone (measured: ft/fc of the cube's lattice 0.077 at xi/eta 0.1,
      //     0.12 at 0.2, 0.34 at 0.78; the meso cube's falls with the bond's strength). Each point
      //     fits k for S (at most kInner evaluations), then runs the tension specimen there; the
      //     outer steps are secant steps on log FT(log q) (FT rises with either knob), bisection
      //     once bracketed when a step would leave the bracket's middle 80 %.
      const double kQmin = c.q_is_bond ? 0.02 : 0.05 / r0, kQmax = c.q_is_bond ? 5 : 5 / r0;
      const int kInner = 6;
      std::vector<Eval> outer;
      auto start_k = [&](double) {  // the last point's k corrected for its peak
        return outer.empty() ? 1.0 : outer.back().fs * outer.back().S / target_S;
      };
      auto at = [&](double q) {
        Eval e = fit_k(q, start_k(q), kInner);
        c.eval_tension(e);
        char buf[300];
        std::snprintf(buf, sizeof buf, "calibrate: run %2d  %s = %.4g -> tensile peak %.4g Pa (%.2f%% off), ft/fc %.4f", c.runs,
                      knob_name, r0 * e.q, e.T, 100 * (e.T / target_T - 1), e.T / e.S);
        std::fprintf(stderr, "%s%s\n", buf, spread(c, e.T_lo, e.T_hi, "%.4g").c_str());
        outer.push_back(e);
        return e;
      };
      auto done = [&](const Eval& e) { return peak_ok(e, tol) && tensile_ok(e); };
      auto g = [&](const Eval& e) { return std::log(e.T / target_T); };  // rises with log q
      auto budget = [&] { return c.runs + 8 * c.seeds <= max_runs; };  // room for one more point
      Eval e = at(1);
      const Eval* below = nullptr;  // the bracket: the largest q with FT under the target, the smallest over
      const Eval* above = nullptr;
      double slope = 0.7;           // d log FT / d log q, measured on the cube's lattice, until two points
      while (!done(e) && budget()) {
        const Eval* prev = outer.size() > 1 ? &outer[outer.size() - 2] : nullptr;
        below = above = nullptr;
        for (const Eval& o : outer)
          if (g(o) < 0) { if (!below || o.q > below->q) below = &o; }
          else if (!above || o.q < above->q) above = &o;
        double x;
        if (below && above && below->q < above->q) {
          const double a = std::log(below->q), b = std::log(above->q), w = b - a;
          if (w < std::log(1.01)) {
            char buf[240];
            std::snprintf(buf, sizeof buf, "FT jumps from %.4g to %.4g Pa between %s %.4g and %.4g: the failure mode switches "
                          "there; more --seeds average over it (%d now)", below->T, above->T, knob_name, r0 * below->q,
                          r0 * above->q, c.seeds);
            why = buf;
            break;
          }
          x = a + w * (0 - g(*below)) / (g(*above) - g(*below));
          if (!std::isfinite(x) || (x - a) / w < 0.1 || (x - a) / w > 0.9) x = a + 0.5 * w;
        } else {
          if (prev) {
            const double a = (g(e) - g(*prev)) / (std::log(e.q) - std::log(prev->q));
            if (std::isfinite(a) && a > 0.1) slope = a;
          }
          // unbracketed: a secant step, at most a factor 4 at once, within the knob's range
          x = std::log(e.q) + std::clamp(-g(e) / slope, -std::log(4.0), std::log(4.0));
          x = std::clamp(x, std::log(kQmin), std::log(kQmax));
          if (std::abs(x - std::log(e.q)) < 1e-9) {  // already at the bound
            double rmin = INFINITY, rmax = -INFINITY;
            for (const Eval& o : outer) rmin = std::min(rmin, o.T / o.S), rmax = std::max(rmax, o.T / o.S);
            char buf[240];
            std::snprintf(buf, sizeof buf, "FT is not reached within %s [%.3g, %.3g]: ft/fc ranged over [%.4f, %.4f]", knob_name,
                          r0 * kQmin, r0 * kQmax, rmin, rmax);
            why = buf;
            break;
          }
        }
        e = at(std::exp(x));
      }
      auto score = [&](const Eval& x) {  // the peak met first, then FT
        return (peak_ok(x, tol) ? 0.0 : 10 + std::abs(x.S / target_S - 1)) + std::abs(x.T / target_T - 1);
      };
      best = outer.front();
      for (const Eval& o : outer)
        if (score(o) < score(best)) best = o;
      if (!done(best) && why.empty()) why = "the run budget (--max-runs) ran out";
    } else if (!fit_D) {
      best = fit_k(1, 1, std::numeric_limits<int>::max());
    } else {
      // 3. xi/eta for D: on the cube D falls as xi/eta rises (the 1.65 at 0.5, 0.86 at 0.6;
      //    the failure mode switches from axial to bending), steeply and, one seed at a time, as a
      //    step; on a smaller specimen it rises, so the search turns back once when D moves away.
      //    Bracket it by growing steps in log q from the case's ratio, then secant steps kept
      //    inside the bracket's middle 80 % (bisection when they would leave it), each point with
      //    its own fit of k. The matrix's xi/eta stays within [kRmin, kRmax].
      const double kRmin = 0.05, kRmax = 5;  // the matrix's xi/eta searched
      const int kInner = 6;                  // evaluations per fit of k
      auto d_ok = [&](const Eval& e) { return std::abs(e.D - target_D) <= tol_D; };
      auto score = [&](const Eval& e) {  // the closest point: the peak met first, then D
        return (peak_ok(e, tol) ? 0.0 : 10 + std::abs(e.S / target_S - 1)) + std::abs(e.D - target_D);
      };
      std::vector<Eval> outer;  // one per xi/eta: the point of its fit of k with the closest peak
      // the strength factor to start a new xi/eta from: each point's k corrected for its peak,
      // the nearest one's, or the line in log k over log q through the two nearest
      auto start_k = [&](double q) {
        std::vector<std::pair<double, double>> pts;  // (|log q distance|, index)
        for (size_t i = 0; i < outer.size(); ++i) pts.push_back({std::abs(std::log(outer[i].q / q)), double(i)});
        std::sort(pts.begin(), pts.end());
        auto k_of = [&](const Eval& e) { return e.fs * e.S / target_S; };
        if (pts.empty()) return 1.0;
        const Eval& a = outer[size_t(pts[0].second)];
        if (pts.size() < 2) return k_of(a);
        const Eval& b = outer[size_t(pts[1].second)];
        if (std::abs(std::log(a.q / b.q)) < 1e-6) return k_of(a);
        const double slope = (std::log(k_of(a)) - std::log(k_of(b))) / (std::log(a.q) - std::log(b.q));
        const double k = k_of(a) * std::exp(std::clamp(slope, -2.0, 2.0) * std::log(q / a.q));
        return std::isfinite(k) && k > 0 ? k : k_of(a);
      };
      auto at = [&](double q) {
        Eval e = fit_k(q, start_k(q), kInner);
        outer.push_back(e);
        return e;
      };
      auto budget = [&] { return c.runs + 2 * c.seeds <= max_runs; };
      auto done = [&](const Eval& e) { return peak_ok(e, tol) && d_ok(e); };
      Eval e0 = at(1);
      // D above the target: raise xi/eta; below: lower it
      const double dir = e0.D > target_D ? 1 : -1;
      Eval lo = e0, hi = e0;  // the bracket, once found: D(lo) on e0's side, D(hi) across
      bool bracket = done(e0), reversed = false;
      double step = std::log(1.1), from = 1;  // in log q
      Eval far = e0;
      while (!bracket && budget()) {
        const double q = std::clamp(std::exp(std::log(from) + (reversed ? -dir : dir) * step), kRmin / r0, kRmax / r0);
        if (std::abs(std::log(q / from)) < 1e-9) {  // already at the bound
          char buf[120];
          std::snprintf(buf, sizeof buf, "D is not reached within xi/eta [%.3g, %.3g]", kRmin, kRmax);
          why = buf;
          break;
        }
        const Eval e = at(q);
        if (done(e)) {
          lo = hi = e, bracket = true;
          break;
        }
        if ((e.D - target_D) * (e0.D - target_D) <= 0) {
          lo = far, hi = e, bracket = true;
          break;
        }
        // moving away from the target twice over: D rises the other way here; turn back once
        if (!reversed && std::abs(e.D - target_D) > std::abs(e0.D - target_D) + tol_D &&
            std::abs(far.D - target_D) > std::abs(e0.D - target_D) + tol_D) {
          reversed = true, step = std::log(1.1), from = 1, far = e0;
          continue;
        }
        far = e, from = e.q, step *= 2;
      }
      if (bracket && !done(lo)) {
        // lo and hi have D on either side of the target
        while (budget()) {
          const double a = std::log(lo.q), b = std::log(hi.q), w = b - a;
          if (std::abs(w) < std::log(1.002)) {
            char buf[200];
            std::snprintf(buf, sizeof buf, "D jumps from %.3f to %.3f between xi/eta %.4g and %.4g: the failure mode switches there "
                          "and the peak and D are bistable; more --seeds average over it (%d now)", lo.D, hi.D,
                          r0 * lo.q, r0 * hi.q, c.seeds);
            why = buf;
            break;
          }
          double x = a + w * (target_D - lo.D) / (hi.D - lo.D);  // secant
          if (!std::isfinite(x) || (x - a) / w < 0.1 || (x - a) / w > 0.9) x = a + 0.5 * w;
          const Eval e = at(std::exp(x));
          if (done(e)) break;
          ((e.D - target_D) * (lo.D - target_D) > 0 ? lo : hi) = e;
        }
      } else if (!bracket && why.empty()) {
        why = "the run budget (--max-runs) ran out before D was bracketed";
      }
      best = all.front();
      for (const Eval& e : all)
        if (score(e) < score(best)) best = e;
      if (!done(best) && why.empty()) why = "the run budget (--max-runs) ran out";
      if (!done(best) && !bracket) {
        double Dmin = INFINITY, Dmax = -INFINITY;
        for (const Eval& e : all) Dmin = std::min(Dmin, e.D), Dmax = std::max(Dmax, e.D);
        char buf[200];
        std::snprintf(buf, sizeof buf, "; D ranged over [%.3f, %.3f]", Dmin, Dmax);
        why += buf;
      }
    }
    // the modulus is the failure run's (the fit's point), as before
    const bool ok_E = !fit_E || std::abs(best.E0 / target_E - 1) <= tol, ok_S = peak_ok(best, tol);
    const bool ok_D = !fit_D || std::abs(best.D - target_D) <= tol_D;
    const bool ok_T = !fit_T || tensile_ok(best);
    const bool ok = ok_E && ok_S && ok_D && ok_T;
    if (!ok && why.empty()) why = "the run budget (--max-runs) ran out";

    json out = c.scaled(best.fm, best.fs, best.q);
    {
      std::ostringstream s;
      s << "calibrated by bp2d calibrate: every material's E, G x " << best.fm << ", eta x " << best.fs << ", xi x "
        << c.xi_factor(best);
      if (c.q_is_bond) s << ", the bond's strengths x " << best.q;
      s << "; " << modulus_name << " " << best.E0 << " Pa (" << modulus_key << (fit_E ? ", the one fitted" : "")
        << "), peak " << best.S << " Pa";
      if (fit_D) s << ", D at peak " << best.D;
      if (fit_T)
        s << ", " << knob_name << " " << r0 * best.q << ", direct-tension peak " << best.T << " Pa (ft/fc " << best.T / best.S
          << ")";
      if (c.seeds > 1) s << " (mean over " << c.seeds << " seeds)";
      if (!ok) s << "; NOT matched: " << why;
      out["$comment"] = s.str();
    }
    const std::string path = c.dir + "/calibrated.json";
    std::ofstream file(path);
    file << out.dump(2) << '\n';
    if (!file.flush()) {
      std::fprintf(stderr, "bp2d: error: cannot write %s\n", CaseError(path).what());
      return 1;
    }
    std::string tension_written;
    if (fit_T) {  // the tension specimen with the same materials: the second test, ready to run
      tension_written = c.dir + "/calibrated_tension.json";
      json t = c.tension_case(out);
      t["$comment"] = "the direct-tension specimen of " + out["$comment"].get<std::string>();
      std::ofstream tf(tension_written);
      tf << t.dump(2) << '\n';
      if (!tf.flush()) {
        std::fprintf(stderr, "bp2d: error: cannot write %s\n", CaseError(tension_written).what());
        return 1;
      }
      tension_written = " and " + tension_written;
    }
    char modulus_buf[64] = "E as given";
    if (fit_E) std::snprintf(modulus_buf, sizeof modulus_buf, "%.2f%%", 100 * (best.E0 / target_E - 1));
    const std::string modulus_off = modulus_buf;
    std::string tail;
    if (fit_D) {
      char buf[200];
      std::snprintf(buf, sizeof buf, ", xi/eta = %.4g; D at peak %.3f (%+.3f, target %.3f +- %.3f)", r0 * best.q, best.D,
                    best.D - target_D, target_D, tol_D);
      tail = buf + spread(c, best.D_lo, best.D_hi, "%.3f");
    }
    if (fit_T) {
      char buf[240];
      std::snprintf(buf, sizeof buf, ", %s = %.4g; direct-tension peak %.4g Pa (%+.2f%%, target %.4g +- %.0f%%)", knob_name,
                    r0 * best.q, best.T, 100 * (best.T / target_T - 1), target_T, 100 * tol_T);
      tail = buf + spread(c, best.T_lo, best.T_hi, "%.4g");
      std::snprintf(buf, sizeof buf, ", ft/fc %.4f (target %.4f)", best.T / best.S, target_T / target_S);
      tail += buf;
    }
    std::fprintf(stderr,
                 "calibrate: %s after %d runs, %.1f s: E = %.4g Pa, G = %.4g Pa, eta = %.4g, xi = %.4g (materials.matrix; every "
                 "material scaled: E, G x %.4g, eta x %.4g, xi x %.4g); %s %.4g Pa (%s), peak %.4g Pa "
                 "(%.2f%%)%s%s; wrote %s%s\n",
                 ok ? "matched" : "NOT matched (closest point)", c.runs, c.wall, c.E(best), c.mat0[0].G * best.fm, c.eta(best),
                 c.xi(best), best.fm, best.fs, c.xi_factor(best), modulus_name, best.E0, modulus_off.c_str(), best.S,
                 100 * (best.S / target_S - 1), spread(c, best.S_lo, best.S_hi, "%.4g").c_str(), tail.c_str(), path.c_str(),
                 tension_written.c_str());
    if (!ok) std::fprintf(stderr, "calibrate: NOT matched: %s\n", why.c_str());
    return ok ? 0 : 1;
  } catch (const RunStopped& e) {
    std::fprintf(stderr, "bp2d: error: %s\n", CaseError(e.message).what());
    return e.code;
  } catch (const CaseError& e) {
    std::fprintf(stderr, "bp2d: error: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {  // a run that failed in a way not its input's fault: never abort
    std::fprintf(stderr, "bp2d: error: calibrate: %s\n", CaseError(e.what()).what());
    return 1;
  }
}

}  // namespace bp2d
