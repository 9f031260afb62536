// SPDX-License-Identifier: MIT
// The binary files of a run folder, defined once (docs/outputs.md, "Binary layouts"): model.bin
// and snapshots/snap_NNNN.bin. The magic (its last character is the format's version), the sizes
// and the order of the fields, for the writer (engine/io/outputs.cpp), the renderer's reader
// (render/run_files.cpp) and the tests' writers. tools/python/bp2d/readers.py reads the same
// layout in its own code; tests/data/golden_run holds the bytes both readers are checked against
// (tests/run_format_test.cpp, tools/python/tests), and the engine must still write them.
//
// Little-endian (the build host is, like every host bp2d runs on), no padding; arrays whole, one
// after another (structure of arrays).
#pragma once

#include <cstddef>
#include <cstdint>
#include <ostream>
#include <vector>

namespace bp2d::run_format {

inline constexpr size_t kMagicBytes = 8;
inline constexpr char kModelMagic[kMagicBytes + 1] = "BP2DMOD1";
inline constexpr char kSnapshotMagic[kMagicBytes + 1] = "BP2DSNP1";

// model.bin: the magic, u32 np, u32 nb, the specimen box (7 f64), x0, y0, radius (f64 [np]),
// particle_type (u8 [np]), beam_i, beam_j (i32 [nb]), beam_type (u8 [nb]), u32 nvoids, void_x,
// void_y, void_r (f64 [nvoids]). Positions in the specimen's own frame [m].
struct ModelFile {
  double thickness = 0, left = 0, right = 0, bottom = 0, top = 0, nominal_width = 0, nominal_height = 0;  // [m]
  std::vector<double> x0, y0, radius;  // rest centres and radii [m]
  std::vector<uint8_t> particle_type;  // 0 matrix, 1 reinforcing
  std::vector<int32_t> beam_i, beam_j;
  std::vector<uint8_t> beam_type;  // 0 matrix, 1 reinforcing, 2 bond
  std::vector<double> void_x, void_y, void_r;
  size_t np() const { return x0.size(); }
  size_t nb() const { return beam_i.size(); }
};

// snap_NNNN.bin: the magic, i64 step, f64 time [s], platen_displacement [m], load [N], u32 np,
// u32 nb, ux, uy [m], theta [rad], vx, vy [m/s], omega [rad/s] (f64 [np]), beam_status (u8 [nb]:
// 0 intact, 1 broken in tension, 2 in compression, 3 pre-broken).
struct SnapshotFile {
  int64_t step = 0;
  double time = 0, platen_displacement = 0, load = 0;
  std::vector<double> ux, uy, theta, vx, vy, omega;
  std::vector<uint8_t> beam_status;
};

// where the counts sit and what the counts make the files' sizes: a reader checks the size
// before it reads (or allocates) anything
inline constexpr uint64_t kModelCountsAt = kMagicBytes;                 // u32 np, u32 nb
inline constexpr uint64_t kModelHeadBytes = kMagicBytes + 2 * 4 + 7 * 8;  // to x0
inline constexpr uint64_t kModelParticleBytes = 3 * 8 + 1, kModelBeamBytes = 2 * 4 + 1, kModelVoidBytes = 3 * 8;
// where nvoids sits, and the whole file
inline constexpr uint64_t model_voids_at(uint64_t np, uint64_t nb) {
  return kModelHeadBytes + kModelParticleBytes * np + kModelBeamBytes * nb;
}
inline constexpr uint64_t model_bytes(uint64_t np, uint64_t nb, uint64_t nvoids) {
  return model_voids_at(np, nb) + 4 + kModelVoidBytes * nvoids;
}
inline constexpr uint64_t kSnapshotCountsAt = kMagicBytes + 8 + 3 * 8;  // u32 np, u32 nb
inline constexpr uint64_t kSnapshotHeadBytes = kSnapshotCountsAt + 2 * 4;
inline constexpr uint64_t kSnapshotParticleBytes = 6 * 8, kSnapshotBeamBytes = 1;
inline constexpr uint64_t snapshot_bytes(uint64_t np, uint64_t nb) {
  return kSnapshotHeadBytes + kSnapshotParticleBytes * np + kSnapshotBeamBytes * nb;
}

// The fields in file order, once, for a writer and a reader alike. `io` is either:
//   a writer: magic(m, kind) writes m; count(n, what) writes n (set from the arrays by the
//     caller); value(v, what) writes v; array(v, n, what) writes v whole;
//   a reader: magic checks m; count and value read into n, v; array(v, n, what) reads n values
//     into v.
// `what` names the field for a reader's error ("truncated in x0"). M: ModelFile, or any type with
// its members (const for a writer).
template <class Io, class M>
void model_fields(Io& io, M& m) {
  uint32_t np = static_cast<uint32_t>(m.x0.size()), nb = static_cast<uint32_t>(m.beam_i.size());
  io.magic(kModelMagic, "model");
  io.count(np, "the counts");
  io.count(nb, "the counts");
  for (auto* v : {&m.thickness, &m.left, &m.right, &m.bottom, &m.top, &m.nominal_width, &m.nominal_height})
    io.value(*v, "the specimen box");
  io.array(m.x0, np, "x0");
  io.array(m.y0, np, "y0");
  io.array(m.radius, np, "radius");
  io.array(m.particle_type, np, "particle_type");
  io.array(m.beam_i, nb, "beam_i");
  io.array(m.beam_j, nb, "beam_j");
  io.array(m.beam_type, nb, "beam_type");
  uint32_t nv = static_cast<uint32_t>(m.void_x.size());
  io.count(nv, "nvoids");
  io.array(m.void_x, nv, "void_x");
  io.array(m.void_y, nv, "void_y");
  io.array(m.void_r, nv, "void_r");
}

// S: SnapshotFile, or any type with its members (the engine's State has them); np and nb are the
// model's (a reader checks the file's against them)
template <class Io, class S>
void snapshot_fields(Io& io, S& s, uint32_t& np, uint32_t& nb) {
  io.magic(kSnapshotMagic, "snapshot");
  io.value(s.step, "the header");
  io.value(s.time, "the header");
  io.value(s.platen_displacement, "the header");
  io.value(s.load, "the header");
  io.count(np, "the counts");
  io.count(nb, "the counts");
  io.checked_counts(np, nb);
  io.array(s.ux, np, "ux");
  io.array(s.uy, np, "uy");
  io.array(s.theta, np, "theta");
  io.array(s.vx, np, "vx");
  io.array(s.vy, np, "vy");
  io.array(s.omega, np, "omega");
  io.array(s.beam_status, nb, "beam_status");
}

// The writer's io: onto any std::ostream (a HashedFile for a run, an std::ofstream for a test);
// the stream's state says whether every byte went.
class Writer {
 public:
  explicit Writer(std::ostream& o) : o_(o) {}
  void magic(const char* m, const char*) { o_.write(m, kMagicBytes); }
  void count(uint32_t n, const char*) { value(n, nullptr); }
  void checked_counts(uint32_t, uint32_t) {}
  template <class T>
  void value(const T& v, const char*) {
    o_.write(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  template <class T>
  void array(const std::vector<T>& v, uint32_t, const char*) {
    static_assert(sizeof(T) == 1 || sizeof(T) == 4 || sizeof(T) == 8);
    o_.write(reinterpret_cast<const char*>(v.data()), static_cast<std::streamsize>(v.size() * sizeof(T)));
  }

 private:
  std::ostream& o_;
};

inline void write_model(std::ostream& o, const ModelFile& m) {
  Writer w(o);
  model_fields(w, m);
}

// np and nb: the model's (the arrays' sizes)
template <class S>
void write_snapshot(std::ostream& o, const S& s, uint32_t np, uint32_t nb) {
  Writer w(o);
  snapshot_fields(w, s, np, nb);
}
template <class S>
void write_snapshot(std::ostream& o, const S& s) {
  write_snapshot(o, s, static_cast<uint32_t>(s.ux.size()), static_cast<uint32_t>(s.beam_status.size()));
}

}  // namespace bp2d::run_format
