// SPDX-License-Identifier: MIT
#include "app/sweep.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "engine/setup/case.h"
#include "engine/run/checkpoint.h"
#include "engine/core/rng.h"
#include "engine/run/run_folder.h"
#include "engine/run/run_control.h"

extern char** environ;

namespace bp2d {
namespace {

namespace fs = std::filesystem;

// fs's tests without exceptions: a path too long or unreadable is simply not a file or a folder
// here, and the caller's refusal names it (fs::is_regular_file(p) throws on ENAMETOOLONG)
bool is_file(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}
bool is_dir(const fs::path& p) {
  std::error_code ec;
  return fs::is_directory(p, ec);
}
bool path_exists(const fs::path& p) {
  std::error_code ec;
  return fs::exists(p, ec);
}
using ojson = nlohmann::ordered_json;
using json = nlohmann::json;

constexpr size_t kMaxMembers = 100000;
constexpr double kMaxExactInt = 9007199254740992.0;  // 2^53: integers a double holds exactly
constexpr const char* kSweepFile = "sweep.json";  // the expanded sweep, in the sweep's folder
constexpr const char* kSweepLock = ".bp2d-sweep";
constexpr double kLockWaitS = 60;  // how long a rerun waits for a member's run still finishing
constexpr const char* kAttemptMark = "---- bp2d sweep";  // opens each attempt's part of a member's log

const char* kSweepUsage =
    "usage: bp2d sweep SWEEP.json [--out DIR] [-j N] [--quiet] [--dry-run]\n"
    "       bp2d sweep SWEEP.json --slurm [--out DIR] [--partition P] [--time T] [--mem M]\n"
    "                             [--throttle N] [--sbatch-arg ARG ...] [--wait]\n"
    "       bp2d sweep --collect DIR\n"
    "\n"
    "Runs every member of a sweep file (README \"Sweeps\"): DIR/cases/NNNN.json is member NNNN's\n"
    "case file, DIR/NNNN/ its run folder, DIR/sweep.csv one row per member.\n"
    "  --out DIR          the sweep's folder (default out/<sweep name>); a rerun into it skips the\n"
    "                     members already completed and runs the others\n"
    "  -j N               members run at once (default: the number of cores)\n"
    "  --dry-run          write the case files and list the members, run nothing\n"
    "  --slurm            submit the members not completed (nor queued) as one Slurm job array\n"
    "  --partition P, --time T, --mem M   sbatch's --partition, --time, --mem (also the sweep's \"slurm\")\n"
    "  --throttle N       at most N array tasks at once (sbatch --array=...%N)\n"
    "  --sbatch-arg ARG   one more argument for sbatch, e.g. --sbatch-arg=--account=proj\n"
    "  --wait             wait for the array to finish (sbatch --wait), then collect\n"
    "  --collect DIR      write DIR/sweep.csv (and the plots) from the members finished so far\n"
    "  --bp2d EXE         the bp2d the members run (default this one)\n"
    "  --member DIR/NNNN  run one member as the local pool does (the Slurm array tasks' command)\n"
    "Exit codes: 0 every member completed (or submitted, or collected), 1 a member failed,\n"
    "            2 bad input, 3 interrupted (Ctrl-C: the running members stop and keep their outputs).\n";

[[noreturn]] void refuse(const std::string& what) { throw CaseError(what); }

// a write that failed (a full disk, a size limit): the sweep failed (exit 1), its input was fine
struct WriteError : std::runtime_error {
  WriteError(const std::string& file, int err) : std::runtime_error(file + ": " + std::strerror(err)) {}
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// whole or not at all: a sweep folder never holds a cut file. POSIX calls, so that errno is
// the failed write's own (ENOSPC, EFBIG) when it is reported.
void write_atomic(const fs::path& p, const std::string& text) {
  const std::string tmp = p.string() + ".tmp";
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(p.string(), errno);
  size_t done = 0;
  int err = 0;
  while (done < text.size() && err == 0) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n > 0) done += static_cast<size_t>(n);
    else if (n < 0 && errno != EINTR) err = errno;
  }
  if (err == 0 && ::fsync(fd) != 0) err = errno;
  if (::close(fd) != 0 && err == 0) err = errno;
  if (err == 0 && ::rename(tmp.c_str(), p.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(tmp.c_str());
    throw WriteError(p.string(), err);
  }
}

// values of ranges and draws kept to 12 significant digits: what the case file shows is what ran
double tidy(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return std::strtod(buf, nullptr);
}

uint64_t key_hash(const std::string& s) {
  uint64_t h = 1469598103934665603ull;  // FNV-1a: each key's draws independent of the other keys
  for (unsigned char c : s) h = (h ^ c) * 1099511628211ull;
  return h;
}

bool is_int(const ojson& v) { return v.is_number_integer() || v.is_number_unsigned(); }

double number_at(const ojson& spec, const char* field, const std::string& where) {
  if (!spec.contains(field) || !spec[field].is_number())
    refuse(where + "." + field + ": needs a number, e.g. {\"from\": 0.1, \"to\": 0.3, \"count\": 3}");
  const double v = spec[field].get<double>();
  if (!std::isfinite(v)) refuse(where + "." + field + ": needs a finite number");
  return v;
}

int count_at(const ojson& spec, const std::string& where) {
  if (!spec.contains("count") || !is_int(spec["count"]) || spec["count"].get<long long>() < 1 ||
      spec["count"].get<long long>() > static_cast<long long>(kMaxMembers))
    refuse(where + ".count: needs a whole number of values from 1 to " + std::to_string(kMaxMembers) +
           ", e.g. \"count\": 5");
  return spec["count"].get<int>();
}

std::pair<double, double> interval_at(const ojson& spec, const char* field, const std::string& where) {
  const ojson& v = spec[field];
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
      !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()) || v[0].get<double>() > v[1].get<double>())
    refuse(where + "." + field + ": needs [low, high] with low <= high, e.g. \"" + field + "\": [0.1, 0.3]");
  return {v[0].get<double>(), v[1].get<double>()};
}

void only_keys(const ojson& spec, std::initializer_list<const char*> allowed, const std::string& where) {
  for (auto it = spec.begin(); it != spec.end(); ++it) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || it.key() == a;
    if (!ok) {
      std::string list;
      for (const char* a : allowed) list += std::string(list.empty() ? "" : ", ") + a;
      refuse(where + "." + clip(it.key()) + ": unknown key; expected one of " + list);
    }
  }
}

