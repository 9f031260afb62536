// SPDX-License-Identifier: MIT
#include "engine/run_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <system_error>

#include "engine/case.h"

namespace bp2d {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void refuse(const std::string& flag, const std::string& dir, const std::string& what) {
  throw CaseError(flag + " " + dir + ": " + what);
}

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() >= tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}
bool starts_with(const std::string& s, const std::string& head) { return s.rfind(head, 0) == 0; }

// Whether a bp2d run writes this entry (relative to the run folder). Every output a run or
// `bp2d render` writes is listed here (docs/outputs.md), and nothing else is ever removed.
bool written_by_bp2d(const fs::path& rel, bool is_dir) {
  const std::string top = rel.begin()->string(), name = rel.filename().string();
  const size_t depth = std::distance(rel.begin(), rel.end());
  if (depth == 1) {
    if (is_dir) return top == "snapshots" || top == "frames" || top == "vtk";
    for (const char* f : {kRunMarker, "checkpoint.0.bin", "checkpoint.1.bin", "curve.csv", "energy.csv", "events.csv", "cracks.csv", "fractal.csv", "fractal_boxes.csv", "summary.json",
                          "case.json", "model.bin", "crack_history.png", "curve.png", "fractal.png", "magnitude_frequency.png", "video.mp4"})
      if (name == f) return true;
    return ends_with(name, ".tmp");
  }
  if (depth != 2 || is_dir) return false;
  if (top == "snapshots")
    return name == "index.csv" || ends_with(name, ".tmp") || (starts_with(name, "snap_") && ends_with(name, ".bin"));
  if (top == "vtk")
    return name == "states.pvd" || ends_with(name, ".tmp") || (starts_with(name, "state_") && ends_with(name, ".vtp"));
  if (top == "frames")
    return (starts_with(name, "crack_") || starts_with(name, "velocity_")) && ends_with(name, ".png");
  return false;
}

// The first entry of an earlier run's folder that bp2d did not write, if any.
std::optional<std::string> foreign_entry(const fs::path& dir) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::path rel = fs::relative(it->path(), dir);
    const bool is_dir = it->is_directory() && !it->is_symlink();
    if (!written_by_bp2d(rel, is_dir)) return rel.string();
    if (it->is_symlink()) return rel.string();  // never follow a link out of the folder
  }
  if (ec) return std::string("(unreadable: ") + ec.message() + ")";
  return std::nullopt;
}

// true when another process holds the lock on the marker
bool locked_by_another_run(const fs::path& marker) {
  const int fd = ::open(marker.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW);
  if (fd < 0) return false;
  const bool busy = ::flock(fd, LOCK_SH | LOCK_NB) != 0 && errno == EWOULDBLOCK;
  ::close(fd);
  return busy;
}

}  // namespace

void check_run_folder(const std::string& dir, bool overwrite, const std::string& flag) {
  if (dir.empty()) refuse(flag, "\"\"", "an empty path; name a folder");
  if (dir.find('\0') != std::string::npos) refuse(flag, "(a name with NUL)", "not a valid path; name a folder");
  const fs::path p(dir);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (fs::is_symlink(st)) refuse(flag, dir, "is a symbolic link; give the folder it points to");
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) refuse(flag, dir, "exists and is not a folder; choose another path");
    const fs::path marker = p / kRunMarker;
    const bool empty = fs::is_empty(p, ec);
    if (ec) refuse(flag, dir, "cannot be read (" + ec.message() + "); choose another folder");
    if (!empty) {
      if (!fs::is_regular_file(fs::symlink_status(marker, ec)))
        refuse(flag, dir, "holds files but no bp2d run (no " + std::string(kRunMarker) +
                              "); bp2d replaces only its own runs: choose a new or empty folder");
      if (locked_by_another_run(marker))
        refuse(flag, dir, "another bp2d run is writing into it right now; wait for it or choose another folder");
      if (!overwrite)
        refuse(flag, dir, "holds an earlier bp2d run; pass --overwrite to replace it, or choose another folder");
      if (auto f = foreign_entry(p))
        refuse(flag, dir, "holds " + *f + ", which bp2d did not write; move it away before --overwrite, or choose another folder");
    }
    if (::access(p.c_str(), W_OK | X_OK) != 0)
      refuse(flag, dir, std::string("cannot be written (") + std::strerror(errno) + "); choose another folder");
    return;
  }
  // a new folder: its nearest existing ancestor must be a folder we can write into
  fs::path up = p.parent_path();
  while (!up.empty() && !fs::exists(fs::symlink_status(up, ec)) && up != up.parent_path()) up = up.parent_path();
  if (up.empty()) up = ".";  // a relative path none of whose folders exist yet: made in the current one
  if (!fs::is_directory(up, ec)) refuse(flag, dir, up.string() + " is not a folder; choose another path");
  if (::access(up.c_str(), W_OK | X_OK) != 0)
    refuse(flag, dir, "cannot be created in " + up.string() + " (" + std::strerror(errno) + "); choose another folder");
}

