// Per-pair state that a pair law keeps of its own, beyond the contact's tangential spring:
// a vector per listed pair (the rolling spring of rolling resistance). ContactHistory holds
// one array per slot in use and carries it, with the contact's own state, through neighbour
// list rebuilds, re-sorts of the particles, checkpoints and runs started from a saved
// state, and forgets it when the contact opens: a law with a history of its own registers a
// slot here (its name in checkpoints, and how its vector changes when the pair's two
// particles swap places in the list) and needs no code in the history or the checkpoint.
#pragma once

#include <array>
#include <string_view>

namespace rheodem {

enum class PairStateSlot : int { rolling_spring };
inline constexpr int kPairStateSlots = 1;

struct PairStateInfo {
  PairStateSlot slot;
  const char* name;  // its name in checkpoints (stable: a renamed slot no longer reads)
  // The factor the vector takes when the pair's particles swap: -1 for a vector of particle
  // 1 relative to 2 (as the tangential spring), +1 for one the same seen from either.
  double swap_sign;
};

inline constexpr std::array<PairStateInfo, kPairStateSlots> kPairStateInfo = {{
    {PairStateSlot::rolling_spring, "rolling_spring", 1.0},
}};

inline constexpr int state_index(PairStateSlot s) { return int(s); }

// The factor slot k's vector takes between a pair's two member orders (1 where the order
// is the same).
inline double state_factor(int k, bool swapped) {
  return swapped ? kPairStateInfo[std::size_t(k)].swap_sign : 1.0;
}

// The slot of a checkpoint's name, or -1.
inline int pair_state_index(std::string_view name) {
  for (const PairStateInfo& info : kPairStateInfo)
    if (name == info.name) return state_index(info.slot);
  return -1;
}

}  // namespace rheodem
