// SPDX-License-Identifier: MIT
#include "engine/outputs.h"

#include <cstdio>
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
  std::ofstream o(path, mode);
  if (!o) throw std::runtime_error("cannot write " + path);
  o.precision(17);
  return o;
}

}  // namespace

OutputWriter::OutputWriter(const std::string& dir, const Model& m) : dir_(dir) {
  // a run into a folder that held an earlier one: its snapshots must not pass for this run's
  std::filesystem::remove_all(dir + "/snapshots");
  std::filesystem::create_directories(dir + "/snapshots");
  curve_ = open(dir + "/curve.csv");
  curve_ << "step,time_s,displacement_m,load_N,stress_Pa,broken_beams,kinetic_energy_J\n";
  cracks_ = open(dir + "/cracks.csv");
  cracks_ << "step,time_s,displacement_m,beam,i,j,x_m,y_m,type,mode,sigma_Pa\n";
  fractal_ = open(dir + "/fractal.csv");
  fractal_ << "displacement_m,load_N,stage,D,r2,n_boxes_min,n_boxes_max\n";
  fractal_.flush();
  fractal_boxes_ = open(dir + "/fractal_boxes.csv");
  fractal_boxes_ << "stage,displacement_m,eps_m,boxes\n";
  fractal_boxes_.flush();
  index_ = open(dir + "/snapshots/index.csv");
  index_ << "index,step,time_s,displacement_m,load_N,broken_beams,file\n";
  curve_.flush();
  cracks_.flush();
  index_.flush();
  write_model_file(dir + "/model.bin", m);
}

void OutputWriter::curve(const CurveRow& r) {
  curve_ << r.step << ',' << r.time_s << ',' << r.displacement_m << ',' << r.load_N << ',' << r.stress_Pa << ','
         << r.broken_beams << ',' << r.kinetic_energy_J << '\n';
  curve_.flush();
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
  if (!events.empty()) cracks_.flush();
}

void OutputWriter::snapshot(const Model& m, const State& s) {
  char name[64];
  std::snprintf(name, sizeof name, "snap_%04d.bin", snapshots_);
  std::ofstream o = open(dir_ + "/snapshots/" + name, std::ios::binary);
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
  o.close();
  index_ << snapshots_ << ',' << s.step << ',' << s.time << ',' << s.platen_displacement << ',' << s.load << ','
         << s.broken_beams << ",snapshots/" << name << '\n';
  index_.flush();
  ++snapshots_;
}

void OutputWriter::fractal(double displacement, double load, const std::string& stage, const FractalDimension& f) {
  fractal_ << displacement << ',' << load << ',' << stage << ',' << f.D << ',' << f.r2 << ',' << f.n_boxes_min << ','
           << f.n_boxes_max << '\n';
  fractal_.flush();
  for (const BoxCount& c : f.counts) fractal_boxes_ << stage << ',' << displacement << ',' << c.eps << ',' << c.boxes << '\n';
  fractal_boxes_.flush();
}

void OutputWriter::write_json(const std::string& name, const nlohmann::json& j) {
  const std::string path = dir_ + "/" + name, tmp = path + ".tmp";
  {
    std::ofstream o = open(tmp);
    o << j.dump(2) << '\n';
  }
  std::filesystem::rename(tmp, path);
}

void OutputWriter::summary(const nlohmann::json& j) { write_json("summary.json", j); }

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
}

}  // namespace bp2d
