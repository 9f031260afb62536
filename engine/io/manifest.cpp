// SPDX-License-Identifier: MIT
#include "engine/io/manifest.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <filesystem>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/run/checkpoint.h"
#include "engine/io/outputs.h"
#include "engine/run/run_folder.h"

namespace bp2d {
namespace {

std::string hex(uint64_t h) {
  char s[20];
  std::snprintf(s, sizeof s, "%016llx", static_cast<unsigned long long>(h));
  return s;
}

bool listed(const std::string& rel) {
  // the summary changes after the manifest (the render time, the status); the rest does not
  if (rel.empty() || rel.back() == '/' || rel == kManifestFile || rel == "summary.json") return false;
  if (rel.rfind("checkpoint.", 0) == 0) return false;  // removed once the run completes
  return rel.size() < 4 || rel.compare(rel.size() - 4, 4, ".tmp") != 0;
}

}  // namespace

bool hash_file(const std::string& path, unsigned long long& hash, long long bytes) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW | O_NONBLOCK);
  if (fd < 0) return false;
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode) || (bytes >= 0 && st.st_size < bytes)) {
    ::close(fd);
    return false;
  }
  uint64_t h = fnv1a(nullptr, 0);
  std::vector<char> buf(1 << 16);
  long long left = bytes >= 0 ? bytes : static_cast<long long>(st.st_size);
  while (left > 0) {
    const ssize_t k = ::read(fd, buf.data(), static_cast<size_t>(std::min<long long>(left, static_cast<long long>(buf.size()))));
    if (k < 0 && errno == EINTR) continue;
    if (k <= 0) break;
    h = fnv1a(buf.data(), static_cast<size_t>(k), h);
    left -= k;
  }
  ::close(fd);
  hash = h;
  return left == 0;
}

namespace {

bool is_image(const std::string& rel) {
  for (const char* ext : {".png", ".mp4"})
    if (rel.size() >= 4 && rel.compare(rel.size() - 4, 4, ext) == 0) return true;
  return false;
}

// the manifest with `files` taken as they are and every other journaled file hashed (the
// images only when `images`)
void write_with(const std::string& dir, nlohmann::json files, bool images) {
  for (const std::string& rel : journal_entries(dir)) {
    if (!listed(rel) || files.contains(rel) || (!images && is_image(rel))) continue;
    const std::string path = dir + "/" + rel;
    struct stat st {};
    if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) continue;  // named, never written
    unsigned long long h = 0;
    if (!hash_file(path, h)) throw OutputError(path, errno);
    files[rel] = {{"bytes", static_cast<long long>(st.st_size)}, {"fnv1a", hex(h)}};
  }
  write_json_atomic(dir + "/" + kManifestFile, {{"format", 1}, {"files", files}});
}

}  // namespace

void write_manifest(const std::string& dir, bool images) { write_with(dir, nlohmann::json::object(), images); }

void extend_manifest(const std::string& dir) {
  nlohmann::json files = nlohmann::json::object();
  try {
    const nlohmann::json m = read_json_file(dir + "/" + kManifestFile);
    if (m.contains("files") && m["files"].is_object()) files = m["files"];
  } catch (const CaseError&) {  // none yet: every file is hashed
  }
  write_with(dir, files, true);
}

std::string manifest_problem(const std::string& dir, const std::string& rel) {
  const std::string mpath = dir + "/" + kManifestFile;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(std::filesystem::symlink_status(mpath, ec))) return {};
  nlohmann::json m;
  try {
    m = read_json_file(mpath);
  } catch (const std::exception& e) {
    return mpath + " cannot be read (" + std::string(e.what()).substr(0, 120) + ")";
  }
  if (!m.is_object() || !m.contains("files") || !m["files"].is_object()) return mpath + " is not a bp2d manifest";
  const auto it = m["files"].find(rel);
  if (it == m["files"].end()) return {};
  const std::string path = dir + "/" + rel;
  const long long bytes = it->value("bytes", -1LL);
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return path + " is missing (the manifest lists it)";
  if (!S_ISREG(st.st_mode)) return path + " is not a regular file (the manifest lists one)";
  if (st.st_size != bytes)
    return path + " has " + std::to_string(st.st_size) + " bytes, the manifest " + std::to_string(bytes) + ": changed since the run wrote it";
  unsigned long long h = 0;
  if (!hash_file(path, h) || hex(h) != it->value("fnv1a", std::string()))
    return path + " changed since the run wrote it (its hash is not the manifest's)";
  return {};
}

}  // namespace bp2d