// One varied key's values, as drawn. lhs: true for a Latin hypercube key (they form one joint design).
std::vector<ojson> draw_values(const std::string& key, const ojson& spec, uint64_t draw_seed, bool& lhs) {
  const std::string where = "vary." + clip(key);
  std::vector<ojson> out;
  lhs = false;
  if (spec.is_array()) {
    if (spec.empty()) refuse(where + ": an empty list; give at least one value, e.g. [0.1, 0.2]");
    for (const ojson& v : spec) {
      if (v.is_structured() || v.is_null())
        refuse(where + ": every value is a number, true/false or a string, got " + clip(v.dump()));
      out.push_back(v);
    }
    return out;
  }
  if (!spec.is_object())
    refuse(where + ": needs a list of values, {\"from\", \"to\", \"count\"}, {\"uniform\": [lo, hi], \"count\"} "
                   "or {\"lhs\": [lo, hi], \"count\"}");
  Rng rng(draw_seed ^ key_hash(key));
  if (spec.contains("from") || spec.contains("to")) {
    only_keys(spec, {"from", "to", "count", "step", "scale"}, where);
    const double from = number_at(spec, "from", where), to = number_at(spec, "to", where);
    if (spec.contains("scale") && !spec["scale"].is_string())
      refuse(where + ".scale: \"linear\" or \"log\", got " + clip(spec["scale"].dump()));
    const std::string scale = spec.value("scale", std::string("linear"));
    if (scale != "linear" && scale != "log") refuse(where + ".scale: \"linear\" or \"log\", got " + clip(scale));
    if (scale == "log" && (from <= 0 || to <= 0)) refuse(where + ": a log range needs from and to > 0");
    if (spec.contains("step") == spec.contains("count"))
      refuse(where + ": give either \"count\" (values from..to inclusive) or \"step\", not both nor neither");
    if (spec.contains("step")) {
      if (scale == "log") refuse(where + ".step: a log range takes \"count\", not \"step\"");
      const double step = number_at(spec, "step", where);
      if (!(step > 0) || to < from) refuse(where + ".step: needs step > 0 and from <= to");
      const double n = std::floor((to - from) / step + 1e-9) + 1;
      if (n > kMaxMembers) refuse(where + ".step: more than " + std::to_string(kMaxMembers) + " values; a larger step");
      const bool ints = is_int(spec["from"]) && is_int(spec["step"]) && std::fabs(from) <= kMaxExactInt &&
                        std::fabs(to) <= kMaxExactInt;
      for (int i = 0; i < static_cast<int>(n); ++i) {
        if (ints) out.push_back(spec["from"].get<long long>() + i * spec["step"].get<long long>());
        else out.push_back(tidy(from + i * step));
      }
      return out;
    }
    const int n = count_at(spec, where);
    if (n == 1) return {ojson(tidy(from))};
    for (int i = 0; i < n; ++i) {
      const double t = static_cast<double>(i) / (n - 1);
      out.push_back(scale == "log" ? tidy(from * std::pow(to / from, t)) : tidy(from + (to - from) * t));
    }
    return out;
  }
  if (spec.contains("uniform") || spec.contains("integers")) {
    const bool ints = spec.contains("integers");
    only_keys(spec, {ints ? "integers" : "uniform", "count"}, where);
    const auto [lo, hi] = interval_at(spec, ints ? "integers" : "uniform", where);
    if (ints && (std::fabs(lo) > kMaxExactInt || std::fabs(hi) > kMaxExactInt || lo != std::floor(lo) || hi != std::floor(hi)))
      refuse(where + ".integers: needs whole numbers [low, high] within +-2^53, e.g. \"integers\": [1, 6]");
    const int n = count_at(spec, where);
    for (int i = 0; i < n; ++i) {
      if (ints) {
        const long long a = std::llround(lo), b = std::llround(hi);
        out.push_back(a + static_cast<long long>(rng.next() % static_cast<uint64_t>(b - a + 1)));
      } else {
        out.push_back(tidy(rng.uniform(lo, hi)));
      }
    }
    return out;
  }
  if (spec.contains("lhs")) {
    only_keys(spec, {"lhs", "count"}, where);
    const auto [lo, hi] = interval_at(spec, "lhs", where);
    const int n = count_at(spec, where);
    // one stratum of [lo, hi] per sample, strata in a random order of its own for every key
    std::vector<int> perm(n);
    for (int i = 0; i < n; ++i) perm[i] = i;
    for (int i = n - 1; i > 0; --i) std::swap(perm[i], perm[rng.next() % static_cast<uint64_t>(i + 1)]);
    for (int i = 0; i < n; ++i) out.push_back(tidy(lo + (hi - lo) * (perm[i] + rng.uniform()) / n));
    lhs = true;
    return out;
  }
  refuse(where + ": needs a list of values, {\"from\", \"to\", \"count\"}, {\"uniform\": [lo, hi], \"count\"}, "
                 "{\"integers\": [lo, hi], \"count\"} or {\"lhs\": [lo, hi], \"count\"}");
}

// One varied key's values, each one a case can hold: a range whose arithmetic leaves a double's
// range (to/from of 1e-300..1e300 overflows) or its normal numbers is the range's fault, said of
// the range before any member is made.
std::vector<ojson> values_of(const std::string& key, const ojson& spec, uint64_t draw_seed, bool& lhs) {
  std::vector<ojson> values = draw_values(key, spec, draw_seed, lhs);
  for (size_t i = 0; i < values.size(); ++i) {
    if (!values[i].is_number_float()) continue;
    const double v = values[i].get<double>();
    if (std::isfinite(v) && (v == 0 || std::isnormal(v))) continue;
    const std::string got = std::isnan(v) ? "NaN" : std::isinf(v) ? "infinite" : "subnormal (" + clip(values[i].dump()) + ")";
    refuse("vary." + clip(key) + ": value " + std::to_string(i + 1) + " of " + std::to_string(values.size()) +
           " comes out " + got + ", past what a double holds; narrow the range (" + clip(spec.dump(), 120) + ")");
  }
  return values;
}

void set_value(json& j, const std::string& key, const ojson& value, const std::string& where) {
  try {
    apply_override(j, key + "=" + value.dump());
  } catch (const CaseError& e) {
    refuse(where + ": " + e.what());
  }
}

std::string param_text(const ojson& params) {
  std::string s;
  for (auto it = params.begin(); it != params.end(); ++it)
    s += (s.empty() ? "" : ", ") + it.key() + "=" + (it->is_string() ? it->get<std::string>() : it->dump());
  return s;
}

}  // namespace

