// SPDX-License-Identifier: MIT
#include "render/video.h"

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

#include <fcntl.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include "engine/io/outputs.h"

extern char** environ;

namespace bp2d::render {

std::string find_on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  if (!path) return {};
  std::string p = path;
  size_t start = 0;
  while (start <= p.size()) {
    size_t end = p.find(':', start);
    if (end == std::string::npos) end = p.size();
    const std::string dir = end > start ? p.substr(start, end - start) : ".";
    const std::string cand = dir + "/" + program;
    struct stat sb;
    if (stat(cand.c_str(), &sb) == 0 && S_ISREG(sb.st_mode) && access(cand.c_str(), X_OK) == 0) return cand;
    start = end + 1;
  }
  return {};
}

VideoWriter::VideoWriter(const std::string& ffmpeg, const std::string& path, int w, int h, int fps)
    : w_(w + (w & 1)), h_(h + (h & 1)), path_(path), tmp_(path + ".tmp") {
  // ffmpeg -y would write through a symbolic link: a fresh file instead
  if (::unlink(tmp_.c_str()) != 0 && errno != ENOENT) throw OutputError(tmp_, errno);
  log_ = std::tmpfile();
  int fds[2];
  if (pipe(fds) != 0) throw std::runtime_error(std::string("cannot make a pipe for ffmpeg: ") + std::strerror(errno));
  fcntl(fds[1], F_SETFD, FD_CLOEXEC);
  const std::string size = std::to_string(w_) + "x" + std::to_string(h_), rate = std::to_string(fps);
  const std::vector<std::string> args = {ffmpeg,   "-hide_banner", "-loglevel", "error",   "-nostats", "-y",
                                         "-f",     "rawvideo",     "-pix_fmt",  "rgb24",   "-s",       size,
                                         "-r",     rate,           "-i",        "pipe:0",  "-an",      "-c:v",
                                         "libx264", "-preset",     "medium",    "-crf",    "18",       "-pix_fmt",
                                         "yuv420p", "-movflags",   "+faststart", "-f",     "mp4",      tmp_};
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t fa;
  posix_spawn_file_actions_init(&fa);
  posix_spawn_file_actions_adddup2(&fa, fds[0], 0);
  posix_spawn_file_actions_addclose(&fa, fds[0]);
  posix_spawn_file_actions_addclose(&fa, fds[1]);
  if (log_) posix_spawn_file_actions_adddup2(&fa, fileno(log_), 2);
  pid_t pid;
  const int rc = posix_spawn(&pid, ffmpeg.c_str(), &fa, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&fa);
  close(fds[0]);
  if (rc != 0) {
    close(fds[1]);
    throw std::runtime_error("cannot start " + ffmpeg + ": " + std::strerror(rc));
  }
  pid_ = pid;
  fd_ = fds[1];
}

VideoWriter::~VideoWriter() {
  if (fd_ >= 0) close(fd_);
  if (pid_ > 0) {
    kill(pid_, SIGTERM);
    int st;
    waitpid(pid_, &st, 0);
  }
  if (!tmp_.empty()) ::unlink(tmp_.c_str());
  if (log_) std::fclose(log_);
}

void VideoWriter::failed(int st) {
  // ffmpeg says why on its stderr: a write error by its strerror text, else its last line
  std::string text, last;
  if (log_) {
    std::rewind(log_);
    char buf[4096];
    size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, log_)) > 0 && text.size() < (1 << 20)) text.append(buf, n);
  }
  for (int err : {ENOSPC, EFBIG, EDQUOT, EROFS, EIO, EACCES})
    if (text.find(std::strerror(err)) != std::string::npos) throw OutputError(path_, err);
  for (size_t b = 0, e; b < text.size(); b = e + 1) {
    e = text.find('\n', b);
    if (e == std::string::npos) e = text.size();
    if (e > b) last = text.substr(b, std::min<size_t>(e - b, 200));
  }
  throw std::runtime_error("ffmpeg failed writing " + path_ + " (exit status " +
                           std::to_string(WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st)) + ")" +
                           (last.empty() ? "" : ": " + last));
}

void VideoWriter::frame(const Image& src) {
  Image im(w_, h_);
  im.blit(src, (w_ - src.w) / 2, (h_ - src.h) / 2);
  // a write into a pipe whose reader died must fail with EPIPE, not kill the process
  struct sigaction ign {}, old {};
  ign.sa_handler = SIG_IGN;
  sigaction(SIGPIPE, &ign, &old);
  const uint8_t* p = im.px.data();
  size_t left = im.px.size();
  int err = 0;
  while (left > 0) {
    const ssize_t n = write(fd_, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      err = errno;
      break;
    }
    p += n, left -= static_cast<size_t>(n);
  }
  sigaction(SIGPIPE, &old, nullptr);
  if (err == EPIPE) {
    // ffmpeg has gone: its reason
    close(fd_), fd_ = -1;
    int st = 0;
    while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
    }
    pid_ = -1;
    if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) failed(st);
  }
  if (err) throw std::runtime_error("ffmpeg stopped taking frames for " + path_ + " (" + std::strerror(err) + ")");
  ++frames_;
}

void VideoWriter::finish() {
  if (fd_ >= 0) close(fd_), fd_ = -1;
  if (pid_ <= 0) return;
  int st = 0;
  while (waitpid(pid_, &st, 0) < 0 && errno == EINTR) {
  }
  pid_ = -1;
  if (!WIFEXITED(st) || WEXITSTATUS(st) != 0) failed(st);
  if (::rename(tmp_.c_str(), path_.c_str()) != 0) throw OutputError(path_, errno);
  tmp_.clear();
}

}  // namespace bp2d::render
