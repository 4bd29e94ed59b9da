#include "observables/contact_statistics.hpp"

#include <algorithm>

#include "forces/pair_geometry.hpp"

namespace rheodem {

ContactStatistics measure_contacts(const Box& box, const Particles& p, const PairList& list,
                                   const ContactHistory& history) {
  ContactStatistics s;
  long sliding = 0;
  Mat3 nn;
  const int n = int(p.size());
  const bool flagged = history.touching.size() == std::size_t(list.size());
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    if (!g.touching()) return;
    ++s.contacts;
    if (flagged && history.sliding[g.q]) ++sliding;
    nn += outer(g.n, g.n);
    s.max_overlap = std::max(s.max_overlap, -g.gap / std::min(g.a1, g.a2));
  });
  if (n > 0) s.mean_contacts = 2.0 * double(s.contacts) / double(n);
  if (s.contacts > 0) {
    s.sliding_fraction = double(sliding) / double(s.contacts);
    s.fabric = (1.0 / double(s.contacts)) * nn - (1.0 / 3.0) * Mat3::identity();
  }
  return s;
}

}  // namespace rheodem
