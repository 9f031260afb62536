// SPDX-License-Identifier: MIT
// The output folder of a run. bp2d writes only into a folder that is new, empty, or a bp2d run
// of its own (told by a marker file) and then only with --overwrite; it holds an advisory lock
// on the marker while it writes (released by the kernel when the process dies), so a second run
// or a render into the same folder is refused. The marker is also the run's journal: every file
// and folder is named in it before it is created, so --overwrite removes only what a run or a
// render wrote, even after a SIGKILL, and never a user's file that merely looks like bp2d's.
#pragma once

#include <set>
#include <string>
#include <vector>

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
// `fix` says what to lower.
void check_free_space(const std::string& dir, double bytes_needed, const std::string& key, const std::string& fix);

// Whether `dir` holds a bp2d run that `bp2d --resume` (flag "--resume") or `bp2d render`
// (flag "render") may write into: a folder with the marker, no other run writing into it, and
// no symbolic link, hard-linked file, FIFO or device anywhere in it (a write through one would
// land outside the folder). Throws CaseError naming `flag` and the fix.
void check_resume_folder(const std::string& dir, const std::string& flag = "--resume");

// What the journal of the run folder `dir` lists: relative paths of files and (with a trailing
// '/') folders; empty for a folder of a bp2d older than the journal.
std::vector<std::string> journal_entries(const std::string& dir);

class RunFolder {
 public:
  // Creates `dir`, takes the lock and removes every file an earlier run left. Throws CaseError
  // as check_run_folder, and when another run took the lock in the meantime.
  RunFolder(const std::string& dir, bool overwrite, const std::string& flag);
  // --resume, render: takes the lock of an earlier run's folder and keeps every file in it;
  // `flag` names the command in messages (check_resume_folder)
  struct Resume {
    std::string flag = "--resume";
  };
  RunFolder(const std::string& dir, Resume how);
  ~RunFolder();
  RunFolder(const RunFolder&) = delete;
  RunFolder& operator=(const RunFolder&) = delete;
  const std::string& dir() const { return dir_; }
  // Names `rel` (a path inside the folder, '/'-separated, no "..") in the journal before the
  // caller creates it; its parent folders too. `rel`.tmp, the temporary a file is written to
  // before it is renamed, goes with it. Throws OutputError when the marker cannot be written.
  void will_write(const std::string& rel);

 private:
  void journal(const std::string& line);
  std::string dir_;
  int lock_fd_ = -1;
  std::set<std::string> journaled_;
};

}  // namespace bp2d
