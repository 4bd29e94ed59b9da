#include "state/contact_history.hpp"

namespace rheodem {

namespace {
// Index of pair (i, j) in the list, or -1. Lists are short per particle.
int find_pair(const PairList& list, int i, int j) {
  for (int p = list.first[i]; p < list.first[i + 1]; ++p)
    if (list.partner[p] == j) return p;
  return -1;
}
}  // namespace

std::vector<StoredContact> stored_contacts(const PairList& list, const ContactHistory& h) {
  std::vector<StoredContact> out;
  const int n = int(list.first.size()) - 1;
  for (int i = 0; i < n; ++i)
    for (int p = list.first[i]; p < list.first[i + 1]; ++p)
      if (h.touching[p]) out.push_back({i, list.partner[p], h.spring[p], h.touching[p], h.sliding[p]});
  return out;
}

int restore_contacts(const PairList& list, const std::vector<StoredContact>& stored,
                     ContactHistory& h) {
  h.resize(list.size());
  int lost = 0;
  for (const auto& c : stored) {
    const int p = find_pair(list, c.i, c.j);
    if (p < 0) {
      ++lost;
      continue;
    }
    h.spring[p] = c.spring;
    h.touching[p] = c.touching;
    h.sliding[p] = c.sliding;
  }
  return lost;
}

ContactHistory transfer_history(const PairList& old_list, const ContactHistory& old_history,
                                const PairList& new_list) {
  ContactHistory h;
  h.resize(new_list.size());
  const int n = int(new_list.first.size()) - 1;
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    for (int p = old_list.first[i]; p < old_list.first[i + 1]; ++p) {
      if (!old_history.touching[p]) continue;
      const int q = find_pair(new_list, i, old_list.partner[p]);
      if (q < 0) continue;
      h.spring[q] = old_history.spring[p];
      h.touching[q] = old_history.touching[p];
      h.sliding[q] = old_history.sliding[p];
    }
  }
  return h;
}

}  // namespace rheodem
