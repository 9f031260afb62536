// SPDX-License-Identifier: MIT
#include "engine/step/neighbour_list.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace bp2d {

NeighbourList::NeighbourList(const Model& m, const ContactSetup& setup, const Walls& walls, const ContactFaults& faults)
    : m_(m),
      walls_(walls),
      particle_(setup.particle),
      threaded_min_bodies_(setup.threaded_min_bodies),
      drop_pairs_(faults.drop_pairs),
      broad_(m, setup.skin, faults) {
  trigger_ = 0.45 * setup.skin * (m.p_radius.empty() ? 0 : *std::min_element(m.p_radius.begin(), m.p_radius.end()));
  ref_ux_.assign(m.np(), 0);
  ref_uy_.assign(m.np(), 0);
  wall_listed_.assign(m.np(), 0);
}

void NeighbourList::set_reference(int p, const State& s) {
  ref_ux_[p] = s.ux[p];
  ref_uy_[p] = s.uy[p];
}

void NeighbourList::add_body(int p, const State& s) {
  if (broad_.has_body(p)) return;
  set_reference(p, s);
  broad_.add_body(p, m_.p_x0[p] + s.ux[p], m_.p_y0[p] + s.uy[p]);
}

// wall w's box where its reference advance puts it
void NeighbourList::place_wall(int w) {
  const Plane& pl = walls_.plane[w];
  const double a = pl.moves ? (w == kTop ? ref_platen_ : w >= kLeft ? ref_side_[w - kLeft] : 0.0) : 0.0;
  broad_.place_wall(w, walls_.cx[w] + pl.nx * a, walls_.cy[w] + pl.ny * a, walls_.hx[w], walls_.hy[w]);
}

void NeighbourList::place_walls() {
  for (int w = 0; w < kWalls; ++w)
    if (walls_.present[w]) place_wall(w);
}

bool NeighbourList::listed_kind(int b) const {  // tests only: a pair finder that drops one kind of pair
  return !((drop_pairs_ == 1 && b >= m_.np()) || (drop_pairs_ == 2 && b < m_.np()));
}

ListedPair NeighbourList::new_pair(int a, int b) const {
  const int np = m_.np();
  const double m_eff = b >= np ? m_.p_mass[a] : m_.p_mass[a] * m_.p_mass[b] / (m_.p_mass[a] + m_.p_mass[b]);
  const ContactLaw law = b < np ? particle_ : walls_.law(b - np, particle_);
  return {a, b, 0.0, std::numeric_limits<int64_t>::min(), contact_damping(law, m_eff)};
}

int NeighbourList::first_pair_from(int p) const {
  const ListedPair probe{p, -1, 0.0, 0, 0.0};
  return static_cast<int>(std::lower_bound(pairs_.begin(), pairs_.end(), probe, before) - pairs_.begin());
}

bool NeighbourList::listed(int a, int b) const {
  const ListedPair probe{a, b, 0.0, 0, 0.0};
  auto it = std::lower_bound(pairs_.begin(), pairs_.end(), probe, before);
  return it != pairs_.end() && same(*it, probe);
}

// The new list's pairs (p, q > p) of particles p in [first, last), in key order, from the tree at
// the reference poses.
void NeighbourList::list_pairs(int first, int last, const State& s, std::vector<int>& candidates,
                               std::vector<ListedPair>& out) const {
  for (int p = first; p < last; ++p) {
    if (!broad_.has_body(p)) continue;
    broad_.skin_neighbours(p, candidates);
    for (int q : candidates)
      if (q > p && listed_kind(q) && (q >= m_.np() || !bonded(m_, s, p, q))) out.push_back(new_pair(p, q));
  }
}

bool NeighbourList::needs_build(const State& s, ThreadTeam* team) {
  if (stale_) return true;
  const double t2 = trigger_ * trigger_;
  if (walls_.present[kTop] && std::abs(s.platen_displacement - ref_platen_) > trigger_) return true;
  // a moving side wall as a particle (its travel alone against the trigger, as the platen's)
  for (int w = kLeft; w <= kRight; ++w)
    if (walls_.present[w] && walls_.plane[w].moves && std::abs(s.side_advance[w - kLeft] - ref_side_[w - kLeft]) > trigger_)
      return true;
  const std::vector<int>& active = broad_.bodies();
  auto far_in = [&](int first, int last) {
    bool far = false;
    for (int e = first; e < last; ++e) {
      const int p = active[e];
      const double dx = s.ux[p] - ref_ux_[p], dy = s.uy[p] - ref_uy_[p];
      far |= dx * dx + dy * dy > t2;
    }
    return far;
  };
  const int n = static_cast<int>(active.size());
  if (!team || n < threaded_min_bodies_) return far_in(0, n);
  moved_.resize(team->size());
  team->run([&](int t, int T) {
    int first, last;
    ThreadTeam::range(n, t, T, first, last);
    moved_[t].value = far_in(first, last);
  });
  for (const PerThread<bool>& f : moved_)
    if (f.value) return true;
  return false;
}

void NeighbourList::note_wall_pairs(const std::vector<ListedPair>& pairs) {
  for (const ListedPair& p : pairs)
    if (p.b >= m_.np()) wall_listed_[p.a] |= uint8_t(1u << (p.b - m_.np()));
}

