// SPDX-License-Identifier: MIT
// Who wrote a run folder: summary.json's provenance.
#pragma once

#include <string>

#include <nlohmann/json_fwd.hpp>

namespace bp2d {

// bp2d's version and git hash (BP2D_GIT_HASH, set on this file by engine/CMakeLists.txt), the
// command line, the machine, the start time (UTC), the process id
nlohmann::json provenance(const std::string& command_line);

}  // namespace bp2d
