// SPDX-License-Identifier: MIT
#include "engine/setup/packing_file.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <unordered_map>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/setup/specimen.h"

namespace bp2d {
namespace {

constexpr size_t kMaxPackingBytes = 512u << 20;

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cell;
  std::istringstream in(line);
  while (std::getline(in, cell, ',')) out.push_back(trim(cell));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

}  // namespace

void parse_packing_csv(const std::string& text, const std::string& key, ImportedPacking& p) {
  p.x.clear(), p.y.clear(), p.r.clear(), p.phase.clear(), p.tag.clear();
  int col_x = 0, col_y = 1, col_r = 2, col_phase = -1, col_tag = -1;
  size_t columns = 0;
  bool header_seen = false;
  std::istringstream in(text);
  std::string line;
  for (int row = 1; std::getline(in, line); ++row) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string at = key + ": row " + std::to_string(row);
    std::vector<std::string> cells = split(t);
    if (!header_seen && p.x.empty() && std::isalpha(static_cast<unsigned char>(t[0]))) {  // a header names the columns
      header_seen = true;
      col_x = col_y = col_r = -1;
      for (size_t k = 0; k < cells.size(); ++k) {
        const std::string& n = cells[k];
        int* slot = n == "x" ? &col_x : n == "y" ? &col_y : n == "r" ? &col_r : n == "phase" ? &col_phase : n == "tag" ? &col_tag : nullptr;
        if (!slot) throw CaseError(at + ": unknown column \"" + clip(n) + "\"; the columns are x, y, r [m] and optionally phase, tag");
        if (*slot >= 0) throw CaseError(at + ": column \"" + n + "\" appears twice");
        *slot = static_cast<int>(k);
      }
      if (col_x < 0 || col_y < 0 || col_r < 0) throw CaseError(at + ": the header needs the columns x, y and r [m]");
      columns = cells.size();
      continue;
    }
    if (columns == 0) columns = cells.size() >= 3 && cells.size() <= 5 ? cells.size() : 3;
    if (!header_seen && columns >= 4) col_phase = 3;
    if (!header_seen && columns == 5) col_tag = 4;
    if (cells.size() != columns)
      throw CaseError(at + ": has " + std::to_string(cells.size()) + " fields, the file's rows have " + std::to_string(columns));
    auto number = [&](int c, const char* name) {
      const std::string& s = cells[c];
      char* end = nullptr;
      const double v = std::strtod(s.c_str(), &end);
      if (s.empty() || *end != '\0' || !std::isfinite(v))
        throw CaseError(at + ": " + name + " is not a finite number, got \"" + clip(s) + "\"");
      return v;
    };
    const double x = number(col_x, "x"), y = number(col_y, "y"), r = number(col_r, "r");
    if (!(r > 0)) throw CaseError(at + ": r must be > 0 [m], got " + cells[col_r]);
    if (std::abs(x) > kMaxOrigin || std::abs(y) > kMaxOrigin || r > kMaxOrigin) throw CaseError(at + ": must be within 1e6 m");
    DiscPhase ph = DiscPhase::matrix;
    if (col_phase >= 0) {
      const std::string& s = cells[col_phase];
      if (s == "matrix") ph = DiscPhase::matrix;
      else if (s == "reinforcing") ph = DiscPhase::reinforcing;
      else if (s == "void") ph = DiscPhase::void_;
      else throw CaseError(at + ": phase must be matrix, reinforcing or void, got \"" + clip(s) + "\"");
    }
    if (col_tag >= 0) {
      const double v = number(col_tag, "tag");
      if (std::floor(v) != v || std::abs(v) > 2e9) throw CaseError(at + ": tag must be an integer, got " + cells[col_tag]);
      p.tag.push_back(static_cast<int32_t>(v));
    }
    p.x.push_back(x), p.y.push_back(y), p.r.push_back(r), p.phase.push_back(ph);
    if (p.x.size() > static_cast<size_t>(kMaxParticles)) throw CaseError(at + ": more discs than the cap of 5e7");
  }
  if (p.x.size() < 3) throw CaseError(key + ": holds " + std::to_string(p.x.size()) + " discs; a packing needs at least 3 rows x, y, r [m]");
}

void read_packing_file(const std::string& path, const std::string& key, ImportedPacking& p) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaseError(key + ": cannot open " + clip(path, 200) + "; the path is relative to the case file");
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0);
  if (size < 0 || static_cast<uint64_t>(size) > kMaxPackingBytes) throw CaseError(key + ": " + clip(path, 200) + " is over 512 MiB");
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), size);
  parse_packing_csv(text, key, p);
}