void NeighbourList::build(const State& s, ThreadTeam* team) {
  for (int p : broad_.bodies()) {
    set_reference(p, s);
    broad_.move_body(p, m_.p_x0[p] + s.ux[p], m_.p_y0[p] + s.uy[p]);
  }
  if (walls_.present[kTop]) {
    ref_platen_ = s.platen_displacement;
    place_wall(kTop);
  }
  for (int w = kLeft; w <= kRight; ++w)
    if (walls_.present[w] && walls_.plane[w].moves) {
      ref_side_[w - kLeft] = s.side_advance[w - kLeft];
      place_wall(w);
    }
  scratch_.clear();
  const int np = m_.np();
  const int threads = team && broad_.bodies().size() >= static_cast<size_t>(threaded_min_bodies_) ? team->size() : 1;
  if (threads == 1) {
    list_pairs(0, np, s, found_, scratch_);
  } else {
    // chunks of kBuildChunk bodies, one a thread per round, their pairs joined in chunk order
    // after each round: a thread holds only one chunk's pairs aside (the list's memory)
    constexpr int kBuildChunk = 2048;
    std::vector<int> bounds = {0};
    for (int p = 0, seen = 0; p < np; ++p)
      if (broad_.has_body(p) && ++seen % kBuildChunk == 0) bounds.push_back(p + 1);
    if (bounds.back() != np) bounds.push_back(np);
    const int chunks = static_cast<int>(bounds.size()) - 1;
    build_found_.resize(threads);
    build_pairs_.resize(threads);
    team->run([&](int t, int T) {
      for (int round = 0; round < chunks; round += T) {
        const int c = round + t;
        build_pairs_[t].value.clear();
        if (c < chunks) list_pairs(bounds[c], bounds[c + 1], s, build_found_[t].value, build_pairs_[t].value);
        team->barrier();
        if (t == 0)
          for (const PerThread<std::vector<ListedPair>>& part : build_pairs_)
            scratch_.insert(scratch_.end(), part.value.begin(), part.value.end());
        team->barrier();
      }
    });
  }
  // springs: both lists in key order; every pair that touched is listed again
  size_t i = 0;
  for (ListedPair& n : scratch_) {
    while (i < pairs_.size() && before(pairs_[i], n)) ++i;
    if (i < pairs_.size() && same(pairs_[i], n)) n.xi = pairs_[i].xi, n.seen = pairs_[i].seen, n.roll = pairs_[i].roll;
  }
  pairs_.swap(scratch_);
  std::fill(wall_listed_.begin(), wall_listed_.end(), uint8_t(0));
  note_wall_pairs(pairs_);
  stale_ = false;
}

// new pair entries from scratch_ (sorted, unique keys) into the list, keeping listed ones, in
// place: each new pair's place found by binary search, then the pairs after each place moved up
// by memmove, from the back. A fracturing specimen adds pairs nearly every step; a merge into a
// second list copied every pair every step, and its reallocation page-faulted (perf: the failure
// stage's cost at 1e4 particles breaking beams every step).
void NeighbourList::merge_new_pairs() {
  inserted_before_.clear();
  size_t kept = 0, from = 0;
  for (const ListedPair& p : scratch_) {
    from = static_cast<size_t>(std::lower_bound(pairs_.begin() + static_cast<std::ptrdiff_t>(from), pairs_.end(), p, before) -
                               pairs_.begin());
    if (from < pairs_.size() && same(pairs_[from], p)) continue;  // listed: its spring stays
    inserted_before_.push_back(static_cast<int>(from));
    scratch_[kept++] = p;
  }
  scratch_.resize(kept);
  const size_t old = pairs_.size();
  pairs_.resize(old + kept);
  size_t hi = old;  // pairs [pos, hi) move up by the number of new pairs at or before them
  for (size_t j = kept; j-- > 0;) {
    const size_t pos = static_cast<size_t>(inserted_before_[j]);
    std::move_backward(pairs_.begin() + static_cast<std::ptrdiff_t>(pos), pairs_.begin() + static_cast<std::ptrdiff_t>(hi),
                       pairs_.begin() + static_cast<std::ptrdiff_t>(hi + j + 1));
    pairs_[pos + j] = scratch_[j];
    hi = pos;
  }
}

bool NeighbourList::add(const State& s, const std::vector<int>& newcomers, const std::vector<BreakEvent>& events) {
  scratch_.clear();
  for (int p : newcomers) {
    broad_.skin_neighbours(p, found_);
    for (int q : found_) {
      if (!listed_kind(q)) continue;
      if (q < m_.np() && bonded(m_, s, p, q)) continue;
      scratch_.push_back(new_pair(std::min(p, q), std::max(p, q)));
    }
  }
  for (const BreakEvent& e : events) {
    const int a = std::min(m_.b_i[e.beam], m_.b_j[e.beam]), b = std::max(m_.b_i[e.beam], m_.b_j[e.beam]);
    if (listed_kind(b)) scratch_.push_back(new_pair(a, b));
  }
  std::sort(scratch_.begin(), scratch_.end(), before);
  scratch_.erase(std::unique(scratch_.begin(), scratch_.end(), same), scratch_.end());
  if (!scratch_.empty()) merge_new_pairs();
  note_wall_pairs(scratch_);  // the pairs listed before were noted when they came
  return !scratch_.empty();
}

}  // namespace bp2d
