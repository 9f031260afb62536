// SPDX-License-Identifier: MIT
#include "engine/run/run_folder.h"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/statvfs.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <optional>
#include <system_error>

#include "bp2d/version.h"
#include "engine/setup/case.h"
#include "engine/io/outputs.h"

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

// `dir` without a trailing '/', so that the entries found under it are relative to it lexically
// (fs::relative would follow a planted link and name its target)
fs::path root_of(const fs::path& dir) { return dir.filename().empty() && dir.has_parent_path() ? dir.parent_path() : dir; }

// The journal's lines after the marker's first: "+ rel" a file, "+ rel/" a folder.
std::set<std::string> read_journal(const fs::path& dir) {
  std::set<std::string> out;
  const int fd = ::open((dir / kRunMarker).c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return out;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || st.st_size > (64 << 20)) {
    ::close(fd);
    return out;
  }
  std::string text(static_cast<size_t>(st.st_size), '\0');
  const ssize_t got = ::pread(fd, text.data(), text.size(), 0);
  ::close(fd);
  text.resize(got > 0 ? static_cast<size_t>(got) : 0);
  size_t at = text.find('\n');
  while (at != std::string::npos && at + 1 < text.size()) {
    const size_t end = text.find('\n', at + 1);
    if (end == std::string::npos) break;  // a line cut by a kill names nothing created yet
    if (text.compare(at + 1, 2, "+ ") == 0) out.insert(text.substr(at + 3, end - at - 3));
    at = end;
  }
  return out;
}

// Whether the journal (or, for a folder of a bp2d older than the journal, the pattern rule)
// says bp2d wrote `rel`: a file named in it or the temporary of one, a folder named in it.
bool journaled(const std::set<std::string>& j, const fs::path& rel, bool is_dir) {
  if (j.empty()) return written_by_bp2d(rel, is_dir);
  const std::string r = rel.generic_string();
  if (r == kRunMarker) return !is_dir;
  if (is_dir) return j.count(r + "/") > 0;
  return j.count(r) > 0 || (ends_with(r, ".tmp") && j.count(r.substr(0, r.size() - 4)) > 0);
}

// The first entry of an earlier run's folder that bp2d did not write, if any.
std::optional<std::string> foreign_entry(const fs::path& folder) {
  const fs::path dir = root_of(folder);
  const std::set<std::string> j = read_journal(dir);
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const fs::path rel = it->path().lexically_relative(dir);
    if (it->is_symlink()) return rel.string();  // never follow a link out of the folder
    const bool is_dir = it->is_directory();
    if (!is_dir && !it->is_regular_file()) return rel.string();
    if (!journaled(j, rel, is_dir)) return rel.string();
  }
  if (ec) return std::string("(unreadable: ") + ec.message() + ")";
  return std::nullopt;
}

// The first entry a write could pass through to outside the folder: a symbolic link, a file
// with other hard links, a FIFO (a reader would block), a device, a socket.
std::optional<std::string> unsafe_entry(const fs::path& folder) {
  const fs::path dir = root_of(folder);
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); !ec && it != fs::recursive_directory_iterator();
       it.increment(ec)) {
    const std::string rel = it->path().lexically_relative(dir).string();
    struct stat st {};
    if (::lstat(it->path().c_str(), &st) != 0) return rel + " (cannot be read: " + std::strerror(errno) + ")";
    if (S_ISLNK(st.st_mode)) return rel + ", a symbolic link";
    if (S_ISDIR(st.st_mode)) continue;
    if (!S_ISREG(st.st_mode)) return rel + ", which is not a regular file";
    if (st.st_nlink > 1) return rel + ", a file with " + std::to_string(st.st_nlink) + " hard links";
  }
  if (ec) return std::string("an unreadable entry (") + ec.message() + ")";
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

