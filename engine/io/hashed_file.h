// SPDX-License-Identifier: MIT
// An output stream onto a file that counts and hashes (FNV-1a) every byte it writes, so a
// checkpoint can record what each streamed output held at its offset and a resumed run can
// tell a file changed since from one that is whole. Opened with O_NOFOLLOW: a link planted
// under an output's name is refused, never written through. Formatting is std::ostream's, so
// the bytes are those of an std::ofstream with the same precision.
#pragma once

#include <cstdint>
#include <ostream>
#include <streambuf>
#include <string>
#include <vector>

namespace bp2d {

class HashedFile : public std::ostream {
 public:
  HashedFile();
  ~HashedFile() override;
  HashedFile(const HashedFile&) = delete;
  HashedFile& operator=(const HashedFile&) = delete;
  // A new file (an existing one is replaced). Throws OutputError naming it.
  void create(const std::string& path);
  // An existing file cut back to `bytes`, writing on from there; `hash` is the FNV-1a of those
  // bytes (the checkpoint's, checked by the caller). Throws OutputError naming it.
  void reopen(const std::string& path, uint64_t bytes, uint64_t hash);
  // A file that must not exist yet (O_EXCL: never one planted meanwhile), not hashed; errors
  // name `shown` (write_atomic's temporary is reported under the file it stands for).
  void create_new(const std::string& path, const std::string& shown);
  // Flushes and checks, while errno still holds the failed write's reason: throws OutputError.
  void flush_checked();
  // flush_checked, then fsync: the bytes are on the disk
  void sync_checked();
  void close_checked();
  uint64_t bytes() const { return buf_.bytes + buf_.pending(); }  // written so far, buffered included
  uint64_t hash();  // of every byte so far (flushes the buffer into the hash, not to the file)

 private:
  struct Buf : std::streambuf {
    int fd = -1;
    uint64_t bytes = 0, hash = 0;
    int error = 0;
    bool hashing = true;  // off for write_atomic's files: no checkpoint records them
    std::vector<char> data = std::vector<char>(1 << 16);
    Buf() { reset(); }
    void reset() { setp(data.data(), data.data() + data.size()); }
    uint64_t pending() const { return static_cast<uint64_t>(pptr() - pbase()); }
    uint64_t hash_now() const;  // of every byte so far, the buffered ones included
    bool drain();
    int overflow(int c) override;
    int sync() override { return drain() ? 0 : -1; }
  };
  Buf buf_;
  std::string path_;
};

}  // namespace bp2d
