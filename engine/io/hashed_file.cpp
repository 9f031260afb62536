// SPDX-License-Identifier: MIT
#include "engine/io/hashed_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include "engine/run/checkpoint.h"
#include "engine/io/outputs.h"

namespace bp2d {

bool HashedFile::Buf::drain() {
  const char* p = pbase();
  size_t n = pending();
  if (hashing) hash = fnv1a(p, n, hash);
  bytes += n;
  while (n > 0) {
    const ssize_t k = ::write(fd, p, n);
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) {
      error = k < 0 ? errno : ENOSPC;
      reset();
      return false;
    }
    p += k, n -= static_cast<size_t>(k);
  }
  reset();
  return true;
}

int HashedFile::Buf::overflow(int c) {
  if (!drain()) return traits_type::eof();
  if (c != traits_type::eof()) {
    *pptr() = static_cast<char>(c);
    pbump(1);
  }
  return traits_type::not_eof(c);
}

HashedFile::HashedFile() : std::ostream(nullptr) {
  rdbuf(&buf_);
  precision(17);
}

HashedFile::~HashedFile() {
  if (buf_.fd >= 0) {
    buf_.drain();
    ::close(buf_.fd);
  }
}

void HashedFile::create(const std::string& path) {
  path_ = path;
  buf_.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (buf_.fd < 0) throw OutputError(path, errno);
  buf_.bytes = 0, buf_.hash = fnv1a(nullptr, 0), buf_.hashing = true;
  clear();
}

void HashedFile::create_new(const std::string& path, const std::string& shown) {
  path_ = shown;
  buf_.fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
  if (buf_.fd < 0) throw OutputError(shown, errno);
  buf_.bytes = 0, buf_.hash = 0, buf_.hashing = false;
  clear();
}

void HashedFile::reopen(const std::string& path, uint64_t bytes, uint64_t hash) {
  path_ = path;
  buf_.fd = ::open(path.c_str(), O_WRONLY | O_NOFOLLOW | O_CLOEXEC | O_NONBLOCK);
  if (buf_.fd < 0) throw OutputError(path, errno);
  if (::ftruncate(buf_.fd, static_cast<off_t>(bytes)) != 0 || ::lseek(buf_.fd, 0, SEEK_END) < 0) throw OutputError(path, errno);
  buf_.bytes = bytes, buf_.hash = hash, buf_.hashing = true;
  clear();
}

void HashedFile::flush_checked() {
  flush();
  if (!*this || buf_.error) throw OutputError(path_, buf_.error);
}

void HashedFile::sync_checked() {
  flush_checked();
  if (::fsync(buf_.fd) != 0) throw OutputError(path_, errno);
}

void HashedFile::close_checked() {
  flush_checked();
  const int fd = buf_.fd;
  buf_.fd = -1;
  if (::close(fd) != 0) throw OutputError(path_, errno);
}

uint64_t HashedFile::Buf::hash_now() const { return fnv1a(pbase(), pending(), hash); }

uint64_t HashedFile::hash() { return buf_.hash_now(); }

}  // namespace bp2d
