// SPDX-License-Identifier: MIT
#include "engine/core/thread_team.h"

#include <sys/resource.h>
#include <time.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "engine/core/float_mode.h"

namespace bp2d {
namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// How long a waiting thread spins before it sleeps. Waking a sleeper costs tens of microseconds
// (a futex wake and the scheduler), which, paid at each of a step's stages, cost more than the
// second thread gained on 1e4 particles: on free cores a waiter spins as long as its recent waits
// lasted (up to kMaxSpin), and the partner is caught spinning. But on a loaded machine a late
// partner is most often one that is not running, and spinning on takes the core it needs
// (libgomp's 300000-spin default ran 8x slower than one thread under a load of 7; this team, with
// the spin alone, 8x slower beside two busy processes): a thread that the scheduler preempted
// kLoadedSwitches times or more within its last kLoadWindow marks the team loaded (a quiet
// machine preempts a thread a few times a second, a loaded one every time slice, some 3 ms), and
// a loaded team's waiters sleep after kMinSpin.
constexpr auto kMinSpin = std::chrono::microseconds(2);
constexpr auto kMaxSpin = std::chrono::microseconds(200);
constexpr int kSpinsPerClockRead = 16;
constexpr auto kLoadWindow = std::chrono::milliseconds(20);
constexpr long kLoadedSwitches = 3;

long involuntary_switches() {
  rusage u{};
  getrusage(RUSAGE_THREAD, &u);
  return u.ru_nivcsw;
}

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

thread_local int t_index = 0;  // this thread's index in its team
thread_local std::chrono::nanoseconds t_spin = kMinSpin;  // this thread's spin before it sleeps
thread_local std::chrono::steady_clock::time_point t_window;  // this thread's load window's start
thread_local long t_switches = 0;                              // its involuntary switches then

}  // namespace

ThreadTeam::ThreadTeam(int threads) : size_(threads < 1 ? 1 : threads), waiting_(size_) {
  phase_cpu_.assign(size_, 0.0);
  phase_start_.assign(size_, 0.0);
  workers_.reserve(size_ - 1);
  for (int t = 1; t < size_; ++t) workers_.emplace_back([this, t] { worker(t); });
}

ThreadTeam::~ThreadTeam() {
  stop_ = true;
  barrier();  // the workers' start
  for (std::thread& w : workers_) w.join();
}

void ThreadTeam::end_phase() {
  const double now = thread_cpu_s();
  phase_cpu_[t_index] = now - phase_start_[t_index];
}

void ThreadTeam::barrier() {
  if (size_ == 1) return;
  const bool timed = profiling_;
  if (timed) end_phase();
  wait_for_all();
  if (timed) phase_start_[t_index] = thread_cpu_s();
}

void ThreadTeam::wait_for_all() {
  const uint32_t phase = phase_.load(std::memory_order_acquire);
  if (waiting_.fetch_sub(1, std::memory_order_acq_rel) == 1) {  // the last one in opens it
    if (profiling_) {
      critical_cpu_s_ += *std::max_element(phase_cpu_.begin(), phase_cpu_.end());
      lead_cpu_s_ += phase_cpu_[0];
    }
    waiting_.store(size_, std::memory_order_relaxed);
    phase_.store(phase + 1, std::memory_order_release);
    phase_.notify_all();
    return;
  }
  using Clock = std::chrono::steady_clock;
  const Clock::time_point start = Clock::now();
  if (start - t_window > kLoadWindow) {
    const long switches = involuntary_switches();
    const uint64_t me = uint64_t(1) << (t_index % 64);
    if (switches - t_switches >= kLoadedSwitches) loaded_.fetch_or(me, std::memory_order_relaxed);
    else loaded_.fetch_and(~me, std::memory_order_relaxed);
    t_window = start, t_switches = switches;
  }
  const bool loaded = loaded_.load(std::memory_order_relaxed) != 0;
  const Clock::time_point give_up = start + (loaded ? kMinSpin : t_spin);
  do {
    for (int k = 0; k < kSpinsPerClockRead; ++k) {
      if (phase_.load(std::memory_order_acquire) != phase) return;
      cpu_relax();
    }
  } while (Clock::now() < give_up);
  while (phase_.load(std::memory_order_acquire) == phase) phase_.wait(phase, std::memory_order_acquire);
  // slept: spin long enough for a wait like this one next time, or less if it was long
  const auto waited = std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now() - start);
  t_spin = waited < kMaxSpin ? std::min<std::chrono::nanoseconds>(2 * waited, kMaxSpin)
                             : std::max<std::chrono::nanoseconds>(t_spin / 2, kMinSpin);
}

void ThreadTeam::run(const std::function<void(int, int)>& f) {
  if (size_ == 1) {
    f(0, 1);
    return;
  }
  job_ = &f;
  barrier();  // start: the job is published to the workers by the barrier's release/acquire
  f(0, size_);
  barrier();  // end: every thread's writes are visible to the caller
}

void ThreadTeam::worker(int t) {
  t_index = t;
  const FlushSubnormals flush;  // the stages' mode on the team's threads too (engine/core/float_mode.h)
  for (;;) {
    barrier();
    if (stop_) return;
    (*job_)(t, size_);
    barrier();
  }
}

std::vector<double> balanced_shares(const std::vector<double>& busy_s, const std::vector<double>& items) {
  double slowest = 0, fastest = INFINITY, total = 0;
  for (double b : busy_s) slowest = std::max(slowest, b), fastest = std::min(fastest, b);
  for (double n : items) total += n;
  if (!(slowest > 1.02 * fastest) || !(total > 0)) return {};
  // each thread's rate, items per second; a thread that had none is given the others' mean, and
  // the split goes the whole way (its own rate would be 0, and its share would stay 0 for good)
  std::vector<double> share(items.size());
  double rates = 0, measured = 0;
  int with_items = 0;
  for (size_t t = 0; t < items.size(); ++t)
    if (items[t] > 0) share[t] = items[t] / std::max(busy_s[t], 1e-12), measured += share[t], ++with_items;
  const bool any_empty = with_items < static_cast<int>(items.size());
  for (size_t t = 0; t < items.size(); ++t) rates += share[t] = items[t] > 0 ? share[t] : measured / with_items;
  for (size_t t = 0; t < items.size(); ++t)
    share[t] = any_empty ? share[t] / rates : 0.5 * share[t] / rates + 0.5 * items[t] / total;
  return share;
}

}  // namespace bp2d
