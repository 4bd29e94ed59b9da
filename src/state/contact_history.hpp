// Tangential spring of every listed pair (aligned with the neighbour list's pair
// order). It survives neighbour-list rebuilds by being carried over, pair by pair,
// from the old list to the new one; a pair absent from the new list is too far
// apart to touch, so its history is rightly dropped.
//
// The spring u of pair (i, j) is the tangential displacement of i relative to j;
// when a re-sort of the particles makes j the first member of the pair, the same
// physical spring is -u (forces and torques are unchanged, see contact.hpp).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "neighbours/pair_list.hpp"
#include "state/pair_state.hpp"

namespace rheodem {

struct ContactHistory {
  std::vector<Vec3> spring;            // tangential spring u of each listed pair
  std::vector<std::uint8_t> touching;  // in contact at the last force evaluation
  std::vector<std::uint8_t> sliding;   // at the Coulomb limit at the last evaluation
  // With contact dashpots only (ContactParams::has_dashpots), the contact force on the
  // pair's first particle at the last evaluation, for the stress by origin
  // (observables/stress.hpp), zero where the pair did not touch; empty otherwise (the
  // stress recomputes a spring's force). Not carried over rebuilds or stored in
  // checkpoints: the next evaluation writes it again.
  std::vector<Vec3> force;
  // The pair laws' own states (state/pair_state.hpp), one vector per listed pair in each
  // slot a law in use keeps, zero where the pair does not touch; empty slots otherwise.
  std::array<std::vector<Vec3>, kPairStateSlots> state;

  void resize(int pairs) {
    spring.assign(pairs, Vec3{});
    touching.assign(pairs, 0);
    sliding.assign(pairs, 0);
    force.clear();
    for (auto& s : state) s.clear();
  }
  bool keeps(PairStateSlot s) const { return !state[std::size_t(state_index(s))].empty(); }
  std::vector<Vec3>& of(PairStateSlot s) { return state[std::size_t(state_index(s))]; }
  const std::vector<Vec3>& of(PairStateSlot s) const { return state[std::size_t(state_index(s))]; }
  // Pair q's state in slot s (zero where the slot is not kept).
  Vec3 at(PairStateSlot s, int q) const { return keeps(s) ? of(s)[std::size_t(q)] : Vec3{}; }
};

// One stored contact, identified by the ids of its particles (for checkpoints and
// for carrying contacts into a new run); spring as seen from particle i.
struct StoredContact {
  int i = 0, j = 0;
  Vec3 spring;
  std::uint8_t touching = 0, sliding = 0;
  // The laws' own states (state/pair_state.hpp), as seen from particle i; a slot that is
  // zero in every stored contact is not kept.
  std::array<Vec3, kPairStateSlots> state{};
};

// The contacts with a history worth keeping (touching pairs), in pair order, each
// with i < j (ids); `id` maps storage indices to particle ids.
std::vector<StoredContact> stored_contacts(const PairList& list, const ContactHistory& h,
                                           const std::vector<int>& id);

// History for `list` taking each stored contact's state (pairs not found start fresh);
// `index_of_id` maps ids to storage indices. Returns the number of stored contacts
// that found no pair in the list.
int restore_contacts(const PairList& list, const std::vector<StoredContact>& stored,
                     const std::vector<int>& index_of_id, ContactHistory& h);

// History for a rebuilt list, carried over from the previous list. `new_index`
// maps the storage index a particle had when the old list was built to its index
// now (empty: the order did not change).
ContactHistory transfer_history(const PairList& old_list, const ContactHistory& old_history,
                                const PairList& new_list, const std::vector<int>& new_index = {});

}  // namespace rheodem
