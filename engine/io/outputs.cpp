// SPDX-License-Identifier: MIT
#include "engine/io/outputs.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "engine/io/manifest.h"
#include "engine/io/run_format.h"
#include "engine/run/run_folder.h"
#include "engine/io/write_atomic.h"

namespace bp2d {
namespace {

// cracks.csv's mode: shear for a beam the cohesive law removed mostly by mode II (broken_in_shear)
const char* mode_name(const State& s, const BreakEvent& e) {
  if (e.mode == BeamStatus::broken_compression) return "compression";
  return broken_in_shear(s, e.beam) ? "shear" : "tension";
}

}  // namespace

OutputError::OutputError(const std::string& file, int err)
    : std::runtime_error(file + ": " + (err ? std::strerror(err) : "write failed")) {}

OutputWriter::OutputWriter(RunFolder& folder, const Model& m) : folder_(folder), dir_(folder.dir()) {
  const std::string& dir = dir_;
  folder_.will_write("snapshots/index.csv");
  std::error_code ec;
  std::filesystem::create_directories(dir + "/snapshots", ec);
  if (ec) throw OutputError(dir + "/snapshots", ec.value());
  auto open = [&](HashedFile& f, const char* name) {
    folder_.will_write(name);
    f.create(dir + "/" + name);
  };
  open(curve_, "curve.csv");
  curve_ << "step,time_s,displacement_m,load_N,stress_Pa,broken_beams,kinetic_energy_J" << (m.cmod_left >= 0 ? ",cmod_m" : "")
         << (m.lateral_columns ? ",lateral_stress_Pa,lateral_strain" : "");
  for (const std::string& g : m.curve_groups) curve_ << ',' << g << "_fx_N," << g << "_fy_N," << g << "_ux_m," << g << "_uy_m";
  if (m.damage_law()) curve_ << ",beams_damaged,beams_softened,damage_I_J,damage_II_J,beams_damaged_shear";
  curve_ << '\n';
  curve_.flush_checked();
  open(energy_, "energy.csv");
  energy_ << "step,time_s,work_J,beam_elastic_J,contact_elastic_J,kinetic_J,damping_J,friction_J,dashpot_J,"
             "released_J,released_into_contacts_J," << (m.damage_law() ? "damage_J," : "") << "residual_J\n";
  energy_.flush_checked();
  open(events_, "events.csv");
  events_ << "id,step,last_step,time_s,x_m,y_m,breaks,energy_J,magnitude,mode,moment_Nm,moment_magnitude\n";
  events_.flush_checked();
  open(cracks_, "cracks.csv");
  cracks_ << "step,time_s,displacement_m,beam,i,j,x_m,y_m,type,mode,sigma_Pa,strength_Pa\n";
  cracks_.flush_checked();
  open(fractal_, "fractal.csv");
  fractal_ << "displacement_m,load_N,stage,D,r2,n_boxes_min,n_boxes_max,eps_min_m,eps_max_m,sizes\n";
  fractal_.flush_checked();
  open(fractal_boxes_, "fractal_boxes.csv");
  fractal_boxes_ << "stage,displacement_m,eps_m,boxes\n";
  fractal_boxes_.flush_checked();
  open(index_, "snapshots/index.csv");
  index_ << "index,step,time_s,displacement_m,load_N,broken_beams,file\n";
  index_.flush_checked();
  folder_.will_write("model.bin");
  model_hash_ = write_model_file(dir + "/model.bin", m);
}

namespace {

// snap_NNNN.bin (a path built from a folder of any length: no fixed buffer)
std::string snapshot_name(int k) {
  char name[32];
  std::snprintf(name, sizeof name, "snap_%04d.bin", k);
  return name;
}

struct StreamedFile {
  const char* name;
  uint64_t OutputOffsets::*size;
};
constexpr StreamedFile kStreamed[] = {{"curve.csv", &OutputOffsets::curve},
                                      {"cracks.csv", &OutputOffsets::cracks},
                                      {"fractal.csv", &OutputOffsets::fractal},
                                      {"fractal_boxes.csv", &OutputOffsets::fractal_boxes},
                                      {"snapshots/index.csv", &OutputOffsets::index},
                                      {"energy.csv", &OutputOffsets::energy},
                                      {"events.csv", &OutputOffsets::events}};

}  // namespace

std::string OutputWriter::resume_problem(const std::string& dir, const OutputOffsets& at) {
  for (size_t k = 0; k < std::size(kStreamed); ++k) {
    const StreamedFile& f = kStreamed[k];
    const std::string path = dir + "/" + f.name;
    std::error_code ec;
    const auto now = std::filesystem::file_size(path, ec);
    if (ec) return path + ": " + ec.message();
    if (now < at.*f.size)
      return path + " has " + std::to_string(now) + " bytes, fewer than the " + std::to_string(at.*f.size) +
             " the checkpoint has written: changed since";
    unsigned long long h = 0;
    if (!hash_file(path, h, static_cast<long long>(at.*f.size)) || h != at.hash[k])
      return path + ": its first " + std::to_string(at.*f.size) + " bytes are not the ones the run wrote: changed since";
  }
  if (at.snapshot_hash.size() != static_cast<size_t>(at.snapshots)) return dir + ": the checkpoint's snapshot list is cut";
  for (int k = 0; k < at.snapshots; ++k) {
    const std::string name = dir + "/snapshots/" + snapshot_name(k);
    unsigned long long h = 0;
    std::error_code ec;
    if (!std::filesystem::exists(std::filesystem::symlink_status(name, ec))) return name + " is missing";
    if (!hash_file(name, h) || h != at.snapshot_hash[k]) return name + " is not the snapshot the run wrote: changed since";
  }
  return {};
}

OutputWriter::OutputWriter(RunFolder& folder, const OutputOffsets& at, const Model& m)
    : folder_(folder), dir_(folder.dir()), snapshots_(at.snapshots), snapshot_hash_(at.snapshot_hash), model_hash_(at.model_hash) {
  const std::string& dir = dir_;
  const auto streams = streamed();
  for (size_t k = 0; k < std::size(kStreamed); ++k) streams[k]->reopen(dir + "/" + kStreamed[k].name, at.*kStreamed[k].size, at.hash[k]);
  // snapshots past the checkpoint's are written again
  std::error_code ec;
  for (int k = at.snapshots;; ++k) {
    const std::string name = dir + "/snapshots/" + snapshot_name(k);
    if (!std::filesystem::remove(name, ec)) break;
  }
  // model.bin is made from the model: a missing or changed one is written again, the same bytes
  unsigned long long h = 0;
  if (!hash_file(dir + "/model.bin", h) || h != at.model_hash) {
    folder_.will_write("model.bin");
    if (write_model_file(dir + "/model.bin", m) != at.model_hash)
      throw OutputError(dir + "/model.bin", EINVAL);  // the model is not the run's: model_hash said otherwise
    rewrote_model = true;
  }
}

std::array<HashedFile*, 7> OutputWriter::streamed() {
  return {&curve_, &cracks_, &fractal_, &fractal_boxes_, &index_, &energy_, &events_};
}

void OutputWriter::close_checked() {
  for (HashedFile* f : streamed()) f->close_checked();
}

OutputOffsets OutputWriter::offsets() {
  OutputOffsets at;
  const auto streams = streamed();
  for (size_t k = 0; k < std::size(kStreamed); ++k) {
    at.*kStreamed[k].size = streams[k]->bytes();
    at.hash[k] = streams[k]->hash();
  }
  at.snapshots = snapshots_;
  at.snapshot_hash = snapshot_hash_;
  at.model_hash = model_hash_;
  return at;
}

void OutputWriter::curve(const CurveRow& r) {
  curve_ << r.step << ',' << r.time_s << ',' << r.displacement_m << ',' << r.load_N << ',' << r.stress_Pa << ','
         << r.broken_beams << ',' << r.kinetic_energy_J;
  if (!std::isnan(r.cmod_m)) curve_ << ',' << r.cmod_m;
  if (!std::isnan(r.lateral_stress_Pa)) curve_ << ',' << r.lateral_stress_Pa << ',' << r.lateral_strain;
  for (double v : r.groups) curve_ << ',' << v;
  if (r.damage)
    curve_ << ',' << r.beams_damaged << ',' << r.beams_softened << ',' << r.damage_I_J << ',' << r.damage_II_J << ','
           << r.beams_damaged_shear;
  curve_ << '\n';
  curve_.flush_checked();
  if (!r.energy.valid) return;
  const EnergyRow& e = r.energy;
  energy_ << r.step << ',' << r.time_s << ',' << e.work << ',' << e.beam_elastic << ',' << e.contact_elastic << ','
          << e.kinetic << ',' << e.damping << ',' << e.friction << ',' << e.dashpot << ',' << e.released << ','
          << e.into_contacts << ',';
  if (e.has_damage) energy_ << e.damage << ',';  // failure.law "cohesive" only
  energy_ << e.residual() << '\n';
  energy_.flush_checked();
}

void with_damage(const State& s, CurveRow& row) {
  if (s.beam_damage.empty()) return;
  row.damage = true;
  row.beams_damaged = row.beams_softened = row.beams_damaged_shear = 0;
  row.damage_I_J = row.damage_II_J = 0;
  for (size_t b = 0; b < s.beam_damage.size(); ++b) {  // in beam order: the same sums on any thread count
    if (s.beam_status[b] == BeamStatus::intact) {
      row.beams_damaged += s.beam_damage[b] > 0;
      row.beams_softened += s.beam_damage[b] >= 0.5;
      row.beams_damaged_shear += s.beam_damage[b] > 0 && broken_in_shear(s, int(b));
    }
    row.damage_I_J += s.beam_dissipated[b] - s.beam_dissipated_II[b];
    row.damage_II_J += s.beam_dissipated_II[b];
  }
}

void OutputWriter::event(const AeEvent& e) {
  events_ << e.id << ',' << e.first_step << ',' << e.last_step << ',' << e.time_s << ',' << e.x() << ',' << e.y() << ','
          << e.breaks << ',' << e.energy << ',' << e.magnitude() << ',' << e.mode() << ',' << e.moment() << ','
          << e.moment_mag() << '\n';
  events_.flush_checked();
}

void OutputWriter::cracks(const Model& m, const State& s, const std::vector<BreakEvent>& events) {
  for (const BreakEvent& e : events) {
    const int i = m.b_i[e.beam], j = m.b_j[e.beam];
    const double x = m.origin_x + 0.5 * (m.p_x0[i] + s.ux[i] + m.p_x0[j] + s.ux[j]);
    const double y = m.origin_y + 0.5 * (m.p_y0[i] + s.uy[i] + m.p_y0[j] + s.uy[j]);
    // the beam's own strength in the mode that broke it (the strength law's scatter included)
    const double strength = e.mode == BeamStatus::broken_compression ? m.beam_compressive(e.beam) : m.beam_tensile(e.beam);
    cracks_ << s.step << ',' << s.time << ',' << s.platen_displacement << ',' << e.beam << ',' << i << ',' << j << ','
            << x << ',' << y << ',' << to_string(m.b_type[e.beam]) << ',' << mode_name(s, e) << ',' << e.sigma << ','
            << strength << '\n';
  }
  if (!events.empty()) cracks_.flush_checked();
}

void OutputWriter::snapshot(const Model& m, const State& s) {
  const std::string name = snapshot_name(snapshots_);
  const std::string path = dir_ + "/snapshots/" + name;
  folder_.will_write(std::string("snapshots/") + name);
  HashedFile o;
  o.create(path);
  static_assert(sizeof(BeamStatus) == 1);
  // State has the snapshot's fields, by their names
  run_format::write_snapshot(o, s, static_cast<uint32_t>(m.np()), static_cast<uint32_t>(m.nb()));
  o.close_checked();
  snapshot_hash_.push_back(o.hash());
  // listed only once whole: the index never names a cut snapshot
  index_ << snapshots_ << ',' << s.step << ',' << s.time << ',' << s.platen_displacement << ',' << s.load << ','
         << s.broken_beams << ",snapshots/" << name << '\n';
  index_.flush_checked();
  ++snapshots_;
}

void OutputWriter::fractal(double displacement, double load, const std::string& stage, const FractalDimension& f) {
  fractal_ << displacement << ',' << load << ',' << stage << ',' << f.D << ',' << f.r2 << ',' << f.n_boxes_min << ','
           << f.n_boxes_max << ',' << f.eps_min << ',' << f.eps_max << ',' << f.sizes << '\n';
  fractal_.flush_checked();
  for (const BoxCount& c : f.counts) fractal_boxes_ << stage << ',' << displacement << ',' << c.eps << ',' << c.boxes << '\n';
  fractal_boxes_.flush_checked();
}

void write_json_atomic(const std::string& path, const nlohmann::json& j) { write_atomic(path, j.dump(2) + '\n'); }

namespace {

// a summary.json the run will write again (status running, or rendering): not fsynced
Sync summary_sync(const nlohmann::json& j) {
  const auto it = j.find("status");
  const bool progress = it != j.end() && it->is_string() && (*it == "running" || *it == "rendering");
  return progress ? Sync::none : Sync::file;
}

}  // namespace

void write_summary(const std::string& path, const nlohmann::json& j) {
  try {
    write_atomic(path, j.dump(2) + '\n', summary_sync(j));
  } catch (const OutputError& first) {
    std::error_code ec;
    std::filesystem::remove(path + ".tmp", ec);
    const std::string text = j.dump(2) + '\n';
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC | O_NOFOLLOW);
    if (fd < 0) throw first;
    const bool ok = ::pwrite(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size()) &&
                    ::ftruncate(fd, static_cast<off_t>(text.size())) == 0;
    ::close(fd);
    if (!ok) throw first;
  }
}

