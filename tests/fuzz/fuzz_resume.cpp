// SPDX-License-Identifier: MIT
// Fuzz target: `bp2d --resume` on a crafted run folder. A small run is stopped by SIGTERM once
// (its checkpoint written); each input then damages a copy of that folder and resumes it. The
// input's first byte picks a file, the second what is done to it (replaced by the rest of the
// input, overwritten at an offset, cut, removed, a link to a file outside, a folder or a FIFO in
// its place). Any exit code of the command line is an answer; a crash, a sanitizer report, a
// hang, or a byte written to the file outside the folder is a bug.
#include <sys/stat.h>
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "app/cli.h"

namespace {

namespace fs = std::filesystem;

const char* kCase = R"({"name": "fz", "specimen": {"width": 0.02, "height": 0.02},
                        "loading": {"max_displacement": 2e-5}, "solver": {"dt": 1e-6},
                        "output": {"snapshots": 3, "curve_every": 20}})";

const char* kFiles[] = {"checkpoint.0.bin", "curve.csv", "cracks.csv", "energy.csv", "events.csv", "fractal.csv",
                        "fractal_boxes.csv", "summary.json", "case.json", "model.bin", "snapshots/index.csv",
                        "snapshots/snap_0000.bin", ".bp2d-run", "snapshots", "checkpoint.1.bin", "manifest.json"};

int cli(std::vector<std::string> args) {
  args.insert(args.begin(), "bp2d");
  std::vector<const char*> argv;
  for (auto& a : args) argv.push_back(a.c_str());
  return bp2d::cli_main(static_cast<int>(argv.size()), argv.data());
}

std::string read(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

struct Scratch {
  fs::path root = fs::temp_directory_path() / ("bp2d_fuzz_resume_" + std::to_string(getpid()));
  fs::path base = root / "base", work = root / "work", outside = root / "outside.txt";
  const std::string outside_text = std::string(5000, 'o');
  Scratch() {
    fs::remove_all(root);
    fs::create_directories(root);
    std::ofstream(root / "c.json") << kCase;
    std::ofstream(outside) << outside_text;
    if (cli({(root / "c.json").string(), "--out", base.string(), "--quiet", "--test-signal", "15@200"}) != 3) {
      std::fprintf(stderr, "fuzz_resume: the base run did not stop with its checkpoint\n");
      std::abort();
    }
  }
  ~Scratch() { fs::remove_all(root); }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static Scratch s;
  if (size < 2) return 0;
  fs::remove_all(s.work);
  fs::copy(s.base, s.work, fs::copy_options::recursive);
  const fs::path target = s.work / kFiles[data[0] % std::size(kFiles)];
  const std::string rest(reinterpret_cast<const char*>(data) + 2, size - 2);
  std::error_code ec;
  switch (data[1] % 7) {
    case 0:  // replaced by the rest
      fs::remove_all(target, ec);
      std::ofstream(target, std::ios::binary) << rest;
      break;
    case 1: {  // overwritten at an offset (the rest's first 4 bytes), the file's length kept or grown
      if (rest.size() < 4 || !fs::is_regular_file(target)) break;
      uint32_t at = 0;
      std::memcpy(&at, rest.data(), 4);
      const uintmax_t n = fs::file_size(target, ec);
      std::fstream f(target, std::ios::binary | std::ios::in | std::ios::out);
      f.seekp(n ? at % (n + 1) : 0);
      f.write(rest.data() + 4, static_cast<std::streamsize>(rest.size() - 4));
      break;
    }
    case 2: {  // cut
      uint32_t at = 0;
      std::memcpy(&at, rest.data(), std::min<size_t>(4, rest.size()));
      if (fs::is_regular_file(target)) fs::resize_file(target, at % (fs::file_size(target, ec) + 1), ec);
      break;
    }
    case 3:
      fs::remove_all(target, ec);
      break;
    case 4:
      fs::remove_all(target, ec);
      fs::create_symlink(s.outside, target, ec);
      break;
    case 5:
      fs::remove_all(target, ec);
      fs::create_directories(target / "x", ec);
      break;
    default:
      fs::remove_all(target, ec);
      ::mkfifo(target.c_str(), 0644);
      break;
  }
  const int code = cli({"--resume", s.work.string(), "--quiet"});
  if (code < 0 || code > 3) {
    std::fprintf(stderr, "fuzz_resume: exit code %d\n", code);
    std::abort();
  }
  if (read(s.outside) != s.outside_text) {
    std::fprintf(stderr, "fuzz_resume: the file outside the run folder was written\n");
    std::abort();
  }
  return 0;
}