void check_free_space(const std::string& dir, double bytes_needed, const std::string& key, const std::string& fix) {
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
  throw CaseError(key + ": " + msg + fix);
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
  // the earlier run, whole: none of its files may pass for this run's (its images included),
  // and nothing else goes (foreign_entry refused the folder otherwise)
  const fs::path root = root_of(p);
  const std::set<std::string> j = read_journal(root);
  std::vector<fs::path> files, dirs;
  for (auto it = fs::recursive_directory_iterator(root, ec); !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    const fs::path rel = it->path().lexically_relative(root);
    if (rel == kRunMarker || it->is_symlink()) continue;
    const bool is_dir = it->is_directory();
    if (!journaled(j, rel, is_dir)) continue;
    (is_dir ? dirs : files).push_back(it->path());
  }
  for (const fs::path& f : files) fs::remove(f, ec);
  std::sort(dirs.begin(), dirs.end(), [](const fs::path& a, const fs::path& b) { return a.string().size() > b.string().size(); });
  for (const fs::path& d : dirs) fs::remove(d, ec);  // only when empty: a foreign file keeps its folder
  const std::string text = "bp2d run folder (written by bp2d " BP2D_VERSION "); bp2d --overwrite replaces it\n";
  if (::ftruncate(lock_fd_, 0) != 0 || ::pwrite(lock_fd_, text.data(), text.size(), 0) != static_cast<ssize_t>(text.size()))
    refuse(flag, dir, std::string("cannot be written (") + std::strerror(errno) + "); choose another folder");
}

void RunFolder::journal(const std::string& line) {
  const std::string text = "+ " + line + "\n";
  if (::lseek(lock_fd_, 0, SEEK_END) < 0 || ::write(lock_fd_, text.data(), text.size()) != static_cast<ssize_t>(text.size()))
    throw OutputError(dir_ + "/" + kRunMarker, errno ? errno : ENOSPC);
}

void RunFolder::will_write(const std::string& rel) {
  if (rel.empty() || rel[0] == '/' || rel.find("..") != std::string::npos || rel.back() == '/')
    throw OutputError(dir_ + "/" + rel, EINVAL);
  for (size_t k = rel.find('/'); k != std::string::npos; k = rel.find('/', k + 1)) {
    const std::string folder = rel.substr(0, k + 1);
    if (journaled_.insert(folder).second) journal(folder);
  }
  if (journaled_.insert(rel).second) journal(rel);
}

std::vector<std::string> journal_entries(const std::string& dir) {
  const std::set<std::string> j = read_journal(dir);
  return {j.begin(), j.end()};
}

void check_resume_folder(const std::string& dir, const std::string& flag) {
  const fs::path p(dir);
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(p, ec);
  if (!fs::exists(st)) refuse(flag, dir, "does not exist; name the output folder of a run");
  if (fs::is_symlink(st)) refuse(flag, dir, "is a symbolic link; give the folder it points to");
  if (!fs::is_directory(st)) refuse(flag, dir, "is not a folder; name the output folder of a run");
  if (!fs::is_regular_file(fs::symlink_status(p / kRunMarker, ec)))
    refuse(flag, dir, "holds no bp2d run (no " + std::string(kRunMarker) + "); name the output folder of a run");
  if (locked_by_another_run(p / kRunMarker))
    refuse(flag, dir, "another bp2d run is writing into it right now; wait for it to stop");
  if (auto bad = unsafe_entry(p))
    refuse(flag, dir, "holds " + *bad + "; bp2d writes only its own files inside the folder: put the file itself back (or start again with --overwrite)");
}

RunFolder::RunFolder(const std::string& dir, Resume how) : dir_(dir) {
  check_resume_folder(dir, how.flag);
  const fs::path marker = fs::path(dir) / kRunMarker;
  lock_fd_ = ::open(marker.c_str(), O_RDWR | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (lock_fd_ < 0) refuse(how.flag, dir, std::string("cannot be written (") + std::strerror(errno) + ")");
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    lock_fd_ = -1;
    refuse(how.flag, dir, "another bp2d run is writing into it right now; wait for it to stop");
  }
  const std::set<std::string> j = read_journal(dir);
  journaled_.insert(j.begin(), j.end());
}

RunFolder::~RunFolder() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the lock
}

}  // namespace bp2d
