// SPDX-License-Identifier: MIT
#include "render/run_files.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <sstream>

namespace bp2d::render {
namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunFileError("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// little-endian reader over a byte string; the build host is little-endian like the writer
class Cursor {
 public:
  Cursor(const std::string& bytes, const std::string& path) : b_(bytes), path_(path) {}
  void need(size_t n, const char* what) const {
    if (n > b_.size() - pos_)
      throw RunFileError(path_ + ": truncated in " + what + " (file has " + std::to_string(b_.size()) + " bytes)");
  }
  template <class T>
  T get(const char* what) {
    need(sizeof(T), what);
    T v;
    std::memcpy(&v, b_.data() + pos_, sizeof(T));
    pos_ += sizeof(T);
    return v;
  }
  template <class T>
  void array(std::vector<T>& v, size_t n, const char* what) {
    if (n > (b_.size() - pos_) / sizeof(T)) need(n * sizeof(T), what);
    v.resize(n);
    if (n) std::memcpy(v.data(), b_.data() + pos_, n * sizeof(T));
    pos_ += n * sizeof(T);
  }
  void magic(const char* m, const char* kind) {
    if (b_.size() < 8 || std::memcmp(b_.data(), m, 8) != 0)
      throw RunFileError(path_ + " is not a bp2d " + kind + " file (no " + m + " header)");
    pos_ = 8;
  }
  size_t left() const { return b_.size() - pos_; }

 private:
  const std::string& b_;
  const std::string& path_;
  size_t pos_ = 0;
};

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur.push_back(c);
    }
  }
  out.push_back(cur);
  return out;
}

// a CSV file by column name; rows with another field count or an unparsable number are skipped
class Csv {
 public:
  Csv(const std::string& path, std::initializer_list<const char*> required) : path_(path) {
    in_.open(path);
    if (!in_) throw RunFileError("cannot read " + path);
    std::string header;
    if (!std::getline(in_, header)) throw RunFileError(path + " is empty (no header line)");
    const auto names = split(header);
    for (size_t k = 0; k < names.size(); ++k) col_[names[k]] = k;
    ncols_ = names.size();
    for (const char* r : required)
      if (!col_.count(r)) throw RunFileError(path + ": no column " + r + " in the header");
  }
  bool next() {
    std::string line;
    while (std::getline(in_, line)) {
      if (line.empty() || line == "\r") continue;
      f_ = split(line);
      if (f_.size() == ncols_) return true;
    }
    return false;
  }
  bool num(const char* name, double& v) const {
    const std::string& s = f_[col_.at(name)];
    char* end = nullptr;
    v = std::strtod(s.c_str(), &end);
    return !s.empty() && *end == 0 && std::isfinite(v);
  }
  bool integer(const char* name, int64_t& v) const {
    const std::string& s = f_[col_.at(name)];
    char* end = nullptr;
    v = std::strtoll(s.c_str(), &end, 10);
    return !s.empty() && *end == 0;
  }
  const std::string& str(const char* name) const { return f_[col_.at(name)]; }

 private:
  std::string path_;
  std::ifstream in_;
  std::map<std::string, size_t> col_;
  size_t ncols_ = 0;
  std::vector<std::string> f_;
};

std::string find_value(const std::string& text, const std::string& key) {
  // "key": value   (value up to the next comma, brace or line end)
  const std::string q = "\"" + key + "\"";
  size_t p = text.find(q);
  if (p == std::string::npos) return {};
  p = text.find(':', p + q.size());
  if (p == std::string::npos) return {};
  ++p;
  while (p < text.size() && (text[p] == ' ' || text[p] == '\t' || text[p] == '\n' || text[p] == '\r')) ++p;
  if (p < text.size() && text[p] == '"') {
    std::string out;
    for (++p; p < text.size() && text[p] != '"'; ++p) {
      if (text[p] == '\\' && p + 1 < text.size()) ++p;
      out.push_back(text[p]);
    }
    return out;
  }
  size_t e = p;
  while (e < text.size() && text[e] != ',' && text[e] != '}' && text[e] != '\n' && text[e] != '\r') ++e;
  return text.substr(p, e - p);
}

}  // namespace