void OutputWriter::write_json(const std::string& name, const nlohmann::json& j) { write_json_atomic(dir_ + "/" + name, j); }

void OutputWriter::summary(const nlohmann::json& j) { write_summary(dir_ + "/summary.json", j); }

uint64_t write_model_file(const std::string& path, const Model& m) {
  const double ox = m.origin_x, oy = m.origin_y;
  auto shifted = [](const std::vector<double>& v, double by) {
    std::vector<double> w(v);
    for (double& x : w) x += by;
    return w;
  };
  run_format::ModelFile f;
  f.thickness = m.thickness, f.left = ox + m.left, f.right = ox + m.right, f.bottom = oy + m.bottom, f.top = oy + m.top;
  f.nominal_width = m.nominal_width, f.nominal_height = m.nominal_height;
  f.x0 = shifted(m.p_x0, ox), f.y0 = shifted(m.p_y0, oy), f.radius = m.p_radius;
  for (ParticleType t : m.p_type) f.particle_type.push_back(static_cast<uint8_t>(t));
  f.beam_i = m.b_i, f.beam_j = m.b_j;
  for (BeamType t : m.b_type) f.beam_type.push_back(static_cast<uint8_t>(t));
  f.void_x = shifted(m.void_x, ox), f.void_y = shifted(m.void_y, oy), f.void_r = m.void_r;
  HashedFile o;
  o.create(path);
  run_format::write_model(o, f);
  o.close_checked();
  return o.hash();
}

}  // namespace bp2d
