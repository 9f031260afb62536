// SPDX-License-Identifier: MIT
#include "app/cli.h"

#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <fstream>
#include <cstring>
#include <exception>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "bp2d/version.h"
#include "engine/setup/case.h"
#include "engine/setup/case_keys.h"
#include "engine/io/outputs.h"
#include "engine/run/run.h"
#include "engine/run/exit_codes.h"
#include "engine/run/stop_signals.h"
#include "engine/run/run_folder.h"
#include "app/calibrate.h"
#include "app/sweep.h"
#ifdef BP2D_HAVE_RENDER
#include "render/render.h"
#include "render/render_cli.h"
#endif

namespace bp2d {
namespace {

const char* kUsage =
    "usage: bp2d CASE.json [--out DIR] [--overwrite] [--set key.path=value ...] [--quiet] [--force]\n"
    "       bp2d --resume OUTDIR [CASE.json --set ...] [--quiet]   continue a stopped run\n"
    "       bp2d calibrate CASE.json [--target-modulus E] --target-strength S [--target-fractal D] ...\n"
    "                          (bp2d calibrate --help)\n"
    "       bp2d render OUTDIR [--frames N] [--video] ... (bp2d render --help)\n"
    "       bp2d sweep SWEEP.json [--out DIR] [-j N] [--slurm ...] | --collect DIR (bp2d sweep --help)\n"
    "       bp2d keys          every case key, its type, default, unit, range and meaning (Markdown)\n"
    "       bp2d schema        the same as a JSON Schema (draft 2020-12), for editors\n"
    "\n"
    "Simulates the progressive failure of a beam-particle specimen under displacement control, in the\n"
    "laboratory test its case names (loading.test): compression (uniaxial, between platens; the default),\n"
    "tension (direct, glued grips), brazilian (splitting of a disc), bending (three-point, loading.span),\n"
    "biaxial (compression between side walls, loading.lateral_restraint), and any load-unload history\n"
    "(loading.history, e.g. cases/cyclic.json). Shipped cases: cases/*.json. Every case key, its unit and\n"
    "default: bp2d keys (docs/case_reference.md, \"Case files\").\n"
    "  --out DIR          output folder (default out/<case name>): new, empty, or an earlier bp2d run\n"
    "  --overwrite        replace the earlier bp2d run in the output folder (never anything else)\n"
    "  --set key=value    override a case value by its path, e.g. --set specimen.width=0.1\n"
    "                     --set failure.enabled=false (value parsed as JSON, else a string)\n"
    "  --quiet            no report and no progress line\n"
    "  --force            run even with a time step over the stability limit, or a value that looks\n"
    "                     typed in the wrong unit (a modulus under 1 MPa, a strength above the modulus, ...)\n"
    "  --eager-bodies     make every particle a Box2D body from the start (for comparison)\n"
    "  --threads N        threads of the beam, contact and integration stages (solver.threads, default 1):\n"
    "                     the same outputs, byte for byte, for any N; also with --resume\n"
    "  --resume OUTDIR    continue the run in OUTDIR from its newest checkpoint (output.checkpoint_every,\n"
    "                     and on Ctrl-C/SIGTERM): the same outputs, byte for byte, as a run never stopped;\n"
    "                     the case is OUTDIR/case.json (a CASE.json given must be the same case)\n"
    "  --frames N         draw N crack-history stages after the run (output.frames)\n"
    "  --video            write video.mp4 of the run (output.video; needs ffmpeg)\n"
    "  --help, --version\n"
    "Exit codes: 0 completed, 1 the run failed (a blow-up, a failed write), 2 bad input,\n"
    "            3 interrupted (Ctrl-C, SIGTERM, solver.max_wall_s); outputs are kept in every case.\n";

// one line, whatever the user typed (CaseError clips and escapes it)
int bad_input(const std::string& msg) {
  std::fprintf(stderr, "bp2d: error: %s\n", CaseError(msg).what());
  return 2;
}

// bp2d keys / bp2d schema: the case table (engine/setup/case_keys.h) on stdout
int print_case_table(int argc, const char* const* argv) {
  const std::string what = argv[1];
  if (argc > 2)
    return bad_input("bp2d " + what + " takes no arguments; it prints " +
                     (what == "keys" ? "the case keys as Markdown" : "the case files' JSON Schema"));
  const std::string text = what == "keys" ? case_reference_markdown() : case_json_schema().dump(2) + "\n";
  std::fwrite(text.data(), 1, text.size(), stdout);
  return std::fflush(stdout) == 0 && !std::ferror(stdout) ? 0 : 1;
}

}  // namespace

// the case as the command line runs it (app/cli.h)
CaseSpec case_to_run(nlohmann::json j, const std::vector<std::string>& sets, const std::string& base_dir, bool force,
                     bool resume, int threads) {
  for (const std::string& s : sets) apply_override(j, s);
  CaseSpec spec = parse_case(j, base_dir);
  // a unit slip runs into a blow-up or a run where nothing breaks; a resumed run already started
  if (!force && !resume)
    if (const std::string slip = unit_slip(spec); !slip.empty()) throw CaseError(slip);
  if (threads > 0) spec.solver.threads = threads;  // not part of the case: a resume may change it
  // more threads than cores only take turns (64 on 2 cores ran 140x slower): the same bytes on fewer
  if (const int cores = static_cast<int>(std::thread::hardware_concurrency()); cores > 0 && spec.solver.threads > cores) {
    std::fprintf(stderr, "bp2d: warning: %d threads asked for, this machine has %d cores; running on %d (the same outputs)\n",
                 spec.solver.threads, cores, cores);
    spec.solver.threads = cores;
  }
  return spec;
}

std::function<int(RunFolder&, std::string&)> image_stage(const CaseSpec& spec, bool quiet) {
  if (spec.output.frames <= 0 && !spec.output.video) return {};
#ifdef BP2D_HAVE_RENDER
  // drawn by the run from the snapshots it wrote, under its lock and its signal handlers
  return [out = spec.output, quiet](RunFolder& folder, std::string& error) {
    RenderOptions ro;
    ro.frames = out.frames;
    ro.video = out.video;
    ro.width = out.image_width;
    ro.magnification = out.magnification;
    ro.crack_colour = out.crack_colour;
    ro.events = out.events_on_frames;
    ro.quiet = quiet;
    ro.folder = &folder;
    ro.stop_requested = [] { return StopSignals::requested(); };
    return render_outputs(folder.dir(), ro, &error);
  };
#else
  (void)quiet;
  std::fprintf(stderr, "bp2d: warning: images asked for, but this bp2d was built without the renderer\n");
  return {};
#endif
}

int cli_main(int argc, const char* const* argv) {
  if (argc > 1 && (std::string(argv[1]) == "keys" || std::string(argv[1]) == "schema")) return print_case_table(argc, argv);
  if (argc > 1 && std::string(argv[1]) == "calibrate") return calibrate_main(argc, argv);
  if (argc > 1 && std::string(argv[1]) == "sweep") return sweep_main(argc, argv);
  if (argc > 1 && std::string(argv[1]) == "export-packing") return export_packing_main(argc, argv);  // engine/setup/packing_file.h
  if (argc > 1 && std::string(argv[1]) == "render") {
#ifdef BP2D_HAVE_RENDER
    return render_main(argc, argv);
#else
    return bad_input("this bp2d was built without the renderer (cmake -DBP2D_RENDER=ON)");
#endif
  }
  // a Ctrl-C or SIGTERM while the case is read and checked is a clean stop too (exit 3)
  const StopSignals signals;
  std::string case_path, resume_dir;
  std::vector<std::string> sets;
  int threads = 0;  // --threads; 0: the case's solver.threads
  RunOptions opts;
  for (int a = 0; a < argc; ++a) {
    if (a) opts.command_line += ' ';
    opts.command_line += argv[a];
  }
  for (int a = 1; a < argc; ++a) {
    const std::string arg = argv[a];
    auto value = [&](const char* flag) -> const char* {
      if (a + 1 >= argc) return nullptr;
      (void)flag;
      return argv[++a];
    };
    if (arg == "--help" || arg == "-h") {
      std::fputs(kUsage, stdout);
      return 0;
    } else if (arg == "--version") {
      std::printf("bp2d %s\n", BP2D_VERSION);
      return 0;
    } else if (arg == "--out") {
      const char* v = value("--out");
      if (!v || !*v) return bad_input("--out needs a folder, e.g. --out out/run1 (\"\" names none)");
      opts.out_dir = v;
    } else if (arg == "--set") {
      const char* v = value("--set");
      if (!v) return bad_input("--set needs key.path=value, e.g. --set specimen.width=0.1");
      sets.push_back(v);
    } else if (arg.rfind("--set=", 0) == 0) {
      sets.push_back(arg.substr(6));
    } else if (arg == "--overwrite") {
      opts.overwrite = true;
    } else if (arg == "--quiet" || arg == "-q") {
      opts.quiet = true;
    } else if (arg == "--force") {
      opts.force = true;
    } else if (arg == "--eager-bodies") {
      opts.lazy_bodies = false;
    } else if (arg == "--threads") {
      const char* v = value("--threads");
      char* end = nullptr;
      const long n = v ? std::strtol(v, &end, 10) : 0;
      if (!v || *end != '\0' || n < 1 || n > kMaxThreads)
        return bad_input("--threads needs a count from 1 to " + std::to_string(kMaxThreads) + ", e.g. --threads 2");
      threads = static_cast<int>(n);
    } else if (arg == "--resume") {
      const char* v = value("--resume");
      if (!v) return bad_input("--resume needs the output folder of the run to continue, e.g. --resume out/run1");
      resume_dir = v;
    } else if (arg == "--test-signal") {
      // tests only: --test-signal SIGNAL@STEPS raises SIGNAL (a number) once the run reaches STEPS;
      // SIGNAL@start before the case is read, SIGNAL@build once the specimen is built, SIGNAL@images
      // when the images begin
      const char* v = value("--test-signal");
      long long sig = 0, at = -1;
      char where[16] = {};
      if (v && std::sscanf(v, "%lld@%15s", &sig, where) == 2) {
        const std::string w = where;
        char* end = nullptr;
        const long long steps = std::strtoll(where, &end, 10);
        at = w == "images" ? -2 : w == "build" ? -3 : w == "start" ? -4 : (*end == '\0' && steps >= 0) ? steps : -1;
      }
      if (sig <= 0 || at == -1)
        return bad_input("--test-signal needs SIGNAL@STEPS, SIGNAL@start, SIGNAL@build or SIGNAL@images, e.g. --test-signal 9@120");
      opts.test_signal = static_cast<int>(sig);
      opts.test_signal_at = at;
    } else if (arg == "--frames") {
      const char* v = value("--frames");
      if (!v) return bad_input("--frames needs a count, e.g. --frames 4");
      sets.push_back(std::string("output.frames=") + v);
    } else if (arg == "--video") {
      sets.push_back("output.video=true");
    } else if (!arg.empty() && arg[0] == '-') {
      return bad_input("unknown option " + arg + "; see bp2d --help");
    } else if (case_path.empty()) {
      case_path = arg;
    } else {
      return bad_input("more than one case file (" + case_path + ", " + arg + "); give one");
    }
  }
  if (!resume_dir.empty()) {
    if (!opts.out_dir.empty()) return bad_input("--resume OUTDIR and --out: give only --resume, the run continues in OUTDIR");
    if (opts.overwrite) return bad_input("--resume and --overwrite: --resume continues the run, --overwrite starts it again; give one");
    opts.resume = true;
    opts.out_dir = resume_dir;
    if (case_path.empty()) {
      if (!sets.empty()) return bad_input("--set with --resume changes the case; the run continues with its own (" + resume_dir + "/case.json)");
      case_path = resume_dir + "/case.json";
    }
  }
  if (case_path.empty()) return bad_input("no case file; usage: bp2d CASE.json (see bp2d --help)");
  if (opts.test_signal != 0 && opts.test_signal_at == -4) std::raise(opts.test_signal);  // tests only
  try {
    if (opts.resume) check_resume_folder(resume_dir);  // before its case.json is read
    const CaseSpec spec = case_to_run(read_json_file(case_path), sets, std::filesystem::path(case_path).parent_path().string(),
                                      opts.force, opts.resume, threads);
    opts.draw_images = image_stage(spec, opts.quiet);
    const RunResult r = run_case(spec, opts);
    const int code = exit_code(r.status);
    if (r.render_s > 0 && !opts.quiet) std::fprintf(stderr, "bp2d %s: stages: render %.2f s\n", spec.name.c_str(), r.render_s);
    return code;
  } catch (const CaseError& e) {
    return bad_input(e.what());
  } catch (const OutputError& e) {
    std::fprintf(stderr, "bp2d: error: %s\n", CaseError(e.what()).what());
    return kExitFailed;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bp2d: error: %s\n", CaseError(e.what()).what());
    return 1;
  }
}

}  // namespace bp2d