RunModel read_model(const std::string& path) {
  const std::string bytes = slurp(path);
  Cursor c(bytes, path);
  c.magic("BP2DMOD1", "model");
  RunModel m;
  const uint32_t np = c.get<uint32_t>("the counts"), nb = c.get<uint32_t>("the counts");
  for (double* v : {&m.thickness, &m.left, &m.right, &m.bottom, &m.top, &m.nominal_width, &m.nominal_height})
    *v = c.get<double>("the specimen box");
  c.array(m.x0, np, "x0");
  c.array(m.y0, np, "y0");
  c.array(m.radius, np, "radius");
  c.array(m.particle_type, np, "particle_type");
  c.array(m.beam_i, nb, "beam_i");
  c.array(m.beam_j, nb, "beam_j");
  c.array(m.beam_type, nb, "beam_type");
  const uint32_t nv = c.get<uint32_t>("nvoids");
  c.array(m.void_x, nv, "void_x");
  c.array(m.void_y, nv, "void_y");
  c.array(m.void_r, nv, "void_r");
  if (c.left() != 0) throw RunFileError(path + ": " + std::to_string(c.left()) + " bytes after the void list");
  for (uint32_t b = 0; b < nb; ++b)
    if (m.beam_i[b] < 0 || m.beam_j[b] < 0 || static_cast<uint32_t>(m.beam_i[b]) >= np ||
        static_cast<uint32_t>(m.beam_j[b]) >= np)
      throw RunFileError(path + ": beam " + std::to_string(b) + " joins a particle that does not exist");
  for (uint32_t p = 0; p < np; ++p)
    if (!std::isfinite(m.x0[p]) || !std::isfinite(m.y0[p]) || !(m.radius[p] > 0) || !std::isfinite(m.radius[p]))
      throw RunFileError(path + ": particle " + std::to_string(p) + " has a non-finite centre or radius");
  if (!(m.right > m.left) || !(m.top > m.bottom))
    throw RunFileError(path + ": the specimen box (left, right, bottom, top) is empty");
  return m;
}

RunSnapshot read_snapshot(const std::string& path, const RunModel& m) {
  const std::string bytes = slurp(path);
  Cursor c(bytes, path);
  c.magic("BP2DSNP1", "snapshot");
  RunSnapshot s;
  s.step = c.get<int64_t>("the header");
  s.time = c.get<double>("the header");
  s.platen_displacement = c.get<double>("the header");
  s.load = c.get<double>("the header");
  const uint32_t np = c.get<uint32_t>("the counts"), nb = c.get<uint32_t>("the counts");
  if (np != m.np() || nb != m.nb())
    throw RunFileError(path + ": " + std::to_string(np) + " particles and " + std::to_string(nb) +
                       " beams, but model.bin has " + std::to_string(m.np()) + " and " + std::to_string(m.nb()));
  c.array(s.ux, np, "ux");
  c.array(s.uy, np, "uy");
  c.array(s.theta, np, "theta");
  c.array(s.vx, np, "vx");
  c.array(s.vy, np, "vy");
  c.array(s.omega, np, "omega");
  c.array(s.beam_status, nb, "beam_status");
  if (c.left() != 0) throw RunFileError(path + ": " + std::to_string(c.left()) + " bytes after beam_status");
  return s;
}

