// SPDX-License-Identifier: MIT
#include "engine/thread_team.h"

#include <time.h>

#include <algorithm>

namespace bp2d {
namespace {

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#endif
}

// a few microseconds of spinning before a thread sleeps: a partner later than that is, on a
// loaded machine, most often not running at all, and spinning on would take its core (measured
// under a load of 7 on 2 cores: 0-256 spins about as good as each other, 2000 and 20000 worse)
constexpr int kSpins = 256;

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

thread_local int t_index = 0;  // this thread's index in its team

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
  for (int k = 0; k < kSpins; ++k) {
    if (phase_.load(std::memory_order_acquire) != phase) return;
    cpu_relax();
  }
  while (phase_.load(std::memory_order_acquire) == phase) phase_.wait(phase, std::memory_order_acquire);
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
  for (;;) {
    barrier();
    if (stop_) return;
    (*job_)(t, size_);
    barrier();
  }
}

}  // namespace bp2d
