// SPDX-License-Identifier: MIT
#include "engine/run/provenance.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <cstdint>
#include <ctime>

#include <nlohmann/json.hpp>

#include "bp2d/version.h"

#ifndef BP2D_GIT_HASH
#define BP2D_GIT_HASH "unknown"
#endif

namespace bp2d {

nlohmann::json provenance(const std::string& command_line) {
  char host[256] = "unknown";
  gethostname(host, sizeof host - 1);
  utsname u{};
  uname(&u);
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  gmtime_r(&now, &tm);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return {{"bp2d_version", BP2D_VERSION}, {"git_hash", BP2D_GIT_HASH}, {"command_line", command_line},
          {"host", host}, {"system", std::string(u.sysname) + " " + u.release + " " + u.machine},
          {"started_utc", when}, {"pid", static_cast<int64_t>(getpid())}};
}

}  // namespace bp2d
