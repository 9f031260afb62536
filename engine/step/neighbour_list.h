// SPDX-License-Identifier: MIT
// The contact stage's Verlet neighbour list: every pair whose skin circles (radius r (1 + skin))
// overlapped at the reference poses, from the broadphase (broad_phase.h), in pair-key order
// ((a, b) lexicographic), so that forces add up in one order. It is rebuilt once a particle (or
// a moving wall) has moved `trigger` = 0.45 skin r_min from its reference pose: two particles
// then close at most 2 trigger = 0.9 skin r_min, a particle and a wall 0.9 skin r_min, less than
// the skin either pair was listed with; a pair left out cannot overlap before the next build.
// Between builds, particles that become contact-capable and pairs that a broken beam frees are
// added with their reference pose now, so the promise still holds. Each pair carries its
// tangential spring; a build carries the springs over by key.
#pragma once

#include <cstdint>
#include <vector>

#include "engine/core/model.h"
#include "engine/core/state.h"
#include "engine/core/thread_team.h"
#include "engine/step/broad_phase.h"
#include "engine/step/contact.h"
#include "engine/step/contact_faults.h"
#include "engine/step/failure.h"
#include "engine/step/walls.h"

namespace bp2d {

struct ListedPair {
  int a, b;        // particles a < b; b >= np: the wall b - np (its key: NeighbourList::key(a, b))
  double xi;       // tangential spring stretch [m]
  int64_t seen;    // step it last touched (its spring counts only from the step before)
  double damping;  // the pair's dashpot, contact_damping() [N s/m]
  double roll = 0; // the rolling spring's relative rotation [rad] (contact.rolling_coefficient > 0)
};
// key order, which is (a, b) in lexicographic order; the key itself is not kept (8 B a pair)
inline bool before(const ListedPair& x, const ListedPair& y) { return x.a != y.a ? x.a < y.a : x.b < y.b; }
inline bool same(const ListedPair& x, const ListedPair& y) { return x.a == y.a && x.b == y.b; }

// particles i and j are linked by an intact beam
inline bool bonded(const Model& m, const State& s, int i, int j) {
  for (int k = m.adj_start[i]; k < m.adj_start[i + 1]; ++k)
    if (m.other_end(k, i) == j && s.beam_status[m.adj_beam[k]] == BeamStatus::intact) return true;
  return false;
}

class NeighbourList {
 public:
  NeighbourList(const Model& m, const ContactSetup& setup, const Walls& walls, const ContactFaults& faults);

  // the contact-capable particles (proxies in the broadphase), and the walls' proxies (after the
  // bodies, at their rest places)
  bool has_body(int p) const { return broad_.has_body(p); }
  const std::vector<int>& bodies() const { return broad_.bodies(); }
  void add_body(int p, const State& s);
  void place_walls();
  double units_per_metre() const { return broad_.units_per_metre(); }

  // Some particle or moving wall has moved `trigger` since the reference poses, or the list is
  // stale (never built, restored). With a team, the bodies' check on its threads: serial, it was
  // about 3 % of the post-peak 1e5 step on two threads.
  bool needs_build(const State& s, ThreadTeam* team);
  void mark_stale() { stale_ = true; }
  bool stale() const { return stale_; }
  // The whole list anew from the current poses; springs carried over by key. With a team, the
  // queries (the build's cost: the tree's nodes miss the cache) are shared between its threads
  // by chunks of particles, and their pairs joined in particle order: the list of one thread.
  void build(const State& s, ThreadTeam* team);
  // Particles that just got a proxy, and the pairs of beams just broken, into the list without a
  // rebuild. True if it added pairs: inserted_before() then says where.
  bool add(const State& s, const std::vector<int>& newcomers, const std::vector<BreakEvent>& events);
  // the last add's new pairs: for each, in order, the old index it went before
  const std::vector<int>& inserted_before() const { return inserted_before_; }

  std::vector<ListedPair>& pairs() { return pairs_; }
  const std::vector<ListedPair>& pairs() const { return pairs_; }
  // the first listed pair whose particle a is at least p
  int first_pair_from(int p) const;
  // the pair (a < b) is listed
  bool listed(int a, int b) const;
  // bit w: the list holds particle p's pair with wall w
  const std::vector<uint8_t>& wall_listed() const { return wall_listed_; }
  uint64_t key(int a, int b) const {  // a < b, b >= np a wall
    return static_cast<uint64_t>(a + 1) * (m_.np() + 1 + kWalls) + static_cast<uint64_t>(b + 1);
  }
  uint64_t key_base() const { return static_cast<uint64_t>(m_.np()) + 1 + kWalls; }
  // a pair with a fresh spring (checkpoints: appended in key order, before the next build)
  ListedPair new_pair(int a, int b) const;
  void append(const ListedPair& p) { pairs_.push_back(p); }

 private:
  void set_reference(int p, const State& s);
  void place_wall(int w);
  bool listed_kind(int b) const;  // ContactFaults::drop_pairs
  void list_pairs(int first, int last, const State& s, std::vector<int>& candidates, std::vector<ListedPair>& out) const;
  void merge_new_pairs();
  void note_wall_pairs(const std::vector<ListedPair>& pairs);  // their walls into wall_listed_

  const Model& m_;
  const Walls& walls_;
  ContactLaw particle_;
  int threaded_min_bodies_;
  int drop_pairs_;
  BroadPhase broad_;
  std::vector<ListedPair> pairs_, scratch_;
  bool stale_ = true;                   // build before the next force evaluation
  double trigger_;                      // rebuild once a particle or a moving wall moves this far [m]
  std::vector<double> ref_ux_, ref_uy_; // displacement at the reference pose [m]
  double ref_platen_ = 0;               // platen travel at the reference pose [m]
  double ref_side_[2] = {0, 0};         // the side walls' advance at the reference pose [m]
  std::vector<uint8_t> wall_listed_;
  std::vector<int> inserted_before_;
  std::vector<int> found_;              // query scratch
  // the build's queries on the team's threads: each thread's candidates and new pairs
  std::vector<PerThread<std::vector<int>>> build_found_;
  std::vector<PerThread<std::vector<ListedPair>>> build_pairs_;
  std::vector<PerThread<bool>> moved_;  // per thread: a body of its range moved too far
};

}  // namespace bp2d
