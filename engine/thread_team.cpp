// SPDX-License-Identifier: MIT
#include "engine/thread_team.h"

#include <time.h>

#include <algorithm>
#include <chrono>

#include "engine/float_mode.h"

namespace bp2d {
namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// How long a waiting thread spins before it sleeps. Waking a sleeper costs tens of microseconds
// (a futex wake and the scheduler), which, paid at each of a step's stages, cost more than the
// second thread gained on 1e4 particles: a waiter spins as long as its recent waits lasted (up to
// kMaxSpin), so on free cores the partner is caught spinning. A wait longer than that is, on a
// loaded machine, most often a partner not running at all, and spinning on would take its core
// (libgomp's 300000-spin default ran 8x slower than one thread under a load of 7): each such
// wait halves the spin, down to kMinSpin.
constexpr auto kMinSpin = std::chrono::microseconds(2);
constexpr auto kMaxSpin = std::chrono::microseconds(200);
constexpr int kSpinsPerClockRead = 16;

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

thread_local int t_index = 0;  // this thread's index in its team
thread_local std::chrono::nanoseconds t_spin = kMinSpin;  // this thread's spin before it sleeps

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
  const Clock::time_point start = Clock::now(), give_up = start + t_spin;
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
  const FlushSubnormals flush;  // the stages' mode on the team's threads too (engine/float_mode.h)
  for (;;) {
    barrier();
    if (stop_) return;
    (*job_)(t, size_);
    barrier();
  }
}

}  // namespace bp2d
