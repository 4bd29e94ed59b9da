#include "observables/contact_statistics.hpp"

#include <algorithm>

namespace rheodem {

ContactStatistics measure_contacts(const Box& box, const Particles& p, const PairList& list,
                                   const ContactHistory& history) {
  ContactStatistics s;
  long sliding = 0;
  Mat3 nn;
  const int n = int(p.size());
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const int j = list.partner[q];
      const Vec3 r = pair_vector(box, p.position, list, i, q);
      const double d = norm(r);
      const double delta = p.radius[i] + p.radius[j] - d;
      if (delta <= 0.0) continue;
      ++s.contacts;
      if (history.touching.size() == std::size_t(list.size()) && history.sliding[q]) ++sliding;
      const Vec3 u = r / d;
      nn += outer(u, u);
      s.max_overlap = std::max(s.max_overlap, delta / std::min(p.radius[i], p.radius[j]));
    }
  if (n > 0) s.mean_contacts = 2.0 * double(s.contacts) / double(n);
  if (s.contacts > 0) {
    s.sliding_fraction = double(sliding) / double(s.contacts);
    s.fabric = (1.0 / double(s.contacts)) * nn - (1.0 / 3.0) * Mat3::identity();
  }
  return s;
}

}  // namespace rheodem
