// SPDX-License-Identifier: MIT
#include "engine/run/run_control.h"

#include <sys/utsname.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <sstream>

#include <nlohmann/json.hpp>

#include "bp2d/version.h"
#include "engine/step/loading.h"

#ifndef BP2D_GIT_HASH
#define BP2D_GIT_HASH "unknown"
#endif

namespace bp2d {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

std::string fmt(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

int exit_code(const std::string& status) {
  if (status == "completed") return kExitCompleted;
  if (status == "interrupted") return kExitInterrupted;
  return kExitFailed;
}

int StopSignals::depth_ = 0;

StopSignals::StopSignals() {
  if (depth_++ == 0) g_stop.store(false);
  struct sigaction sa = {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int_);
  sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  --depth_;
  sigaction(SIGINT, &old_int_, nullptr);
  sigaction(SIGTERM, &old_term_, nullptr);
}

bool StopSignals::requested() { return g_stop.load(); }

double StopWatch::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

std::string StopWatch::stop_reason() const {
  if (StopSignals::requested()) return "interrupted by a signal";
  if (max_wall_s_ > 0 && elapsed() >= max_wall_s_) return "solver.max_wall_s reached";
  return {};
}

int64_t expected_steps(const CaseSpec& c, double dt) {
  const LoadingSpec& l = c.loading;
  const double travel = loading_travel(l);  // a history's legs, reversals included
  // the ramp covers v t_r / 2; past it the platen moves at v
  double t;
  const double ramp_travel = 0.5 * l.velocity * l.ramp_time;
  if (l.ramp_time > 0 && travel <= ramp_travel)
    t = std::sqrt(2 * travel * l.ramp_time / l.velocity);
  else
    t = l.ramp_time + (travel - ramp_travel) / l.velocity;
  const double steps = std::ceil(t / dt);
  if (!(steps < static_cast<double>(c.solver.max_steps))) return c.solver.max_steps;
  return static_cast<int64_t>(steps);
}

void check_platen_travel(const CaseSpec& c, double dt) {
  // 1 % of a diameter per step already pushes the platen deeper than a contact's elastic overlap
  // at the specimen's strength in one step (0.6 % of a diameter for Table 1); 100 steps is the
  // least that can show a load ramp
  constexpr double kMaxTravelPerStep = 0.01;
  constexpr double kMinSteps = 100;
  // the smallest disc's diameter (a random packing's spread below the mean)
  const double spread = c.specimen.packing == PackingType::random ? c.specimen.diameter_spread : 0.0;
  const double d = c.specimen.particle_diameter * (1 - spread), per_step = c.loading.velocity * dt;
  if (per_step > kMaxTravelPerStep * d)
    throw CaseError("loading.velocity: " + fmt(c.loading.velocity) + " m/s moves the platen " + fmt(per_step / d) +
                    " of a particle diameter per step (dt = " + fmt(dt) + " s); make it at most " +
                    fmt(kMaxTravelPerStep * d / dt) + " m/s (0.01 of a diameter per step)");
  const double steps = c.loading.max_displacement / per_step + c.loading.ramp_time / dt;
  if (steps < kMinSteps)
    throw CaseError("loading.velocity: the platen reaches loading.max_displacement in " + fmt(std::ceil(steps)) +
                    " steps (dt = " + fmt(dt) + " s); lower the velocity or raise loading.max_displacement so that it "
                    "takes at least 100");
}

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

std::string human_duration(double s) {
  char buf[64];
  if (!std::isfinite(s)) return "unknown";
  if (s >= 3600) std::snprintf(buf, sizeof buf, "%.0fh%02.0fm", std::floor(s / 3600), std::floor(std::fmod(s, 3600) / 60));
  else if (s >= 60) std::snprintf(buf, sizeof buf, "%.0fm%02.0fs", std::floor(s / 60), std::floor(std::fmod(s, 60)));
  else std::snprintf(buf, sizeof buf, "%.1fs", s);
  return buf;
}

}  // namespace bp2d
