// SPDX-License-Identifier: MIT
// The command line run in-process exactly as a user runs it, with stderr captured (the suites
// of cli_test, output_folder_test and hostile_input_test).
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <string>
#include <vector>

#include "app/cli.h"

namespace bp2d::test {

// a 4 x 4 specimen run for 400 steps: a whole run in milliseconds
inline constexpr const char* kSmall = R"({"name": "small", "specimen": {"width": 0.02, "height": 0.02},
                                          "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6}})";

struct CliRun {
  int code;
  std::string err;
  double seconds;
};

inline CliRun cli(std::vector<std::string> args) {
  args.insert(args.begin(), "bp2d");
  std::vector<const char*> argv;
  for (auto& a : args) argv.push_back(a.c_str());
  testing::internal::CaptureStderr();
  const auto t0 = std::chrono::steady_clock::now();
  const int code = cli_main(static_cast<int>(argv.size()), argv.data());
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return {code, testing::internal::GetCapturedStderr(), s};
}


#ifdef BP2D_EXE  // the suites that run the executable itself (tests/CMakeLists.txt defines it)
// The real executable (BP2D_EXE) in a child, for what must not take the test with it (a SIGKILL,
// a file-size limit): stdout to /dev/null, stderr to `err_path` when given; `limit_bytes` > 0
// caps every file it writes (RLIMIT_FSIZE).
inline pid_t spawn_bp2d(const std::vector<std::string>& args, const std::string& err_path = "", long limit_bytes = 0) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (limit_bytes > 0) {
      rlimit rl{static_cast<rlim_t>(limit_bytes), static_cast<rlim_t>(limit_bytes)};
      setrlimit(RLIMIT_FSIZE, &rl);
      signal(SIGXFSZ, SIG_IGN);  // a write past the limit fails with EFBIG instead of killing
    }
    const int devnull = open("/dev/null", O_WRONLY);
    dup2(devnull, STDOUT_FILENO);
    if (!err_path.empty()) dup2(open(err_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644), STDERR_FILENO);
    std::vector<const char*> argv{BP2D_EXE};
    for (auto& a : args) argv.push_back(a.c_str());
    argv.push_back(nullptr);
    execv(BP2D_EXE, const_cast<char* const*>(argv.data()));
    _exit(127);
  }
  return pid;
}

// The child's exit code, or 128 + the signal that ended it.
inline int wait_exit(pid_t pid) {
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}
#endif

}  // namespace bp2d::test
