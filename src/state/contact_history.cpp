#include "state/contact_history.hpp"

#include <algorithm>
#include <utility>

namespace rheodem {

namespace {
// Index of pair (i, j), i < j, in the list, or -1. Lists are short per particle.
int find_pair(const PairList& list, int i, int j) {
  for (int p = list.first[i]; p < list.first[i + 1]; ++p)
    if (list.partner[p] == j) return p;
  return -1;
}

// The pair of particles a and b in either order, and the sign the spring takes
// (-1 when b is the pair's first member).
std::pair<int, double> find_either(const PairList& list, int a, int b) {
  if (a < b) return {find_pair(list, a, b), 1.0};
  return {find_pair(list, b, a), -1.0};
}
}  // namespace

std::vector<StoredContact> stored_contacts(const PairList& list, const ContactHistory& h,
                                           const std::vector<int>& id) {
  std::vector<StoredContact> out;
  const int n = int(list.first.size()) - 1;
  for (int i = 0; i < n; ++i)
    for (int p = list.first[i]; p < list.first[i + 1]; ++p)
      if (h.touching[p]) {
        // Canonical form: the smaller id first, the spring as seen from it.
        const int a = id[i], b = id[list.partner[p]];
        const bool swapped = b < a;
        StoredContact c{std::min(a, b), std::max(a, b), (swapped ? -1.0 : 1.0) * h.spring[p], h.touching[p],
                        h.sliding[p], {}};
        for (int k = 0; k < kPairStateSlots; ++k)
          if (!h.state[std::size_t(k)].empty()) c.state[std::size_t(k)] = state_factor(k, swapped) * h.state[std::size_t(k)][p];
        out.push_back(c);
      }
  return out;
}

int restore_contacts(const PairList& list, const std::vector<StoredContact>& stored,
                     const std::vector<int>& index_of_id, ContactHistory& h) {
  h.resize(list.size());
  for (int k = 0; k < kPairStateSlots; ++k)
    for (const auto& c : stored)
      if (c.state[std::size_t(k)] != Vec3{}) {
        h.state[std::size_t(k)].assign(std::size_t(list.size()), Vec3{});
        break;
      }
  int lost = 0;
  for (const auto& c : stored) {
    const auto [p, sign] = find_either(list, index_of_id[c.i], index_of_id[c.j]);
    if (p < 0) {
      ++lost;
      continue;
    }
    h.spring[p] = sign * c.spring;
    h.touching[p] = c.touching;
    h.sliding[p] = c.sliding;
    for (int k = 0; k < kPairStateSlots; ++k)
      if (!h.state[std::size_t(k)].empty())
        h.state[std::size_t(k)][p] = state_factor(k, sign < 0.0) * c.state[std::size_t(k)];
  }
  return lost;
}

ContactHistory transfer_history(const PairList& old_list, const ContactHistory& old_history,
                                const PairList& new_list, const std::vector<int>& new_index) {
  ContactHistory h;
  h.resize(new_list.size());
  for (int k = 0; k < kPairStateSlots; ++k)
    if (!old_history.state[std::size_t(k)].empty()) h.state[std::size_t(k)].assign(std::size_t(new_list.size()), Vec3{});
  const int n = int(old_list.first.size()) - 1;
  auto now = [&](int k) { return new_index.empty() ? k : new_index[k]; };
  // Each new pair receives at most one old pair (the old list has no duplicates),
  // so the writes below never collide.
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    for (int p = old_list.first[i]; p < old_list.first[i + 1]; ++p) {
      if (!old_history.touching[p]) continue;
      const auto [q, sign] = find_either(new_list, now(i), now(old_list.partner[p]));
      if (q < 0) continue;
      h.spring[q] = sign * old_history.spring[p];
      h.touching[q] = old_history.touching[p];
      h.sliding[q] = old_history.sliding[p];
      for (int k = 0; k < kPairStateSlots; ++k)
        if (!old_history.state[std::size_t(k)].empty())
          h.state[std::size_t(k)][q] = state_factor(k, sign < 0.0) * old_history.state[std::size_t(k)][p];
    }
  }
  return h;
}

}  // namespace rheodem
