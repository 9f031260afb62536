// SPDX-License-Identifier: MIT
#include "engine/outputs.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace bp2d {
namespace {

const char* mode_name(BeamStatus s) { return s == BeamStatus::broken_compression ? "compression" : "tension"; }

template <class T>
void put(std::ofstream& o, const T& v) {
  o.write(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <class T>
void put_array(std::ofstream& o, const std::vector<T>& v) {
  o.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
}

std::ofstream open(const std::string& path, std::ios::openmode mode = std::ios::out) {
  errno = 0;
  std::ofstream o(path, mode);
  if (!o) throw OutputError(path, errno);
  o.precision(17);
  return o;
}

// flush and check at once, while errno still holds the failed write's reason
void flush_checked(std::ofstream& o, const std::string& path) {
  errno = 0;
  o.flush();
  if (!o) throw OutputError(path, errno);
}

void close_checked(std::ofstream& o, const std::string& path) {
  errno = 0;
  o.close();
  if (!o) throw OutputError(path, errno);
}

}  // namespace

OutputError::OutputError(const std::string& file, int err)
    : std::runtime_error(file + ": " + (err ? std::strerror(err) : "write failed")) {}

OutputWriter::OutputWriter(const std::string& dir, const Model& m) : dir_(dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir + "/snapshots", ec);
  if (ec) throw OutputError(dir + "/snapshots", ec.value());
  curve_ = open(dir + "/curve.csv");
  curve_ << "step,time_s,displacement_m,load_N,stress_Pa,broken_beams,kinetic_energy_J" << (m.cmod_left >= 0 ? ",cmod_m" : "")
         << (m.lateral_columns ? ",lateral_stress_Pa,lateral_strain" : "") << '\n';
  flush_checked(curve_, dir + "/curve.csv");
  energy_ = open(dir + "/energy.csv");
  energy_ << "step,time_s,work_J,beam_elastic_J,contact_elastic_J,kinetic_J,damping_J,friction_J,dashpot_J,"
             "released_J,released_into_contacts_J,residual_J\n";
  flush_checked(energy_, dir + "/energy.csv");
  events_ = open(dir + "/events.csv");
  events_ << "id,step,last_step,time_s,x_m,y_m,breaks,energy_J,magnitude,mode,moment_Nm,moment_magnitude\n";
  flush_checked(events_, dir + "/events.csv");
  cracks_ = open(dir + "/cracks.csv");
  cracks_ << "step,time_s,displacement_m,beam,i,j,x_m,y_m,type,mode,sigma_Pa\n";
  flush_checked(cracks_, dir + "/cracks.csv");
  fractal_ = open(dir + "/fractal.csv");
  fractal_ << "displacement_m,load_N,stage,D,r2,n_boxes_min,n_boxes_max\n";
  flush_checked(fractal_, dir + "/fractal.csv");
  fractal_boxes_ = open(dir + "/fractal_boxes.csv");
  fractal_boxes_ << "stage,displacement_m,eps_m,boxes\n";
  flush_checked(fractal_boxes_, dir + "/fractal_boxes.csv");
  index_ = open(dir + "/snapshots/index.csv");
  index_ << "index,step,time_s,displacement_m,load_N,broken_beams,file\n";
  flush_checked(index_, dir + "/snapshots/index.csv");
  write_model_file(dir + "/model.bin", m);
}

namespace {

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
  for (const StreamedFile& f : kStreamed) {
    const std::string path = dir + "/" + f.name;
    std::error_code ec;
    const auto now = std::filesystem::file_size(path, ec);
    if (ec) return path + ": " + ec.message();
    if (now < at.*f.size)
      return path + " has " + std::to_string(now) + " bytes, fewer than the " + std::to_string(at.*f.size) +
             " the checkpoint has written: changed since";
  }
  return {};
}

OutputWriter::OutputWriter(const std::string& dir, const OutputOffsets& at) : dir_(dir), snapshots_(at.snapshots) {
  std::ofstream* streams[] = {&curve_, &cracks_, &fractal_, &fractal_boxes_, &index_, &energy_, &events_};
  for (size_t k = 0; k < std::size(kStreamed); ++k) {
    const std::string path = dir + "/" + kStreamed[k].name;
    std::error_code ec;
    std::filesystem::resize_file(path, at.*kStreamed[k].size, ec);
    if (ec) throw OutputError(path, ec.value());
    *streams[k] = open(path, std::ios::in | std::ios::out);
    streams[k]->seekp(0, std::ios::end);
    if (!*streams[k]) throw OutputError(path, errno);
  }
  // snapshots past the checkpoint's are written again
  std::error_code ec;
  for (int k = at.snapshots;; ++k) {
    char name[64];
    std::snprintf(name, sizeof name, "%s/snapshots/snap_%04d.bin", dir.c_str(), k);
    if (!std::filesystem::remove(name, ec)) break;
  }
}

OutputOffsets OutputWriter::offsets() {
  OutputOffsets at;
  at.curve = static_cast<uint64_t>(curve_.tellp());
  at.cracks = static_cast<uint64_t>(cracks_.tellp());
  at.fractal = static_cast<uint64_t>(fractal_.tellp());
  at.fractal_boxes = static_cast<uint64_t>(fractal_boxes_.tellp());
  at.index = static_cast<uint64_t>(index_.tellp());
  at.energy = static_cast<uint64_t>(energy_.tellp());
  at.events = static_cast<uint64_t>(events_.tellp());
  at.snapshots = snapshots_;
  return at;
}

void OutputWriter::curve(const CurveRow& r) {
  curve_ << r.step << ',' << r.time_s << ',' << r.displacement_m << ',' << r.load_N << ',' << r.stress_Pa << ','
         << r.broken_beams << ',' << r.kinetic_energy_J;
  if (!std::isnan(r.cmod_m)) curve_ << ',' << r.cmod_m;
  if (!std::isnan(r.lateral_stress_Pa)) curve_ << ',' << r.lateral_stress_Pa << ',' << r.lateral_strain;
  curve_ << '\n';
  flush_checked(curve_, dir_ + "/curve.csv");
  if (!r.energy.valid) return;
  const EnergyRow& e = r.energy;
  energy_ << r.step << ',' << r.time_s << ',' << e.work << ',' << e.beam_elastic << ',' << e.contact_elastic << ','
          << e.kinetic << ',' << e.damping << ',' << e.friction << ',' << e.dashpot << ',' << e.released << ','
          << e.into_contacts << ',' << e.residual() << '\n';
  flush_checked(energy_, dir_ + "/energy.csv");
}

void OutputWriter::event(const AeEvent& e) {
  events_ << e.id << ',' << e.first_step << ',' << e.last_step << ',' << e.time_s << ',' << e.x() << ',' << e.y() << ','
          << e.breaks << ',' << e.energy << ',' << e.magnitude() << ',' << e.mode() << ',' << e.moment() << ','
          << e.moment_mag() << '\n';
  flush_checked(events_, dir_ + "/events.csv");
}

void OutputWriter::cracks(const Model& m, const State& s, const std::vector<BreakEvent>& events) {
  for (const BreakEvent& e : events) {
    const int i = m.b_i[e.beam], j = m.b_j[e.beam];
    const double x = m.origin_x + 0.5 * (m.p_x0[i] + s.ux[i] + m.p_x0[j] + s.ux[j]);
    const double y = m.origin_y + 0.5 * (m.p_y0[i] + s.uy[i] + m.p_y0[j] + s.uy[j]);
    cracks_ << s.step << ',' << s.time << ',' << s.platen_displacement << ',' << e.beam << ',' << i << ',' << j << ','
            << x << ',' << y << ',' << to_string(m.b_type[e.beam]) << ',' << mode_name(e.mode) << ',' << e.sigma
            << '\n';
  }
  if (!events.empty()) flush_checked(cracks_, dir_ + "/cracks.csv");
}

void OutputWriter::snapshot(const Model& m, const State& s) {
  char name[64];
  std::snprintf(name, sizeof name, "snap_%04d.bin", snapshots_);
  const std::string path = dir_ + "/snapshots/" + name;
  std::ofstream o = open(path, std::ios::binary);
  o.write("BP2DSNP1", 8);
  put(o, static_cast<int64_t>(s.step));
  put(o, s.time);
  put(o, s.platen_displacement);
  put(o, s.load);
  put(o, static_cast<uint32_t>(m.np()));
  put(o, static_cast<uint32_t>(m.nb()));
  put_array(o, s.ux);
  put_array(o, s.uy);
  put_array(o, s.theta);
  put_array(o, s.vx);
  put_array(o, s.vy);
  put_array(o, s.omega);
  static_assert(sizeof(BeamStatus) == 1);
  put_array(o, s.beam_status);
  close_checked(o, path);
  // listed only once whole: the index never names a cut snapshot
  index_ << snapshots_ << ',' << s.step << ',' << s.time << ',' << s.platen_displacement << ',' << s.load << ','
         << s.broken_beams << ",snapshots/" << name << '\n';
  flush_checked(index_, dir_ + "/snapshots/index.csv");
  ++snapshots_;
}

void OutputWriter::fractal(double displacement, double load, const std::string& stage, const FractalDimension& f) {
  fractal_ << displacement << ',' << load << ',' << stage << ',' << f.D << ',' << f.r2 << ',' << f.n_boxes_min << ','
           << f.n_boxes_max << '\n';
  flush_checked(fractal_, dir_ + "/fractal.csv");
  for (const BoxCount& c : f.counts) fractal_boxes_ << stage << ',' << displacement << ',' << c.eps << ',' << c.boxes << '\n';
  flush_checked(fractal_boxes_, dir_ + "/fractal_boxes.csv");
}

void write_json_atomic(const std::string& path, const nlohmann::json& j) {
  const std::string tmp = path + ".tmp";
  std::ofstream o = open(tmp);
  o << j.dump(2) << '\n';
  close_checked(o, tmp);
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw OutputError(path, ec.value());
}

void write_summary(const std::string& path, const nlohmann::json& j) {
  try {
    write_json_atomic(path, j);
  } catch (const OutputError& first) {
    std::error_code ec;
    std::filesystem::remove(path + ".tmp", ec);
    const std::string text = j.dump(2) + '\n';
    const int fd = ::open(path.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd < 0) throw first;
    const bool ok = ::pwrite(fd, text.data(), text.size(), 0) == static_cast<ssize_t>(text.size()) &&
                    ::ftruncate(fd, static_cast<off_t>(text.size())) == 0;
    ::close(fd);
    if (!ok) throw first;
  }
}

void OutputWriter::write_json(const std::string& name, const nlohmann::json& j) { write_json_atomic(dir_ + "/" + name, j); }

void OutputWriter::summary(const nlohmann::json& j) { write_summary(dir_ + "/summary.json", j); }

void write_model_file(const std::string& path, const Model& m) {
  std::ofstream o = open(path, std::ios::binary);
  o.write("BP2DMOD1", 8);
  put(o, static_cast<uint32_t>(m.np()));
  put(o, static_cast<uint32_t>(m.nb()));
  const double ox = m.origin_x, oy = m.origin_y;
  for (double v : {m.thickness, ox + m.left, ox + m.right, oy + m.bottom, oy + m.top, m.nominal_width, m.nominal_height})
    put(o, v);
  auto shifted = [](const std::vector<double>& v, double by) {
    std::vector<double> w(v);
    for (double& x : w) x += by;
    return w;
  };
  put_array(o, shifted(m.p_x0, ox));
  put_array(o, shifted(m.p_y0, oy));
  put_array(o, m.p_radius);
  put_array(o, m.p_type);
  put_array(o, m.b_i);
  put_array(o, m.b_j);
  put_array(o, m.b_type);
  put(o, static_cast<uint32_t>(m.void_x.size()));
  put_array(o, shifted(m.void_x, ox));
  put_array(o, shifted(m.void_y, oy));
  put_array(o, m.void_r);
  close_checked(o, path);
}

}  // namespace bp2d