Sweep expand_sweep_json(const ojson& sw, const std::string& sweep_dir, const std::string& file_name) {
  if (!sw.is_object()) refuse("sweep " + file_name + ": needs a JSON object with \"base\" (a case file) and \"vary\"");
  only_keys(sw, {"$comment", "name", "base", "set", "vary", "zip", "seeds", "first_seed", "draw_seed", "plots", "slurm"},
            "sweep");
  Sweep out;
  out.name = file_name;
  if (sw.contains("name")) {
    if (!sw["name"].is_string() || sw["name"].get<std::string>().empty() ||
        sw["name"].get<std::string>().find('/') != std::string::npos)
      refuse("sweep.name: needs a non-empty string without '/', e.g. \"name\": \"fractal_band\"");
    out.name = sw["name"].get<std::string>();
  }

  // the base case files, relative to the sweep file
  if (!sw.contains("base")) refuse("sweep.base: missing; name the case file, e.g. \"base\": \"../cube.json\"");
  std::vector<std::string> base_names;
  if (sw["base"].is_string()) base_names.push_back(sw["base"].get<std::string>());
  else if (sw["base"].is_array() && !sw["base"].empty())
    for (const ojson& b : sw["base"]) {
      if (!b.is_string()) refuse("sweep.base: a case file name or a list of them, e.g. [\"../cube.json\"]");
      base_names.push_back(b.get<std::string>());
    }
  else refuse("sweep.base: a case file name or a list of them, e.g. \"base\": \"../cube.json\"");
  std::vector<json> bases;
  for (const std::string& b : base_names) {
    const fs::path p = fs::path(b).is_absolute() ? fs::path(b) : fs::path(sweep_dir) / b;
    if (!is_file(p)) refuse("sweep.base: " + clip(b) + " is not a file (read as " + clip(p.string(), 200) + ")");
    bases.push_back(read_json_file(p.string()));
  }

  if (sw.contains("set")) {
    if (!sw["set"].is_object()) refuse("sweep.set: needs an object of key paths, e.g. {\"output.frames\": 0}");
    for (json& b : bases)
      for (auto it = sw["set"].begin(); it != sw["set"].end(); ++it) set_value(b, it.key(), *it, "sweep.set." + clip(it.key()));
  }

  auto whole = [&](const char* key, long long lo, long long dflt) -> long long {
    constexpr long long hi = 1ll << 53;  // first_seed + seeds stays far from overflow
    if (!sw.contains(key)) return dflt;
    if (!is_int(sw[key]) || sw[key].get<long long>() < lo || sw[key].get<long long>() > hi)
      refuse(std::string("sweep.") + key + ": needs a whole number from " + std::to_string(lo) + " to 2^53");
    return sw[key].get<long long>();
  };
  const long long seeds = whole("seeds", 1, 0);
  const long long first_seed = whole("first_seed", 0, 1);
  const uint64_t draw_seed = static_cast<uint64_t>(whole("draw_seed", 0, 1));
  if (seeds > static_cast<long long>(kMaxMembers)) refuse("sweep.seeds: at most " + std::to_string(kMaxMembers));

  // every varied key's values, in the file's order
  std::vector<std::string> keys;
  std::vector<std::vector<ojson>> values;
  std::vector<bool> is_lhs;
  if (sw.contains("vary")) {
    if (!sw["vary"].is_object()) refuse("sweep.vary: needs an object, e.g. {\"loading.platen_friction\": [0, 0.1, 0.2]}");
    for (auto it = sw["vary"].begin(); it != sw["vary"].end(); ++it) {
      if (it.key() == "seed" && seeds > 0) refuse("sweep.vary.seed: the seeds come from \"seeds\"; vary one or the other");
      if (it.key() == "name") refuse("sweep.vary.name: each member's name is the sweep's and its number");
      bool lhs = false;
      values.push_back(values_of(it.key(), *it, draw_seed, lhs));
      keys.push_back(it.key());
      is_lhs.push_back(lhs);
    }
  }

  // groups of keys that vary together (zipped); the groups are crossed
  std::vector<int> group(keys.size());
  for (size_t k = 0; k < keys.size(); ++k) group[k] = static_cast<int>(k);
  auto merge = [&](size_t a, size_t b) {
    const int ga = group[a], gb = group[b];
    for (int& g : group)
      if (g == gb) g = ga;
  };
  if (sw.contains("zip")) {
    const ojson& z = sw["zip"];
    if (z.is_boolean()) {
      if (z.get<bool>())
        for (size_t k = 1; k < keys.size(); ++k) merge(0, k);
    } else if (z.is_array()) {
      for (const ojson& g : z) {
        if (!g.is_array() || g.size() < 2) refuse("sweep.zip: true, or a list of groups of vary keys, e.g. [[\"a\", \"b\"]]");
        std::vector<size_t> idx;
        for (const ojson& name : g) {
          auto f = name.is_string() ? std::find(keys.begin(), keys.end(), name.get<std::string>()) : keys.end();
          if (f == keys.end()) refuse("sweep.zip: " + clip(name.dump()) + " is not a key of vary");
          idx.push_back(static_cast<size_t>(f - keys.begin()));
        }
        for (size_t i = 1; i < idx.size(); ++i) merge(idx[0], idx[i]);
      }
    } else {
      refuse("sweep.zip: true, or a list of groups of vary keys, e.g. [[\"specimen.width\", \"specimen.height\"]]");
    }
  }
  for (size_t a = 0; a < keys.size(); ++a)
    for (size_t b = a + 1; b < keys.size(); ++b)
      if (is_lhs[a] && is_lhs[b]) merge(a, b);  // one Latin hypercube over all its keys
  std::vector<int> group_order;  // groups in order of their first key
  for (size_t k = 0; k < keys.size(); ++k)
    if (std::find(group_order.begin(), group_order.end(), group[k]) == group_order.end()) group_order.push_back(group[k]);
  std::vector<size_t> group_size;
  for (int g : group_order) {
    size_t n = 0;
    std::string first;
    for (size_t k = 0; k < keys.size(); ++k) {
      if (group[k] != g) continue;
      if (n == 0) {
        n = values[k].size();
        first = keys[k];
      } else if (values[k].size() != n) {
        refuse("sweep.zip: " + clip(first) + " has " + std::to_string(n) + " values and " + clip(keys[k]) + " " +
               std::to_string(values[k].size()) + "; zipped keys need the same number of values");
      }
    }
    group_size.push_back(n);
  }

  double total = static_cast<double>(bases.size()) * std::max<long long>(seeds, 1);
  for (size_t n : group_size) total *= static_cast<double>(n);
  if (total > kMaxMembers)
    refuse("sweep: " + std::to_string(static_cast<long long>(total)) + " members, more than " +
           std::to_string(kMaxMembers) + "; split the sweep or vary fewer values");
  const size_t count = static_cast<size_t>(total);
  const size_t width = std::max<size_t>(4, std::to_string(count == 0 ? 0 : count - 1).size());

  if (bases.size() > 1) out.columns.push_back("base");
  for (const std::string& k : keys) out.columns.push_back(k);
  if (std::find(keys.begin(), keys.end(), "seed") == keys.end()) out.columns.push_back("seed");
  for (const char* k : {"plots", "slurm"})
    if (sw.contains(k)) (std::string(k) == "plots" ? out.plots : out.slurm) = sw[k];
  if (!out.plots.is_array()) refuse("sweep.plots: a list like [{\"x\": \"specimen.width\", \"y\": \"peak_stress_Pa\"}]");
  for (const ojson& p : out.plots)
    if (!p.is_object() || !p.contains("x") || !p.contains("y") || !p["x"].is_string() || !p["y"].is_string())
      refuse("sweep.plots: every plot needs \"x\" (a column) and \"y\" (an output), e.g. {\"x\": \"seed\", \"y\": \"peak_stress_Pa\"}");
  if (!out.slurm.is_object()) refuse("sweep.slurm: an object like {\"partition\": \"short\", \"time\": \"00:30:00\"}");

  // bases outermost, then the groups (the last fastest), seeds innermost
  std::vector<size_t> at(group_order.size(), 0);
  for (size_t b = 0; b < bases.size(); ++b) {
    for (size_t point = 0, npoints = count / bases.size() / std::max<long long>(seeds, 1); point < npoints; ++point) {
      size_t rest = point;
      for (size_t g = group_order.size(); g-- > 0;) {
        at[g] = rest % group_size[g];
        rest /= group_size[g];
      }
      for (long long s = 0; s < std::max<long long>(seeds, 1); ++s) {
        SweepMember m;
        m.index = static_cast<int>(out.members.size());
        const std::string number = std::to_string(m.index);
        m.folder = std::string(width > number.size() ? width - number.size() : 0, '0') + number;
        m.case_json = bases[b];
        if (bases.size() > 1) m.params["base"] = base_names[b];
        for (size_t k = 0; k < keys.size(); ++k) {
          const size_t g = static_cast<size_t>(std::find(group_order.begin(), group_order.end(), group[k]) - group_order.begin());
          m.params[keys[k]] = values[k][at[g]];
          set_value(m.case_json, keys[k], values[k][at[g]], "sweep.vary." + clip(keys[k]));
        }
        if (seeds > 0) m.case_json["seed"] = first_seed + s;
        m.case_json["name"] = out.name + "_" + m.folder;
        try {
          const CaseSpec spec = parse_case(m.case_json);
          m.params["seed"] = to_json(spec)["seed"];
        } catch (const CaseError& e) {
          refuse("sweep " + out.name + ", member " + m.folder + " (" + param_text(m.params) + "): " + e.what());
        }
        out.members.push_back(std::move(m));
      }
    }
  }
  return out;
}

Sweep parse_sweep_text(const std::string& text, const std::string& source, const std::string& sweep_dir,
                       const std::string& name) {
  if (text.size() > kMaxCaseFileBytes)
    refuse("sweep file " + clip(source, 200) + ": over the " + std::to_string(kMaxCaseFileBytes >> 20) +
           " MiB a sweep file may have; give a sweep file");
  (void)parse_json_text(text, source);  // the case files' checks: depth, duplicate keys, position of an error
  ojson sw;
  try {
    sw = ojson::parse(text, nullptr, true, /*ignore_comments=*/true);
  } catch (const ojson::exception& e) {
    refuse("sweep file " + clip(source, 200) + ": " + e.what());
  }
  return expand_sweep_json(sw, sweep_dir, name);
}

Sweep expand_sweep(const std::string& sweep_path) {
  if (!is_file(sweep_path)) refuse("sweep file " + clip(sweep_path, 200) + " is not a file; give SWEEP.json");
  (void)read_json_file(sweep_path);  // its size checked before it is read whole
  const fs::path p(sweep_path);
  return parse_sweep_text(read_text(sweep_path), sweep_path, p.parent_path().string(), p.stem().string());
}