void check_free_space(const std::string& dir, double bytes_needed, const std::string& key) {
  std::error_code ec;
  fs::path up(dir);
  while (!up.empty() && !fs::exists(up, ec) && up != up.parent_path()) up = up.parent_path();
  if (up.empty()) up = ".";
  struct statvfs v {};
  if (::statvfs(up.c_str(), &v) != 0) return;  // cannot tell: the checked writes still catch it
  const double free_bytes = static_cast<double>(v.f_bavail) * static_cast<double>(v.f_frsize);
  if (bytes_needed <= free_bytes) return;
  char msg[160];
  std::snprintf(msg, sizeof msg, "the outputs need about %.3g MB and the file system has %.3g MB free; ",
                bytes_needed * 1e-6, free_bytes * 1e-6);
  throw CaseError(key + ": " + msg + "lower output.snapshots (or raise output.curve_every), or choose another --out");
}

RunFolder::RunFolder(const std::string& dir, bool overwrite, const std::string& flag) : dir_(dir) {
  check_run_folder(dir, overwrite, flag);
  const fs::path p(dir), marker = p / kRunMarker;
  std::error_code ec;
  fs::create_directories(p, ec);
  if (ec) refuse(flag, dir, "cannot be created (" + ec.message() + "); choose another folder");
  lock_fd_ = ::open(marker.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (lock_fd_ < 0) refuse(flag, dir, std::string("cannot be written (") + std::strerror(errno) + "); choose another folder");
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    refuse(flag, dir, "another bp2d run is writing into it right now; wait for it or choose another folder");
  }
  // a run that began and ended between the check and the lock: replace it only if allowed
  if (!overwrite) {
    for (auto it = fs::directory_iterator(p, ec); !ec && it != fs::directory_iterator(); it.increment(ec))
      if (it->path().filename() != kRunMarker) {
        ::close(lock_fd_);
        lock_fd_ = -1;
        refuse(flag, dir, "holds an earlier bp2d run; pass --overwrite to replace it, or choose another folder");
      }
  }
  // the earlier run, whole: none of its files may pass for this run's (its images included)
  for (auto it = fs::directory_iterator(p, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (it->path().filename() == kRunMarker) continue;
    if (written_by_bp2d(it->path().filename(), it->is_directory() && !it->is_symlink())) fs::remove_all(it->path(), ec);
  }
  const std::string text = "bp2d run folder (written by bp2d " BP2D_VERSION "); bp2d --overwrite replaces it\n";
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size()))
    refuse(flag, dir, std::string("cannot be written (") + std::strerror(errno) + "); choose another folder");
}

void check_resume_folder(const std::string& dir) {
  const fs::path p(dir);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (!fs::exists(st)) refuse("--resume", dir, "does not exist; name the output folder of the run to continue");
  if (!fs::is_directory(st)) refuse("--resume", dir, "is not a folder; name the output folder of the run to continue");
  if (!fs::is_regular_file(fs::symlink_status(p / kRunMarker, ec)))
    refuse("--resume", dir, "holds no bp2d run (no " + std::string(kRunMarker) + "); name the output folder of the run to continue");
  if (locked_by_another_run(p / kRunMarker))
    refuse("--resume", dir, "another bp2d run is writing into it right now; wait for it to stop");
}

RunFolder::RunFolder(const std::string& dir, Resume) : dir_(dir) {
  check_resume_folder(dir);
  const fs::path marker = fs::path(dir) / kRunMarker;
  lock_fd_ = ::open(marker.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW);
  if (lock_fd_ < 0) refuse("--resume", dir, std::string("cannot be written (") + std::strerror(errno) + ")");
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    refuse("--resume", dir, "another bp2d run is writing into it right now; wait for it to stop");
  }
}

RunFolder::~RunFolder() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

}  // namespace bp2d
