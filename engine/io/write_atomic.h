// SPDX-License-Identifier: MIT
// A file written whole or not at all, the one way bp2d replaces a file (summary.json, case.json,
// the checkpoints, states.pvd, the images, a sweep's tables): written to `path.tmp`, fsynced,
// then renamed over `path`, and the folder fsynced, so that a reader, a kill or a power cut sees
// the old file or the new one, never a cut one. The temporary is opened O_EXCL | O_NOFOLLOW
// after removing whatever has its name: a symbolic link planted there (or at `path`) is
// replaced, never written through. Every failure throws OutputError "<path>: <strerror>" (the
// file it stands for, not the temporary) and removes the temporary.
#pragma once

#include <functional>
#include <ostream>
#include <string>
#include <string_view>

namespace bp2d {

void write_atomic(const std::string& path, std::string_view bytes);
// For a writer that streams (an image encoder): `write` puts the bytes on the stream; a failed
// write sets the stream's state and is reported when `write` returns (with its errno). An
// exception from `write` leaves the old file, removes the temporary and goes on.
void write_atomic(const std::string& path, const std::function<void(std::ostream&)>& write);

}  // namespace bp2d