namespace {

// ---- the sweep's folder ----

ojson sweep_record(const Sweep& s) {
  ojson rec;
  rec["name"] = s.name;
  rec["columns"] = s.columns;
  rec["plots"] = s.plots;
  rec["slurm"] = s.slurm;
  rec["members"] = ojson::array();
  for (const SweepMember& m : s.members) rec["members"].push_back({{"folder", m.folder}, {"params", m.params}});
  return rec;
}

struct Recorded {
  std::string name;
  std::vector<std::string> columns;
  std::vector<std::pair<std::string, ojson>> members;  // folder, params
  ojson plots;
};

// The one advice for a damaged record, whichever command meets it (--collect, a rerun): one
// that works, since a rerun into the folder needs the record to know the folder is its sweep's.
[[noreturn]] void damaged_record(const fs::path& p, const std::string& why) {
  refuse(clip(p.string(), 200) + " is damaged (" + clip(why, 120) + "); restore it (bp2d sweep SWEEP.json --dry-run --out " +
         "NEW writes the same file into NEW) or run the sweep into another --out");
}

Recorded read_record(const fs::path& dir) {
  const fs::path p = dir / kSweepFile;
  if (!is_file(p)) refuse("--collect " + clip(dir.string(), 200) + ": no " + kSweepFile + "; give the --out folder of a bp2d sweep");
  ojson rec;
  try {
    rec = ojson::parse(read_text(p));
    Recorded r;
    r.name = rec.at("name").get<std::string>();
    r.columns = rec.at("columns").get<std::vector<std::string>>();
    for (const ojson& m : rec.at("members")) r.members.emplace_back(m.at("folder").get<std::string>(), m.at("params"));
    r.plots = rec.value("plots", ojson::array());
    return r;
  } catch (const ojson::exception& e) {
    damaged_record(p, e.what());
  }
}

// Makes (or checks) the sweep's folder: a new one, or one holding this very sweep.
void prepare_folder(const Sweep& s, const fs::path& dir) {
  std::error_code ec;
  if (path_exists(dir) && !is_dir(dir)) refuse("--out " + clip(dir.string(), 200) + " is a file; give a folder");
  const std::string record = sweep_record(s).dump(2) + "\n";
  if (is_dir(dir) && !fs::is_empty(dir)) {
    if (!is_file(dir / kSweepFile))
      refuse("--out " + clip(dir.string(), 200) + " holds files but no " + kSweepFile + "; give a new folder for the sweep");
    // the same members with the same case files: a rerun of this sweep (its plots may change)
    (void)read_record(dir);  // a damaged record is said so, with what to do
    bool same = false;
    try {
      same = ojson::parse(read_text(dir / kSweepFile)).at("members") == sweep_record(s)["members"];
    } catch (const ojson::exception&) {
    }
    for (const SweepMember& m : s.members) {
      const fs::path c = dir / "cases" / (m.folder + ".json");
      if (same && is_file(c)) same = read_text(c) == m.case_json.dump(2) + "\n";
    }
    if (!same)
      refuse("--out " + clip(dir.string(), 200) + " holds another sweep (its members or their cases differ from this "
             "file's); give a new --out, or remove the folder to start again");
  }
  fs::create_directories(dir / "cases", ec);
  fs::create_directories(dir / "logs", ec);
  if (ec) refuse("--out " + clip(dir.string(), 200) + ": cannot create it (" + ec.message() + "); pick another folder");
  for (const SweepMember& m : s.members) {
    const fs::path c = dir / "cases" / (m.folder + ".json");
    const std::string text = m.case_json.dump(2) + "\n";
    if (!is_file(c) || read_text(c) != text) write_atomic(c, text);
  }
  if (!is_file(dir / kSweepFile) || read_text(dir / kSweepFile) != record) write_atomic(dir / kSweepFile, record);
}

// One sweep process per folder at a time (the kernel drops the lock when the process dies).
class SweepLock {
 public:
  explicit SweepLock(const fs::path& dir) {
    fd_ = ::open((dir / kSweepLock).c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0 || ::flock(fd_, LOCK_EX | LOCK_NB) != 0)
      refuse("--out " + clip(dir.string(), 200) + ": another bp2d sweep is running on this folder; wait for it or use another --out");
  }
  ~SweepLock() {
    if (fd_ >= 0) ::close(fd_);
  }
  SweepLock(const SweepLock&) = delete;
  SweepLock& operator=(const SweepLock&) = delete;

