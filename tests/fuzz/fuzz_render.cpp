// SPDX-License-Identifier: MIT
// Fuzz target: the renderer's readers and its CPU plots over a run folder made from the input.
//
// The input is a run folder: sections, each opened by a line "~~~~K" (K one character, below) at
// the start of the input or after a newline; that newline belongs to the separator, so a CSV
// section keeps its own last newline. K names the file the section's bytes are written to (in a
// scratch folder of this process); a file with no section is absent, unknown K are ignored:
//   0 model.bin   1 snapshots/index.csv   2..4 snapshots/snap_0000..0002.bin   5 curve.csv
//   6 cracks.csv  7 fractal_boxes.csv     8 summary.json                       9 case.json
//   a events.csv
// Then load_run, load_snapshot of every entry, world_box and plan_frame (layout only), and
// curve.png, fractal.png and magnitude_frequency.png drawn on the CPU (no GL context). RunFileError (NotARunError) is the
// expected answer to a damaged folder, and std::invalid_argument where render_outputs turns it
// into exit 2 (an unusable frame size, no stage with cracks); anything else aborts, so libFuzzer
// reports it. Seeds: tests/fuzz/corpus/render/ (a valid 3 x 3 run, the same as a meso run with an
// aggregate and a pre-broken beam, and one per bug of issue 8).
#include <unistd.h>

#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "render/fractal_plot.h"
#include "render/frame.h"
#include "render/magnitude_plot.h"
#include "render/plot.h"
#include "render/run_files.h"

namespace {

namespace fs = std::filesystem;
using namespace bp2d::render;

const char* file_of(char k) {
  switch (k) {
    case '0': return "model.bin";
    case '1': return "snapshots/index.csv";
    case '2': return "snapshots/snap_0000.bin";
    case '3': return "snapshots/snap_0001.bin";
    case '4': return "snapshots/snap_0002.bin";
    case '5': return "curve.csv";
    case '6': return "cracks.csv";
    case '7': return "fractal_boxes.csv";
    case '8': return "summary.json";
    case '9': return "case.json";
    case 'a': return "events.csv";
    default: return nullptr;
  }
}

// a folder of this process, emptied for each input and removed at exit
struct Scratch {
  fs::path root = fs::temp_directory_path() / ("bp2d_fuzz_render_" + std::to_string(getpid()));
  ~Scratch() {
    std::error_code ec;
    fs::remove_all(root, ec);
  }
};
const fs::path& scratch() {
  static const Scratch s;
  static const fs::path p = s.root / "run";
  return p;
}

void write_folder(const std::string& in) {
  const fs::path& dir = scratch();
  std::error_code ec;
  fs::remove_all(dir, ec);
  fs::create_directories(dir / "snapshots");
  const std::string sep = "~~~~";
  // section starts: "~~~~K\n" at 0 or after '\n'
  std::vector<std::pair<size_t, size_t>> heads;  // (position of "~~~~", start of the content)
  for (size_t p = in.find(sep); p != std::string::npos; p = in.find(sep, p + 1))
    if ((p == 0 || in[p - 1] == '\n') && p + 5 < in.size() && in[p + 5] == '\n')
      heads.push_back({p, p + 6});
  for (size_t h = 0; h < heads.size(); ++h) {
    const char* name = file_of(in[heads[h].first + 4]);
    if (!name) continue;
    const size_t begin = heads[h].second;
    const size_t end = h + 1 < heads.size() ? heads[h + 1].first - 1 : in.size();  // the '\n' before the next head
    std::ofstream(dir / name, std::ios::binary | std::ios::trunc)
        .write(in.data() + begin, static_cast<std::streamsize>(end > begin ? end - begin : 0));
  }
}

void exercise(const std::string& dir) {
  const RunData run = load_run(dir);
  std::vector<RunSnapshot> snaps;
  for (size_t k = 0; k < run.snapshots.size(); ++k) {
    try {
      snaps.push_back(load_snapshot(run, k));
    } catch (const RunFileError& e) {
      if (std::getenv("BP2D_FUZZ_VERBOSE")) std::fprintf(stderr, "fuzz_render: %s\n", e.what());
    }
  }
  // the stages as render_outputs chooses them, and their layout (no GL)
  std::vector<std::string> notes;
  const std::vector<size_t> stages = choose_stages(run.snapshots, 3, {}, &notes);
  std::vector<const RunSnapshot*> ptrs;
  for (const RunSnapshot& s : snaps) ptrs.push_back(&s);
  FrameStyle st;
  st.magnification = 20;
  const Box world = world_box(run, ptrs, st.magnification);
  // every colour scheme's legend (mode, stage, type), with the pre-broken swatch when a
  // snapshot has pre-broken beams (status 3)
  for (const RunSnapshot& s : snaps) st.defects = st.defects || has_defects(s);
  for (int scheme = 0; scheme < 3; ++scheme) {
    st.stage_colours = scheme == 1, st.type_colours = scheme == 2;
    for (FrameKind kind : {FrameKind::crack, FrameKind::velocity}) {
      try {
        plan_frame(run, world, 300, 0, kind, st, true, true);
      } catch (const std::invalid_argument&) {
      }
    }
  }
  // curve.png
  if (!run.curve.empty()) {
    std::vector<PlotMark> marks;
    for (size_t k = 0; k < stages.size(); ++k)
      marks.push_back({run.snapshots[stages[k]].displacement, run.snapshots[stages[k]].load, "(a)"});
    draw_curve_plot(run, marks, 480);
  }
  // fractal.png: the stages' series and the peak's, as render_outputs picks them
  std::vector<FractalSeries> series;
  for (const auto& [stage, fs] : read_fractal_boxes(dir)) {
    bool want = stage == "peak";
    for (size_t k : stages) want = want || stage == std::to_string(k);
    if (want) series.push_back(fs), series.back().label = stage;
  }
  try {
    draw_fractal_plot(run.name, series, 480);
  } catch (const std::invalid_argument&) {
  }
  // magnitude_frequency.png, and the events' layout on a frame
  bool missing = false;
  const std::vector<EventRow> events = read_events(dir, &missing);
  std::vector<double> mw;
  for (const EventRow& e : events) mw.push_back(e.moment_magnitude);
  draw_magnitude_plot(run.name, mw, 480);
  st.events = &events;
  try {
    plan_frame(run, world, 300, 0, FrameKind::crack, st, true, true);
  } catch (const std::invalid_argument&) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  write_folder(std::string(reinterpret_cast<const char*>(data), size));
  try {
    exercise(scratch().string());
  } catch (const RunFileError& e) {
    // a damaged folder, reported with its file (and line)
    if (std::getenv("BP2D_FUZZ_VERBOSE")) std::fprintf(stderr, "fuzz_render: %s\n", e.what());
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz_render: unexpected exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}
