// SPDX-License-Identifier: MIT
// Checkpoints: the whole state of a run, enough to continue it so that every output is byte for
// byte that of a run never stopped (cf. LAMMPS `restart` / `read_restart`, YADE `O.save`).
//
// A checkpoint file is written whole to a temporary file, fsynced and renamed over one of two
// alternating files (checkpoint.0.bin, checkpoint.1.bin), so a crash mid-write leaves the
// earlier checkpoints whole. Layout (little-endian): char[8] "BP2DCKPT", u32 format version,
// u32 solver, u64 case hash, u64 model hash, u64 sequence, u64 payload bytes, the payload, and
// u64 FNV-1a of everything before it. A reader checks all of it before it parses a byte.
#pragma once

#include <cstdint>
#include <cstring>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "engine/setup/case.h"
#include "engine/core/model.h"
#include "engine/core/state.h"

namespace bp2d {

inline constexpr uint32_t kCheckpointVersion = 7;  // 2: springs, not Box2D poses; 3: + platen travel and history leg, energy, events; 4: + lateral curve columns, the side walls' servo; 5: + the events' moment tensors, the static solver's events; 6: + the hashes of the outputs up to their offsets, of each snapshot and of model.bin; 7: + the positions of the last failure check
inline constexpr const char* kCheckpointFiles[2] = {"checkpoint.0.bin", "checkpoint.1.bin"};

// FNV-1a, 64 bit: the case hash, the model hash and the checksum
uint64_t fnv1a(const void* data, size_t bytes, uint64_t h = 0xcbf29ce484222325ull);
// hash of the effective case (to_json) and of the built specimen (every model array)
uint64_t case_hash(const CaseSpec& c);
uint64_t model_hash(const Model& m);

// a payload being written: plain values and whole arrays, appended
class ByteWriter {
 public:
  template <class T>
  void put(const T& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    const auto* p = reinterpret_cast<const uint8_t*>(&v);
    bytes_.insert(bytes_.end(), p, p + sizeof(T));
  }
  template <class T>
  void put_vector(const std::vector<T>& v) {
    static_assert(std::is_trivially_copyable_v<T>);
    put(static_cast<uint64_t>(v.size()));
    const auto* p = reinterpret_cast<const uint8_t*>(v.data());
    bytes_.insert(bytes_.end(), p, p + v.size() * sizeof(T));
  }
  std::vector<uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<uint8_t> bytes_;
};

// thrown by a checkpoint that cannot be used: one line, naming the file
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// a payload being read: every read bounds-checked, array lengths checked against what is expected
class ByteReader {
 public:
  ByteReader(const uint8_t* data, size_t size, std::string file) : p_(data), end_(data + size), file_(std::move(file)) {}
  template <class T>
  T get() {
    static_assert(std::is_trivially_copyable_v<T>);
    need(sizeof(T));
    T v;
    std::memcpy(&v, p_, sizeof(T));
    p_ += sizeof(T);
    return v;
  }
  // expected < 0: any length (bounded by what is left)
  template <class T>
  std::vector<T> get_vector(int64_t expected = -1) {
    const uint64_t n = get<uint64_t>();
    if (expected >= 0 && n != static_cast<uint64_t>(expected)) fail("an array of " + std::to_string(n) + " where " + std::to_string(expected) + " belong");
    if (n > static_cast<uint64_t>(end_ - p_) / sizeof(T)) fail("an array longer than the file");
    std::vector<T> v(n);
    if (n > 0) std::memcpy(v.data(), p_, n * sizeof(T));  // an empty vector's data() may be null
    p_ += n * sizeof(T);
    return v;
  }
  bool done() const { return p_ == end_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw CheckpointError(file_ + ": " + what + "; the checkpoint is damaged (or from another bp2d): remove it to resume from the other one");
  }

 private:
  void need(size_t n) const {
    if (static_cast<size_t>(end_ - p_) < n) fail("ends early");
  }
  const uint8_t* p_;
  const uint8_t* end_;
  std::string file_;
};

void save_state(ByteWriter& w, const State& s);
// Reads into `s` (sized for m); throws CheckpointError on any mismatch.
void load_state(ByteReader& r, const Model& m, State& s);

struct CheckpointHeader {
  uint32_t solver = 0;  // 0 dynamic, 1 static
  uint64_t case_hash = 0, model_hash = 0, sequence = 0;
};

// Writes dir/checkpoint.<sequence % 2>.bin atomically (temporary file, fsync, rename, fsync of
// the folder). Throws OutputError (outputs.h) on a failed write.
void write_checkpoint(const std::string& dir, const CheckpointHeader& h, const std::vector<uint8_t>& payload);

struct LoadedCheckpoint {
  std::string file;
  CheckpointHeader header;
  std::vector<uint8_t> payload;
};

// The newest checkpoint of `dir` after checking both files whole: magic, version, length,
// checksum. Any checkpoint file that is there and fails is refused (CheckpointError), never
// skipped silently; no checkpoint at all is a CheckpointError too.
LoadedCheckpoint read_checkpoint(const std::string& dir);

// removes both checkpoint files (a completed run needs none)
void remove_checkpoints(const std::string& dir);

}  // namespace bp2d