 private:
  int fd_ = -1;
};

std::string last_attempt_line(const fs::path& log);

// "" when the run in DIR/FOLDER is the member's case (DIR/cases/FOLDER.json as the engine reads
// it: the effective case, defaults filled in), else what it holds instead
std::string other_case(const fs::path& dir, const std::string& folder) {
  json ran;
  try {
    ran = read_json_file((dir / folder / "case.json").string());
  } catch (const CaseError&) {
    return "no readable case.json";
  }
  try {
    const CaseSpec want = parse_case(read_json_file((dir / "cases" / (folder + ".json")).string()));
    if (ran == to_json(want) || case_hash(parse_case(ran)) == case_hash(want)) return "";
  } catch (const CaseError&) {
  }
  const std::string name = ran.is_object() && ran.contains("name") && ran["name"].is_string() ? ran["name"].get<std::string>() : "?";
  return "case " + clip(name) + ", not cases/" + folder + ".json";
}

struct MemberState {
  std::string status;      // "completed", "failed: ...", "interrupted", "running", or "missing" (not run yet)
  bool own = true;         // the folder holds no run, or a run of this member's case
  bool resumable = false;  // a stopped run of its case with a checkpoint: bp2d --resume continues it
};

// A member refused before its run began has no summary.json: its log's last attempt says why.
MemberState member_state(const fs::path& dir, const std::string& folder) {
  const fs::path p = dir / folder / "summary.json";
  if (!is_file(p)) {
    const std::string why = last_attempt_line(dir / "logs" / (folder + ".log"));
    return {why.empty() ? "missing" : "failed: " + why};
  }
  MemberState st;
  std::string stage;
  try {
    const json j = json::parse(read_text(p));
    st.status = j.value("status", std::string("missing"));
    stage = j.value("stage", std::string());
  } catch (const json::exception&) {
    st.status = "missing";
  }
  if (const std::string other = other_case(dir, folder); !other.empty())
    return {"failed: " + (dir / folder).string() + " holds another case (" + other + "); a rerun of the sweep runs the member again",
            false};
  // "running" with no run holding the folder: one killed outright, resumable from a periodic checkpoint
  // one stopped in its image stage (rendering, interrupted or failed there): the resume draws them
  st.resumable = (stage == "images" && st.status != "completed") ||
                 ((st.status == "interrupted" || st.status == "running") &&
                  (path_exists(dir / folder / "checkpoint.0.bin") || path_exists(dir / folder / "checkpoint.1.bin")));
  return st;
}

std::string member_status(const fs::path& dir, const std::string& folder) { return member_state(dir, folder).status; }

// true while a run holds the lock of its folder's marker (engine/run/run_folder.h)
bool run_locked(const fs::path& run) {
  const int fd = ::open((run / kRunMarker).c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return busy;
}

// Waits (at most kLockWaitS) for the runs still writing into these members' folders: those of a
// sweep killed a moment ago, stopping. Returns the folders still locked after it.
std::set<std::string> wait_for_runs(const fs::path& dir, const std::vector<std::string>& folders, const std::string& name) {
  std::set<std::string> busy;
  for (const std::string& f : folders)
    if (run_locked(dir / f)) busy.insert(f);
  if (busy.empty()) return busy;
  std::fprintf(stderr, "bp2d sweep %s: %zu member folders (%s%s) are still being written by their runs (an earlier sweep "
               "stopping?); waiting up to %.0f s for them\n",
               name.c_str(), busy.size(), busy.begin()->c_str(), busy.size() > 1 ? ", ..." : "", kLockWaitS);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(kLockWaitS);
  while (!busy.empty() && std::chrono::steady_clock::now() < deadline) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    for (auto it = busy.begin(); it != busy.end();) it = run_locked(dir / *it) ? std::next(it) : busy.erase(it);
  }
  return busy;
}

std::string still_locked(const fs::path& dir, const std::string& folder) {
  return "member " + folder + ": " + (dir / folder).string() + " is still being written by another bp2d run after " +
         std::to_string(static_cast<int>(kLockWaitS)) + " s; let it finish or stop it, then rerun";
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string csv_value(const json& v) {
  if (v.is_null()) return "";
  if (v.is_string()) return csv_field(v.get<std::string>());
  return v.dump();
}

std::string csv_value(const ojson& v) { return csv_value(json::parse(v.dump())); }

void flatten(const json& j, const std::string& prefix, std::map<std::string, json>& out) {
  for (auto it = j.begin(); it != j.end(); ++it) {
    const std::string key = prefix.empty() ? it.key() : prefix + "." + it.key();
    if (it->is_object()) flatten(*it, key, out);
    else if (!it->is_array()) out[key] = *it;
  }
}

struct Counts {
  size_t completed = 0, failed = 0, interrupted = 0, missing = 0, running = 0;
};

Counts count_status(const std::vector<std::string>& status) {
  Counts c;
  for (const std::string& s : status) {
    if (s == "completed") ++c.completed;
    else if (s == "interrupted") ++c.interrupted;
    else if (s == "missing") ++c.missing;
    else if (s == "running" || s == "rendering") ++c.running;  // rendering: its images are being drawn
    else ++c.failed;
  }
  return c;
}

// sweep.csv: member, folder, status, the parameters, then every scalar of the summaries (nested
// keys joined with '.'), the same columns for every row; a member not finished has them empty
Counts write_sweep_csv(const fs::path& dir, const Recorded& r) {
  std::vector<std::map<std::string, json>> rows;
  std::vector<std::string> status;
  std::set<std::string> summary_keys;
  for (const auto& [folder, params] : r.members) {
    std::map<std::string, json> row;
    const MemberState st = member_state(dir, folder);
    status.push_back(st.status);
    if (st.own && st.status != "missing") {
      try {
        flatten(json::parse(read_text(dir / folder / "summary.json")), "", row);
      } catch (const json::exception&) {
      }
    }
    row.erase("status");
    for (const auto& [k, v] : row) summary_keys.insert(k);
    rows.push_back(std::move(row));
  }
  std::string text = "member,folder,status";
  for (const std::string& c : r.columns) (text += ',') += csv_field(c);
  for (const std::string& k : summary_keys) (text += ',') += csv_field(k);
  text += "\n";
  for (size_t i = 0; i < r.members.size(); ++i) {
    const auto& [folder, params] = r.members[i];
    ((((text += std::to_string(i)) += ',') += folder) += ',') += csv_field(status[i]);
    for (const std::string& c : r.columns) (text += ',') += params.contains(c) ? csv_value(params[c]) : std::string();
    for (const std::string& k : summary_keys) {
      auto f = rows[i].find(k);
      (text += ',') += f == rows[i].end() ? std::string() : csv_value(f->second);
    }
    text += "\n";
  }
  write_atomic(dir / "sweep.csv", text);
  return count_status(status);
}

std::string shell_quote(const std::string& s) {
  std::string q = "'";
  for (char c : s) q += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return q + "'";
}

std::string self_exe();

// The folder holding the Python package (bp2d/), found from this executable (no path compiled
// in): installed, <bin>/BP2D_PYTHON_FROM_BIN (app/CMakeLists.txt: BP2D_INSTALL_PYTHONDIR from
// bin/); in the build tree, the folder named in bp2d-python-path, the one-line file the build
// writes beside the binary. "" when neither is there (PYTHONPATH may still have it).
std::string python_package_dir() {
  const fs::path bin = fs::path(self_exe()).parent_path();
  if (const fs::path installed = bin / BP2D_PYTHON_FROM_BIN; is_dir(installed / "bp2d")) return installed.lexically_normal().string();
  std::string dir = read_text(bin / "bp2d-python-path");
  while (!dir.empty() && (dir.back() == '\n' || dir.back() == '\r')) dir.pop_back();
  return !dir.empty() && is_dir(fs::path(dir) / "bp2d") ? dir : std::string();
}

// The plots of the sweep file's "plots", drawn by the Python package (tools/python/bp2d); a
// machine without it keeps sweep.csv and is told how to draw them.
void draw_plots(const fs::path& dir, const Recorded& r, bool quiet) {
  if (r.plots.empty()) return;
  std::string python = std::getenv("BP2D_PYTHON") ? std::getenv("BP2D_PYTHON") : "";
  if (python.empty()) python = path_exists("/usr/bin/python3") ? "/usr/bin/python3" : "python3";
  std::string pythonpath = python_package_dir();
  if (const char* pp = std::getenv("PYTHONPATH"); pp && *pp) pythonpath += (pythonpath.empty() ? "" : ":") + std::string(pp);
  const std::string cmd = (pythonpath.empty() ? "" : "PYTHONPATH=" + shell_quote(pythonpath) + " ") + shell_quote(python) +
                          " -m bp2d plot " + shell_quote(dir.string()) + " >" +
                          shell_quote((dir / "logs" / "plots.log").string()) + " 2>&1";
  const int rc = std::system(cmd.c_str());
  if (rc != 0)
    std::fprintf(stderr, "bp2d sweep %s: warning: plots not drawn (%s -m bp2d plot, see %s); sweep.csv is written\n",
                 r.name.c_str(), python.c_str(), (dir / "logs" / "plots.log").c_str());
  else if (!quiet)
    std::fprintf(stderr, "bp2d sweep %s: plots in %s\n", r.name.c_str(), (dir / "plots").c_str());
}

int collect(const fs::path& dir, bool quiet, bool plots = true) {
  const Recorded r = read_record(dir);
  const Counts c = write_sweep_csv(dir, r);
  if (!quiet)
    std::fprintf(stderr, "bp2d sweep %s: %zu members: %zu completed, %zu failed, %zu interrupted, %zu running, %zu not run -> %s\n",
                 r.name.c_str(), r.members.size(), c.completed, c.failed, c.interrupted, c.running, c.missing,
                 (dir / "sweep.csv").c_str());
  if (plots && c.completed > 0) draw_plots(dir, r, quiet);
  return 0;
}

// ---- the local pool ----

std::atomic<bool> g_sweep_stop{false};
extern "C" void on_sweep_signal(int) { g_sweep_stop.store(true); }

struct SignalGuard {
  struct sigaction old_int {}, old_term {};
  SignalGuard() {
    g_sweep_stop.store(false);
    struct sigaction sa {};
    sa.sa_handler = on_sweep_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~SignalGuard() {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

std::string format_duration(double s) {
  char buf[32];
  if (s < 0) return "?";
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%dm%02ds", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
  else std::snprintf(buf, sizeof buf, "%dh%02dm", static_cast<int>(s) / 3600, static_cast<int>(s) % 3600 / 60);
  return buf;
}

// The last line a member's latest attempt wrote to its log (logs are appended to, one part per
// attempt, each opened by a kAttemptMark line); "" when it wrote none.
std::string last_attempt_line(const fs::path& log) {
  std::string text = read_text(log);
  const size_t mark = text.rfind(kAttemptMark);
  if (mark != std::string::npos) {
    const size_t nl = text.find('\n', mark);
    text = nl == std::string::npos ? std::string() : text.substr(nl + 1);
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  const size_t nl = text.find_last_of("\n\r");
  return clip(nl == std::string::npos ? text : text.substr(nl + 1), 200);
}

void append_line(const fs::path& log, const std::string& line) {
  const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw WriteError(log.string(), errno);
  const std::string text = line + "\n";
  const ssize_t n = ::write(fd, text.data(), text.size());
  const int err = n == static_cast<ssize_t>(text.size()) ? 0 : n < 0 ? errno : ENOSPC;
  ::close(fd);
  if (err) throw WriteError(log.string(), err);
}

// One run of a member: a stopped run of its case is continued from its checkpoint, anything else
// run from the start (--overwrite replaces only a bp2d run, and only whole).
struct Attempt {
  std::vector<std::string> args;
  bool resume = false;
};

Attempt attempt_for(const std::string& exe, const fs::path& dir, const std::string& folder, const MemberState& st, bool fresh) {
  if (!fresh && st.own && st.resumable) return {{exe, "--resume", (dir / folder).string(), "--quiet"}, true};
  return {{exe, (dir / "cases" / (folder + ".json")).string(), "--out", (dir / folder).string(), "--overwrite", "--quiet"}, false};
}

std::string utc_now() {
  const std::time_t t = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%d %H:%M:%S UTC", &tm);
  return buf;
}

// Starts a member's run, its output appended to its log after a line naming the attempt. The run
// dies with the sweep: a SIGKILL of the sweep sends it SIGTERM (PR_SET_PDEATHSIG), on which it
// writes a checkpoint and stops (exit 3), so that nothing runs on into a folder a rerun needs.
pid_t spawn_member(const Attempt& a, const fs::path& log, const std::string& sweep_name) {
  std::string cmd;
  for (const std::string& x : a.args) cmd += (cmd.empty() ? "" : " ") + x;
  append_line(log, std::string(kAttemptMark) + " " + sweep_name + ", " + utc_now() + ": " + cmd + " ----");
  const int out = ::open(log.c_str(), O_WRONLY | O_APPEND | O_CLOEXEC);
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (out < 0 || in < 0) throw WriteError(log.string(), errno);
  std::vector<std::string> args = a.args;
  std::vector<char*> argv;
  for (std::string& x : args) argv.push_back(x.data());
  argv.push_back(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid == 0) {
    // only async-signal-safe calls from here to exec
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent) ::_exit(kExitInterrupted);  // the sweep died before the line above
    ::dup2(in, STDIN_FILENO);
    ::dup2(out, STDOUT_FILENO);
    ::dup2(out, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    const char msg[] = "bp2d sweep: cannot start the member's bp2d (exec failed)\n";
    (void)!::write(STDERR_FILENO, msg, sizeof msg - 1);
    ::_exit(127);
  }
  const int err = errno;
  ::close(out);
  ::close(in);
  if (pid < 0) refuse("cannot start a member's run (fork: " + std::string(std::strerror(err)) + "); free some processes and rerun");
  return pid;
}

// what the log says when a resume is refused (exit 2: no usable checkpoint) and the member starts again
constexpr const char* kResumeRefused =
    "bp2d sweep: the resume was refused (the line above: no usable checkpoint); the member runs again from the start (--overwrite)";

int run_local(const Sweep& s, const fs::path& dir, const std::string& exe, int jobs, bool quiet) {
  const bool tty = isatty(STDERR_FILENO);
  auto say = [&](const std::string& line) {
    if (tty && !quiet) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", line.c_str());
  };
  std::vector<std::string> candidates;
  size_t skipped = 0;
  for (const SweepMember& m : s.members) {
    if (member_status(dir, m.folder) == "completed") ++skipped;
    else candidates.push_back(m.folder);
  }
  const std::set<std::string> locked = wait_for_runs(dir, candidates, s.name);
  std::vector<std::string> todo, failures;
  std::map<std::string, MemberState> states;
  for (const std::string& f : candidates) {
    if (locked.count(f)) {
      failures.push_back(f);
      say("bp2d sweep " + s.name + ": " + still_locked(dir, f));
      continue;
    }
    const MemberState st = member_state(dir, f);
    if (st.status == "completed") {  // finished while we waited
      ++skipped;
      continue;
    }
    if (!st.own) say("bp2d sweep " + s.name + ": member " + f + ": " + st.status.substr(std::strlen("failed: ")) + "; running it again");
    else if (st.resumable && !quiet) say("bp2d sweep " + s.name + ": member " + f + ": continuing its " + st.status + " run (bp2d --resume)");
    states[f] = st;
    todo.push_back(f);
  }
  struct Running {
    pid_t pid;
    std::string folder;
    std::chrono::steady_clock::time_point start;
    bool resume;
  };
  std::vector<Running> running;
  size_t next = 0, done = 0, failed = 0, interrupted = 0;
  const size_t stuck = failures.size();  // still locked: failed, never started
  double member_seconds = 0;
  std::string shown;
  auto start = [&](const std::string& folder, bool fresh) {
    const Attempt a = attempt_for(exe, dir, folder, states[folder], fresh);
    running.push_back({spawn_member(a, dir / "logs" / (folder + ".log"), s.name), folder, std::chrono::steady_clock::now(), a.resume});
  };
  auto progress = [&](bool force) {
    if (quiet) return;
    const double mean = done + failed ? member_seconds / static_cast<double>(done + failed) : -1;
    const size_t left = todo.size() - done - failed - interrupted;
    const double eta = mean < 0 ? -1 : mean * static_cast<double>(left) / std::max(1, jobs);
    char buf[256];
    std::snprintf(buf, sizeof buf, "bp2d sweep %s: %zu/%zu done (%zu skipped), %zu running, %zu failed, %s left",
                  s.name.c_str(), skipped + done, s.members.size(), skipped, running.size(), failed + stuck,
                  left == 0 ? "0s" : format_duration(eta).c_str());
    if ((!force || !tty) && buf == shown) return;
    shown = buf;
    if (tty) std::fprintf(stderr, "\r%s\033[K", buf);
    else if (force) std::fprintf(stderr, "%s\n", buf);
  };
  {
    SignalGuard signals;
    bool forwarded = false, reaped = true;
    while ((next < todo.size() && !g_sweep_stop.load()) || !running.empty()) {
      while (!g_sweep_stop.load() && running.size() < static_cast<size_t>(jobs) && next < todo.size()) start(todo[next++], false);
      progress(reaped);  // a line per finished member (after its successor started), else on a terminal only
      reaped = false;
      if (g_sweep_stop.load() && !forwarded) {
        // the runs stop at their next step and keep their outputs (a terminal's Ctrl-C reaches them too)
        for (const Running& r : running) kill(r.pid, SIGTERM);
        forwarded = true;
      }
      for (size_t i = 0; i < running.size();) {
        int wstatus = 0;
        const pid_t w = waitpid(running[i].pid, &wstatus, WNOHANG);
        if (w == 0 || (w < 0 && errno == EINTR)) {
          ++i;
          continue;
        }
        const std::string folder = running[i].folder;
        const bool resumed = running[i].resume;
        const double secs = std::chrono::duration<double>(std::chrono::steady_clock::now() - running[i].start).count();
        running.erase(running.begin() + static_cast<long>(i));
        const std::string st = member_status(dir, folder);
        const int code = w > 0 && WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : -1;
        if (resumed && code == kExitBadInput && !g_sweep_stop.load()) {
          append_line(dir / "logs" / (folder + ".log"), kResumeRefused);
          start(folder, /*fresh=*/true);
          reaped = true;
          continue;
        }
        if (st == "completed" && code == 0) {
          ++done;
          member_seconds += secs;
        } else if (code == kExitInterrupted || (g_sweep_stop.load() && st == "interrupted")) {
          ++interrupted;
        } else {
          ++failed;
          member_seconds += secs;
          failures.push_back(folder);
          say("bp2d sweep " + s.name + ": member " + folder + " failed (exit " + std::to_string(code) + "): " +
              last_attempt_line(dir / "logs" / (folder + ".log")) + " (log: " + (dir / "logs" / (folder + ".log")).string() + ")");
        }
        reaped = true;
      }
      if (!reaped) {
        progress(false);
        std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    }
    progress(true);
    if (tty && !quiet) std::fprintf(stderr, "\n");
  }
  const bool stopped = g_sweep_stop.load();
  collect(dir, quiet);
  if (stopped) {
    std::fprintf(stderr, "bp2d sweep %s: interrupted; %zu members not finished, rerun the same command to go on\n",
                 s.name.c_str(), todo.size() - done - failed);
    return kExitInterrupted;
  }
  if (failed + stuck) {
    std::string list;
    for (const std::string& f : failures) list += (list.empty() ? "" : " ") + f;
    std::fprintf(stderr, "bp2d sweep %s: %zu members failed (%s); their logs are in %s\n", s.name.c_str(), failed + stuck,
                 list.c_str(), (dir / "logs").c_str());
    return kExitFailed;
  }
  return kExitCompleted;
}

// `bp2d sweep --member DIR/NNNN`: one member run as the local pool runs it (resumed when it can
// be, again from the start when the resume is refused), for a Slurm array task. Its exit code is
// the run's; a SIGTERM (scancel) or SIGINT reaches the run, which stops with a checkpoint.
int run_member(fs::path member, const std::string& exe) {
  if (member.filename().empty()) member = member.parent_path();  // DIR/NNNN/
  const fs::path dir = member.parent_path().empty() ? fs::path(".") : member.parent_path();
  const std::string folder = member.filename().string();
  const Recorded r = read_record(dir);
  if (std::none_of(r.members.begin(), r.members.end(), [&](const auto& m) { return m.first == folder; }))
    refuse("--member " + clip(member.string(), 200) + ": not a member of the sweep in " + clip(dir.string(), 200) +
           "; give DIR/NNNN of one of its members");
  if (!wait_for_runs(dir, {folder}, r.name).empty()) {
    std::fprintf(stderr, "bp2d sweep %s: %s\n", r.name.c_str(), still_locked(dir, folder).c_str());
    return kExitFailed;
  }
  const MemberState st = member_state(dir, folder);
  if (st.status == "completed") {
    std::fprintf(stderr, "bp2d sweep %s: member %s already completed\n", r.name.c_str(), folder.c_str());
    return kExitCompleted;
  }
  if (!st.own) std::fprintf(stderr, "bp2d sweep %s: member %s: %s; running it again\n", r.name.c_str(), folder.c_str(), st.status.c_str());
  const fs::path log = dir / "logs" / (folder + ".log");
  SignalGuard signals;
  for (bool fresh = false;; fresh = true) {
    const Attempt a = attempt_for(exe, dir, folder, st, fresh);
    if (a.resume) std::fprintf(stderr, "bp2d sweep %s: member %s: continuing its %s run (bp2d --resume)\n", r.name.c_str(), folder.c_str(), st.status.c_str());
    const pid_t pid = spawn_member(a, log, r.name);
    int wstatus = 0;
    bool forwarded = false;
    while (::waitpid(pid, &wstatus, 0) < 0) {
      if (errno != EINTR) return kExitFailed;
      if (g_sweep_stop.load() && !forwarded) {
        ::kill(pid, SIGTERM);
        forwarded = true;
      }
    }
    const int code = WIFEXITED(wstatus) ? WEXITSTATUS(wstatus) : kExitFailed;
    if (!(a.resume && code == kExitBadInput && !g_sweep_stop.load())) {
      std::fprintf(stderr, "bp2d sweep %s: member %s: exit %d (log: %s)\n", r.name.c_str(), folder.c_str(), code, log.c_str());
      return code;
    }
    append_line(log, kResumeRefused);
    std::fprintf(stderr, "%s\n", kResumeRefused);
  }
}

// ---- Slurm ----

// stdout of a command; rc its exit status
std::string capture(const std::string& cmd, int& rc) {
  std::string out;
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) {
    rc = -1;
    return out;
  }
  char buf[4096];
  size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
  const int st = ::pclose(p);
  rc = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return out;
}

std::vector<std::string> read_lines(const fs::path& p) {
  std::vector<std::string> lines;
  std::ifstream in(p);
  for (std::string l; std::getline(in, l);)
    if (!l.empty()) lines.push_back(l);
  return lines;
}

// The members of earlier submissions still queued or running (squeue knows them).
std::set<std::string> queued_members(const fs::path& dir) {
  std::set<std::string> queued;
  for (const std::string& line : read_lines(dir / "slurm" / "jobs.txt")) {
    std::istringstream ls(line);
    std::string job, list;
    ls >> job >> list;
    int rc = 0;
    const std::string out = capture("squeue -h -r -j " + shell_quote(job) + " -o %K", rc);
    if (rc != 0) continue;  // a job squeue no longer knows has finished
    const std::vector<std::string> folders = read_lines(dir / "slurm" / list);
    std::istringstream os(out);
    for (std::string task; os >> task;) {
      char* end = nullptr;
      const long t = std::strtol(task.c_str(), &end, 10);
      if (end && *end == '\0' && t >= 0 && static_cast<size_t>(t) < folders.size()) queued.insert(folders[t]);
    }
  }
  return queued;
}

struct SlurmOptions {
  std::string partition, time, mem;
  int throttle = 0;
  std::vector<std::string> extra;
  bool wait = false;
};

int submit_slurm(const Sweep& s, const fs::path& dir, const std::string& exe, SlurmOptions o, bool quiet) {
  auto from_sweep = [&](std::string& v, const char* key) {
    if (v.empty() && s.slurm.contains(key)) v = s.slurm[key].is_string() ? s.slurm[key].get<std::string>() : s.slurm[key].dump();
  };
  from_sweep(o.partition, "partition");
  from_sweep(o.time, "time");
  from_sweep(o.mem, "mem");
  if (o.throttle == 0 && s.slurm.contains("throttle") && s.slurm["throttle"].is_number_integer())
    o.throttle = s.slurm["throttle"].get<int>();
  fs::create_directories(dir / "slurm");
  const std::set<std::string> queued = queued_members(dir);
  std::vector<std::string> todo;
  for (const SweepMember& m : s.members)
    if (member_status(dir, m.folder) != "completed" && !queued.count(m.folder)) todo.push_back(m.folder);
  const std::set<std::string> locked = wait_for_runs(dir, todo, s.name);  // runs of no array task, stopping
  for (const std::string& f : locked) std::fprintf(stderr, "bp2d sweep %s: %s\n", s.name.c_str(), still_locked(dir, f).c_str());
  todo.erase(std::remove_if(todo.begin(), todo.end(), [&](const std::string& f) { return locked.count(f) || member_status(dir, f) == "completed"; }),
             todo.end());
  if (todo.empty()) {
    if (!quiet)
      std::fprintf(stderr, "bp2d sweep %s: nothing to submit (%zu completed, %zu queued or running)\n", s.name.c_str(),
                   s.members.size() - queued.size(), queued.size());
    return collect(dir, quiet);
  }
  int k = 0;
  while (fs::exists(dir / "slurm" / ("submit_" + std::to_string(k) + ".txt"))) ++k;
  const std::string tag = "submit_" + std::to_string(k);
  const fs::path list = fs::absolute(dir / "slurm" / (tag + ".txt")), script = fs::absolute(dir / "slurm" / (tag + ".sh"));
  const fs::path adir = fs::absolute(dir);
  std::string lines;
  for (const std::string& f : todo) lines += f + "\n";
  write_atomic(list, lines);
  // each array task runs one member as the local pool does (bp2d sweep --member: resumed when it
  // can be, its output appended to logs/NNNN.log)
  const std::string body =
      "#!/bin/sh\n"
      "# bp2d sweep " + s.name + ", " + tag + ": array task i runs the member on line i+1 of " + tag + ".txt\n"
      "folder=$(sed -n \"$((SLURM_ARRAY_TASK_ID + 1))p\" " + shell_quote(list.string()) + ")\n"
      "exec " + shell_quote(fs::absolute(exe).string()) + " sweep --member " + shell_quote(adir.string() + "/") +
      "\"$folder\" --bp2d " + shell_quote(fs::absolute(exe).string()) + "\n";
  write_atomic(script, body);
  fs::permissions(script, fs::perms::owner_all | fs::perms::group_read | fs::perms::others_read);
  std::string array = "0-" + std::to_string(todo.size() - 1);
  if (o.throttle > 0) array += "%" + std::to_string(o.throttle);
  std::string cmd = "sbatch --parsable --array=" + array + " --job-name=" + shell_quote("bp2d-" + s.name) +
                    " --output=" + shell_quote((adir / "logs" / "slurm_%A_%a.log").string()) +
                    " --chdir=" + shell_quote(adir.string());
  if (!o.partition.empty()) cmd += " --partition=" + shell_quote(o.partition);
  if (!o.time.empty()) cmd += " --time=" + shell_quote(o.time);
  if (!o.mem.empty()) cmd += " --mem=" + shell_quote(o.mem);
  for (const std::string& e : o.extra) cmd += " " + shell_quote(e);
  if (o.wait) cmd += " --wait";
  cmd += " " + shell_quote(script.string());
  int rc = 0;
  std::string out = capture(cmd, rc);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\r')) out.pop_back();
  const std::string job = out.substr(0, out.find_first_of(";\n"));
  if (!job.empty() && std::all_of(job.begin(), job.end(), ::isdigit)) {
    std::ofstream jobs(dir / "slurm" / "jobs.txt", std::ios::app);
    jobs << job << " " << tag << ".txt\n";
  }
  if (rc != 0 && !(o.wait && !job.empty() && std::all_of(job.begin(), job.end(), ::isdigit))) {
    std::fprintf(stderr, "bp2d sweep %s: error: sbatch failed (exit %d): %s\n", s.name.c_str(), rc,
                 clip(out, 300).c_str());
    return kExitFailed;
  }
  if (!quiet)
    std::fprintf(stderr, "bp2d sweep %s: submitted %zu members as Slurm job %s (--array=%s); bp2d sweep --collect %s\n",
                 s.name.c_str(), todo.size(), job.c_str(), array.c_str(), dir.c_str());
  if (!o.wait) return kExitCompleted;
  collect(dir, quiet);
  for (const std::string& f : todo)
    if (member_status(dir, f) != "completed") return kExitFailed;
  return locked.empty() ? kExitCompleted : kExitFailed;
}

std::string self_exe() {
  std::error_code ec;
  const fs::path p = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string("bp2d") : p.string();
}

int bad_input(const std::string& msg) {
  std::fprintf(stderr, "bp2d: error: %s\n", CaseError(msg).what());
  return kExitBadInput;
}

}  // namespace

int sweep_main(int argc, const char* const* argv) {
  std::string sweep_path, out, collect_dir, member, exe = self_exe();
  int jobs = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  bool quiet = false, dry_run = false, slurm = false;
  SlurmOptions so;
  for (int a = 2; a < argc; ++a) {
    const std::string arg = argv[a];
    std::string argv_rest;
    auto value = [&](const std::string& what) -> std::string {
      if (!argv_rest.empty()) {
        ++a;
        return argv_rest;
      }
      const std::string flag = arg.substr(0, arg.find('='));
      if (arg.find('=') != std::string::npos && arg.rfind("--", 0) == 0) return arg.substr(arg.find('=') + 1);
      if (a + 1 >= argc) throw CaseError(flag + " needs " + what);
      return argv[++a];
    };
    std::string flag = arg.rfind("--", 0) == 0 ? arg.substr(0, arg.find('=')) : arg;
    if (arg.size() > 2 && arg.rfind("-j", 0) == 0) {  // -j4
      flag = "-j";
      --a;
      argv_rest = arg.substr(2);
    }
    try {
      if (flag == "--help" || flag == "-h") {
        std::fputs(kSweepUsage, stdout);
        return 0;
      } else if (flag == "--out") {
        out = value("a folder, e.g. --out out/my_sweep");
      } else if (flag == "--member") {
        member = value("a member's folder, e.g. --member out/my_sweep/0003");
      } else if (flag == "--collect") {
        collect_dir = value("the sweep's folder, e.g. --collect out/my_sweep");
      } else if (flag == "-j" || flag == "--jobs") {
        const std::string v = value("a count, e.g. -j 4");
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end || n < 1 || n > 4096) return bad_input("-j " + clip(v) + ": needs a whole number from 1 to 4096, e.g. -j 4");
        jobs = static_cast<int>(n);
      } else if (flag == "--throttle") {
        const std::string v = value("a count, e.g. --throttle 8");
        char* end = nullptr;
        const long n = std::strtol(v.c_str(), &end, 10);
        if (v.empty() || *end || n < 1 || n > 100000) return bad_input("--throttle " + clip(v) + ": needs a whole number >= 1, e.g. --throttle 8");
        so.throttle = static_cast<int>(n);
      } else if (flag == "--partition") {
        so.partition = value("a partition name");
      } else if (flag == "--time") {
        so.time = value("a time limit, e.g. --time 01:00:00");
      } else if (flag == "--mem") {
        so.mem = value("a memory size, e.g. --mem 2G");
      } else if (flag == "--sbatch-arg") {
        so.extra.push_back(value("an sbatch argument, e.g. --sbatch-arg=--account=proj"));
      } else if (flag == "--bp2d") {
        exe = value("the bp2d executable");
      } else if (flag == "--slurm") {
        slurm = true;
      } else if (flag == "--wait") {
        so.wait = true;
      } else if (flag == "--quiet" || flag == "-q") {
        quiet = true;
      } else if (flag == "--dry-run") {
        dry_run = true;
      } else if (!arg.empty() && arg[0] == '-') {
        return bad_input("unknown option " + clip(arg) + " for bp2d sweep; see bp2d sweep --help");
      } else if (sweep_path.empty()) {
        sweep_path = arg;
      } else {
        return bad_input("more than one sweep file (" + clip(sweep_path) + ", " + clip(arg) + "); give one");
      }
    } catch (const CaseError& e) {
      return bad_input(e.what());
    }
  }
  try {
    if (!member.empty()) {
      if (!sweep_path.empty() || !collect_dir.empty()) return bad_input("--member runs one member; give it alone (with --bp2d)");
      return run_member(fs::path(member), exe);
    }
    if (!collect_dir.empty()) {
      if (!sweep_path.empty()) return bad_input("--collect takes the sweep's folder, not a sweep file; drop " + clip(sweep_path));
      const fs::path dir(collect_dir);
      (void)read_record(dir);  // refused before any file is made in a folder that is no sweep
      SweepLock lock(dir);
      return collect(dir, quiet);
    }
    if (sweep_path.empty()) return bad_input("no sweep file; usage: bp2d sweep SWEEP.json --out DIR (see bp2d sweep --help)");
    const Sweep s = expand_sweep(sweep_path);
    const fs::path dir = out.empty() ? fs::path("out") / s.name : fs::path(out);
    if (!path_exists(exe) || access(exe.c_str(), X_OK) != 0)
      return bad_input("--bp2d " + clip(exe, 200) + ": not an executable; give the bp2d binary");
    prepare_folder(s, dir);
    SweepLock lock(dir);
    if (dry_run) {
      for (const SweepMember& m : s.members)
        std::printf("%s %s %s\n", m.folder.c_str(), member_status(dir, m.folder).c_str(), param_text(m.params).c_str());
      return collect(dir, true, /*plots=*/false);
    }
    if (slurm) return submit_slurm(s, dir, exe, so, quiet);
    return run_local(s, dir, exe, jobs, quiet);
  } catch (const CaseError& e) {
    return bad_input(e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bp2d: error: %s\n", CaseError(e.what()).what());
    return kExitFailed;
  }
}

}  // namespace bp2d
