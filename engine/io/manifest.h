// SPDX-License-Identifier: MIT
// manifest.json: every file a run folder's journal names (engine/run/run_folder.h), with its size in
// bytes and its FNV-1a hash, written once the run's outputs are whole (when the simulation ends,
// and again after the images). `bp2d render` and `bp2d --resume` check what they read against it,
// so a file changed or cut since the run wrote it is refused by name instead of drawn or kept.
#pragma once

#include <string>

namespace bp2d {

inline constexpr const char* kManifestFile = "manifest.json";

// Hashes every journaled file present in `dir` (not the marker, the manifest, checkpoints or
// temporaries; not the images, *.png and *.mp4, unless `images`) and writes manifest.json
// atomically. Throws OutputError on a failed write.
void write_manifest(const std::string& dir, bool images = true);
// Adds to manifest.json the journaled files it does not list (with the images), keeping its
// entries: after the image stage, whose images the simulation's manifest leaves out, so that
// the simulation's outputs are not read twice.
void extend_manifest(const std::string& dir);

// Why the file `rel` of `dir` does not match the manifest ("<dir>/<rel> has N bytes, the
// manifest N'", "... changed since the run wrote it", "... is missing"), or "" when it matches,
// when the folder has no manifest, or when the manifest does not list it.
std::string manifest_problem(const std::string& dir, const std::string& rel);

// FNV-1a (engine/run/checkpoint.h's) of a whole file, or of its first `bytes` bytes; false when
// it cannot be read or is shorter.
bool hash_file(const std::string& path, unsigned long long& hash, long long bytes = -1);

}  // namespace bp2d
