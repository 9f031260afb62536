// SPDX-License-Identifier: MIT
// A file written whole or not at all, the one way bp2d replaces a file (summary.json, case.json,
// the checkpoints, states.pvd, the images, a sweep's tables): written to `path.tmp`, fsynced,
// then renamed over `path` (and for a checkpoint the folder fsynced too), so that a reader, a
// kill or a power cut sees the old file or the new one, never a cut one. The temporary is opened O_EXCL | O_NOFOLLOW
// after removing whatever has its name: a symbolic link planted there (or at `path`) is
// replaced, never written through. Every failure throws OutputError "<path>: <strerror>" (the
// file it stands for, not the temporary) and removes the temporary.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace bp2d {

// How far the new file is on the disk when write_atomic returns. An fsync costs 5-15 ms on a
// virtual disk: summary.json's progress rewrites (at every snapshot, 48 on the cube) are not
// synced, since the next one replaces them within moments and the rename alone keeps the file
// whole against a kill (0.9 s of a 2.5 s cube run when each was synced with its folder).
enum class Sync {
  none,             // renamed only: whole against a kill
  file,             // the bytes fsynced before the rename: whole against a power cut too
  file_and_folder,  // and the folder after it: the rename itself survives a power cut (checkpoints)
};

void write_atomic(const std::string& path, std::string_view bytes, Sync sync = Sync::file);
// For a writer that streams (an image encoder): `write` puts the bytes on the stream; a failed
// write sets the stream's state and is reported when `write` returns (with its errno). An
// exception from `write` leaves the old file, removes the temporary and goes on.
void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write, Sync sync = Sync::file);

}  // namespace bp2d
