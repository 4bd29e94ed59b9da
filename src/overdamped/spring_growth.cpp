#include "overdamped/spring_growth.hpp"

#include <limits>

#include "forces/contact.hpp"
#include "forces/pair_geometry.hpp"
#include "forces/pair_laws.hpp"

namespace rheodem {

bool keeps_springs(const InteractionSettings& s) {
  return s.contacts && (s.contact.mu > 0.0 || !history_laws_in_use(s.contacts, s.contact).empty());
}

int grow_springs_of_pairs_open_at(const Box& box_g, const ImposedFlow& flow_g, const Particles& g, const PairList& list,
                                  const std::vector<char>& start_touching, const ContactHistory& start, double h,
                                  const InteractionSettings& growth, ContactHistory& grown) {
  if (!keeps_springs(growth)) return 0;
  const std::vector<const HistoryLaw*> laws = history_laws_in_use(growth.contacts, growth.contact);
  // Uncapped: an open pair has no Coulomb limit at g (its overlap there is negative); the
  // step's end caps the spring at the overlap it ends with.
  ContactParams uncapped = growth.contact;
  if (uncapped.mu > 0.0) uncapped.mu = std::numeric_limits<double>::infinity();
  if (uncapped.mu_r > 0.0) uncapped.mu_r = std::numeric_limits<double>::infinity();
  int count = 0;
  for (int i = 0; i < int(g.size()); ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const std::size_t s = std::size_t(q);
      if (!start_touching[s] || grown.touching[s] != 0) continue;
      const PairGeometry e = listed_pair_geometry(box_g, g, list, i, q);
      PairKinematics k;
      k.r = e.r;
      k.a1 = e.a1;
      k.a2 = e.a2;
      k.U1 = g.velocity[std::size_t(i)];
      k.U2 = g.velocity[std::size_t(e.j)] + flow_g.gradient * e.shift;  // j's image's
      k.W1 = g.angular_velocity[std::size_t(i)];
      k.W2 = g.angular_velocity[std::size_t(e.j)];
      const double delta = -e.gap;  // negative: open at g
      grown.spring[s] = contact_force(k, e.n, delta, start.spring[s], h, uncapped).spring;
      grown.touching[s] = 1;
      grown.sliding[s] = 0;
      for (const HistoryLaw* law : laws) {
        Vec3 state = start.at(law->state, q);
        law->evaluate(state, k, e.n, delta, h, uncapped);
        grown.of(law->state)[s] = state;
      }
      ++count;
    }
  return count;
}

}  // namespace rheodem