void check_packing_overlaps(const ImportedPacking& p, const std::string& key) {
  double r_max = 0;
  for (double r : p.r) r_max = std::max(r_max, r);
  const double cell = 2 * r_max;
  std::unordered_map<int64_t, std::vector<int>> cells;
  auto c = [&](double v) { return static_cast<int64_t>(std::floor(v / cell)); };
  auto k = [](int64_t a, int64_t b) { return (a << 32) ^ (b & 0xffffffff); };
  for (size_t i = 0; i < p.x.size(); ++i) cells[k(c(p.x[i]), c(p.y[i]))].push_back(static_cast<int>(i));
  for (size_t i = 0; i < p.x.size(); ++i)
    for (int64_t dx = -1; dx <= 1; ++dx)
      for (int64_t dy = -1; dy <= 1; ++dy) {
        auto it = cells.find(k(c(p.x[i]) + dx, c(p.y[i]) + dy));
        if (it == cells.end()) continue;
        for (int j : it->second) {
          if (j <= static_cast<int>(i)) continue;
          const double sum = p.r[i] + p.r[j], dist = std::hypot(p.x[j] - p.x[i], p.y[j] - p.y[i]);
          if (sum - dist > p.overlap_tolerance * sum)
            throw CaseError(key + ": discs " + std::to_string(i + 1) + " and " + std::to_string(j + 1) + " (in file order) overlap by " +
                            std::to_string((sum - dist) / sum) + " of their radii's sum, over specimen.packing.overlap_tolerance (" +
                            std::to_string(p.overlap_tolerance) + "); move them apart or raise the tolerance");
        }
      }
}

int export_packing_main(int argc, const char* const* argv) {
  auto bad = [](const std::string& m) {
    std::fprintf(stderr, "bp2d export-packing: %s\n", CaseError(m).what());
    return 2;
  };
  if (argc != 4 || std::string(argv[2]).rfind("-", 0) == 0)
    return bad("usage: bp2d export-packing OUTDIR discs.csv (OUTDIR: a run folder with model.bin)");
  const std::string dir = argv[2], out = argv[3];
  std::ifstream in(dir + "/model.bin", std::ios::binary);
  if (!in) return bad(dir + "/model.bin: cannot open; give a run folder (bp2d CASE --out OUTDIR writes it)");
  char magic[8];
  uint32_t np = 0, nb = 0;
  double head[7];
  in.read(magic, 8);
  in.read(reinterpret_cast<char*>(&np), 4);
  in.read(reinterpret_cast<char*>(&nb), 4);
  in.read(reinterpret_cast<char*>(head), sizeof head);
  if (!in || std::memcmp(magic, "BP2DMOD1", 8) != 0 || np > kMaxParticles)
    return bad(dir + "/model.bin: not a bp2d model file");
  std::vector<double> x(np), y(np), r(np);
  std::vector<uint8_t> type(np);
  in.read(reinterpret_cast<char*>(x.data()), np * 8);
  in.read(reinterpret_cast<char*>(y.data()), np * 8);
  in.read(reinterpret_cast<char*>(r.data()), np * 8);
  in.read(reinterpret_cast<char*>(type.data()), np);
  if (!in) return bad(dir + "/model.bin: cut short");
  // model.bin holds world coordinates: the case's origin off again
  double ox = 0, oy = 0;
  try {
    const nlohmann::json c = read_json_file(dir + "/case.json");
    ox = c.at("specimen").value("origin_x", 0.0), oy = c.at("specimen").value("origin_y", 0.0);
  } catch (const std::exception& e) {
    return bad(dir + "/case.json: cannot read the specimen's origin (" + std::string(e.what()) + ")");
  }
  std::FILE* f = std::fopen(out.c_str(), "w");
  if (!f) return bad(out + ": cannot write (" + std::strerror(errno) + ")");
  std::fprintf(f, "x,y,r,phase\n");
  for (uint32_t p = 0; p < np; ++p)
    std::fprintf(f, "%.17g,%.17g,%.17g,%s\n", x[p] - ox, y[p] - oy, r[p], type[p] == 1 ? "reinforcing" : "matrix");
  if (std::fclose(f) != 0) return bad(out + ": write failed");
  std::fprintf(stderr, "bp2d export-packing: %u discs from %s/model.bin to %s\n", np, dir.c_str(), out.c_str());
  return 0;
}

}  // namespace bp2d
