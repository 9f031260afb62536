// SPDX-License-Identifier: MIT
#include "engine/events.h"

#include <algorithm>
#include <cmath>

namespace bp2d {

double energy_magnitude(double energy_J) {
  return (std::log10(std::max(energy_J, 1e-300)) - 4.8) / 1.5;
}

double AeEvent::magnitude() const { return energy_magnitude(energy); }

double b_value(const std::vector<double>& magnitudes) {
  if (static_cast<int>(magnitudes.size()) < kMinEventsForB) return 0;
  double mean = 0, lowest = INFINITY;
  for (double m : magnitudes) mean += m, lowest = std::min(lowest, m);
  mean /= static_cast<double>(magnitudes.size());
  return mean > lowest ? std::log10(std::exp(1.0)) / (mean - lowest) : 0;
}

void EventClusterer::add(const std::vector<Break>& breaks, double time_s) {
  for (const Break& b : breaks) {
    // the nearest open event still within reach in time and space
    AeEvent* best = nullptr;
    double best_d = INFINITY;
    for (AeEvent& e : open_) {
      if (b.step - e.last_step > kJoinSteps) continue;
      const double d = std::hypot(b.x - e.x(), b.y - e.y());
      if (d <= join_radius_ && d < best_d) best = &e, best_d = d;
    }
    if (!best) {
      open_.push_back(AeEvent{});
      best = &open_.back();
      best->id = next_id_++;
      best->first_step = b.step;
      best->time_s = time_s;
    }
    best->last_step = b.step;
    best->sx += b.x, best->sy += b.y;
    ++best->breaks;
    best->tension_breaks += b.tension;
    best->energy += b.energy;
  }
}

std::vector<AeEvent> EventClusterer::close_before(int64_t step) {
  std::vector<AeEvent> closed;
  auto stale = [&](const AeEvent& e) { return step - e.last_step > kJoinSteps; };
  for (const AeEvent& e : open_)
    if (stale(e)) closed.push_back(e), magnitudes_.push_back(e.magnitude());
  open_.erase(std::remove_if(open_.begin(), open_.end(), stale), open_.end());
  return closed;  // open_ is in id order, and so is this
}

std::vector<AeEvent> EventClusterer::close_all() {
  std::vector<AeEvent> closed = std::move(open_);
  open_.clear();
  for (const AeEvent& e : closed) magnitudes_.push_back(e.magnitude());
  return closed;
}

void EventClusterer::save(ByteWriter& w) const {
  w.put(next_id_);
  w.put(static_cast<int64_t>(open_.size()));
  for (const AeEvent& e : open_) {
    for (int64_t v : {e.id, e.first_step, e.last_step}) w.put(v);
    for (double v : {e.time_s, e.sx, e.sy, e.energy}) w.put(v);
    w.put(static_cast<int32_t>(e.breaks));
    w.put(static_cast<int32_t>(e.tension_breaks));
  }
  w.put_vector(magnitudes_);
}

void EventClusterer::restore(ByteReader& r) {
  next_id_ = r.get<int64_t>();
  const int64_t n = r.get<int64_t>();
  if (n < 0 || n > (int64_t(1) << 32)) r.fail("an open event count out of range");
  open_.assign(static_cast<size_t>(n), AeEvent{});
  for (AeEvent& e : open_) {
    for (int64_t* v : {&e.id, &e.first_step, &e.last_step}) *v = r.get<int64_t>();
    for (double* v : {&e.time_s, &e.sx, &e.sy, &e.energy}) *v = r.get<double>();
    e.breaks = r.get<int32_t>();
    e.tension_breaks = r.get<int32_t>();
    if (e.breaks <= 0) r.fail("an event without breaks");
  }
  magnitudes_ = r.get_vector<double>();
}

}  // namespace bp2d
