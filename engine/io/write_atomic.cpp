// SPDX-License-Identifier: MIT
#include "engine/io/write_atomic.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>

#include "engine/io/hashed_file.h"
#include "engine/io/outputs.h"

namespace bp2d {

void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write, Sync sync) {
  const std::string tmp = path + ".tmp";
  if (::unlink(tmp.c_str()) != 0 && errno != ENOENT) throw OutputError(path, errno);
  try {
    HashedFile o;  // every write checked, errno kept
    o.create_new(tmp, path);
    write(o);
    if (sync == Sync::none) o.flush_checked();
    else o.sync_checked();  // on the disk before it replaces anything
    o.close_checked();
    if (::rename(tmp.c_str(), path.c_str()) != 0) throw OutputError(path, errno);
  } catch (...) {
    ::unlink(tmp.c_str());
    throw;
  }
  if (sync != Sync::file_and_folder) return;
  // the rename itself on the disk too
  const size_t slash = path.rfind('/');
  const std::string dir = slash == std::string::npos ? "." : slash == 0 ? "/" : path.substr(0, slash);
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void write_atomic(const std::string& path, std::string_view bytes, Sync sync) {
  write_atomic(path, [&](std::ostream& o) { o.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); }, sync);
}

}  // namespace bp2d