std::vector<SnapshotEntry> read_snapshot_index(const std::string& path) {
  Csv csv(path, {"index", "step", "time_s", "displacement_m", "load_N", "broken_beams", "file"});
  std::vector<SnapshotEntry> out;
  while (csv.next()) {
    SnapshotEntry e;
    int64_t idx;
    if (!csv.integer("index", idx) || !csv.integer("step", e.step) || !csv.num("time_s", e.time) ||
        !csv.num("displacement_m", e.displacement) || !csv.num("load_N", e.load) ||
        !csv.integer("broken_beams", e.broken_beams) || csv.str("file").empty())
      continue;
    e.index = static_cast<int>(idx);
    e.file = csv.str("file");
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<CurveRow> read_curve(const std::string& path) {
  Csv csv(path, {"step", "displacement_m", "load_N"});
  std::vector<CurveRow> out;
  while (csv.next()) {
    CurveRow r;
    if (!csv.integer("step", r.step) || !csv.num("displacement_m", r.displacement) || !csv.num("load_N", r.load))
      continue;
    double v;
    int64_t n;
    r.time = csv.num("time_s", v) ? v : 0;
    r.stress = csv.num("stress_Pa", v) ? v : 0;
    r.broken_beams = csv.integer("broken_beams", n) ? n : 0;
    r.kinetic_energy = csv.num("kinetic_energy_J", v) ? v : 0;
    out.push_back(r);
  }
  return out;
}

std::vector<CrackRow> read_cracks(const std::string& path) {
  Csv csv(path, {"step", "displacement_m", "beam", "mode"});
  std::vector<CrackRow> out;
  while (csv.next()) {
    CrackRow r;
    int64_t beam, i = -1, j = -1;
    if (!csv.integer("step", r.step) || !csv.num("displacement_m", r.displacement) || !csv.integer("beam", beam))
      continue;
    r.beam = static_cast<int32_t>(beam);
    double v;
    r.time = csv.num("time_s", v) ? v : 0;
    if (csv.integer("i", i)) r.i = static_cast<int32_t>(i);
    if (csv.integer("j", j)) r.j = static_cast<int32_t>(j);
    r.x = csv.num("x_m", v) ? v : 0;
    r.y = csv.num("y_m", v) ? v : 0;
    r.sigma = csv.num("sigma_Pa", v) ? v : 0;
    r.type = csv.str("type");
    r.mode = csv.str("mode");
    out.push_back(std::move(r));
  }
  return out;
}

std::string read_case_name(const std::string& run_dir) {
  for (const char* f : {"/summary.json", "/case.json"}) {
    try {
      const std::string v = find_value(slurp(run_dir + f), f[1] == 's' ? "case" : "name");
      if (!v.empty()) return v;
    } catch (const RunFileError&) {
    }
  }
  return {};
}

bool read_lateral_restraint(const std::string& run_dir) {
  try {
    return find_value(slurp(run_dir + "/case.json"), "lateral_restraint") == "true";
  } catch (const RunFileError&) {
    return false;
  }
}

}  // namespace bp2d::render


namespace bp2d::render {

RunData load_run(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw NotARunError(dir + " is not a folder");
  const std::string model = dir + "/model.bin", index = dir + "/snapshots/index.csv";
  if (!fs::exists(model, ec))
    throw NotARunError(dir + " is not a bp2d run folder (no model.bin); give the folder a run wrote, e.g. out/<case name>");
  RunData run;
  run.dir = dir;
  try {
    run.model = read_model(model);
  } catch (const RunFileError& e) {
    if (std::string(e.what()).find("is not a bp2d") != std::string::npos) throw NotARunError(e.what());
    throw;
  }
  if (!fs::exists(index, ec)) throw NotARunError(dir + " is not a bp2d run folder (no snapshots/index.csv)");
  run.snapshots = read_snapshot_index(index);
  if (run.snapshots.empty()) throw RunFileError(index + " lists no snapshot; the run wrote no state yet");

  if (fs::exists(dir + "/curve.csv", ec)) {
    run.curve = read_curve(dir + "/curve.csv");
  } else {
    std::fprintf(stderr, "bp2d: warning: %s/curve.csv not found; no curve.png\n", dir.c_str());
  }
  if (fs::exists(dir + "/cracks.csv", ec)) run.cracks = read_cracks(dir + "/cracks.csv");

  run.name = read_case_name(dir);
  if (run.name.empty()) run.name = fs::path(dir).lexically_normal().filename().string();
  if (run.name.empty()) run.name = fs::absolute(dir, ec).lexically_normal().parent_path().filename().string();
  run.lateral_restraint = read_lateral_restraint(dir);

  run.break_step.assign(run.model.nb(), -1);
  int64_t first = -1;
  for (const CrackRow& c : run.cracks) {
    if (c.beam < 0 || static_cast<size_t>(c.beam) >= run.model.nb()) continue;
    int64_t& s = run.break_step[c.beam];
    if (s < 0 || c.step < s) s = c.step;
    if (first < 0 || c.step < first) first = c.step;
  }
  int64_t last = 0;
  for (const SnapshotEntry& e : run.snapshots) last = std::max(last, e.step);
  run.first_break_step = first < 0 ? 0 : first;
  run.last_step = std::max(last, run.first_break_step + 1);
  double sum = 0;
  for (double r : run.model.radius) sum += 2 * r;
  run.diameter = run.model.np() ? sum / run.model.np() : 0.01 * (run.model.right - run.model.left);
  return run;
}

RunSnapshot load_snapshot(const RunData& run, size_t k) {
  return read_snapshot(run.dir + "/" + run.snapshots.at(k).file, run.model);
}

}  // namespace bp2d::render
