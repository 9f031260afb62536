// SPDX-License-Identifier: MIT
#include "engine/run/stop_signals.h"

#include <atomic>
#include <csignal>

namespace bp2d {
namespace {

std::atomic<bool> g_stop{false};
extern "C" void on_stop_signal(int) { g_stop.store(true); }

}  // namespace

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

}  // namespace bp2d
