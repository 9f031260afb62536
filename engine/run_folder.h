// SPDX-License-Identifier: MIT
// The output folder of a run. bp2d writes only into a folder that is new, empty, or a bp2d run
// of its own (told by a marker file) and then only with --overwrite; it holds an advisory lock
// on the marker while it writes (released by the kernel when the process dies), so a second run
// into the same folder is refused; and it clears every file of the earlier run before writing.
#pragma once

#include <string>

namespace bp2d {

// the marker file that tells a folder is a bp2d run, and carries the lock
inline constexpr const char* kRunMarker = ".bp2d-run";

// Whether `dir` can take a run, without touching it. Throws CaseError (exit 2) naming `flag`
// (the option or key that chose the folder) and the fix: a file, a folder that is not a bp2d
// run, an earlier run without `overwrite`, a run being written right now, a path bp2d cannot
// create or write.
void check_run_folder(const std::string& dir, bool overwrite, const std::string& flag);

// Refuses (CaseError naming `key`) a run whose outputs would need more than the free space of
// the file system `dir` is on (or would be created on): better told now than failed hours in.
void check_free_space(const std::string& dir, double bytes_needed, const std::string& key);

// Whether `dir` holds a bp2d run that `bp2d --resume` may continue (a folder with the marker,
// no other run writing into it); throws CaseError naming --resume and the fix.
void check_resume_folder(const std::string& dir);

class RunFolder {
 public:
  // Creates `dir`, takes the lock and removes every file an earlier run left. Throws CaseError
  // as check_run_folder, and when another run took the lock in the meantime.
  RunFolder(const std::string& dir, bool overwrite, const std::string& flag);
  // --resume: takes the lock of an earlier run's folder and keeps every file in it
  struct Resume {};
  RunFolder(const std::string& dir, Resume);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;
  const std::string& dir() const { return dir_; }

 private:
  std::string dir_;
  int lock_fd_ = -1;
};

}  // namespace bp2d
