#include "observables/stress.hpp"

#include <stdexcept>

#include "core/constants.hpp"
#include "forces/pair_geometry.hpp"

namespace rheodem {

Mat3 fluid_stress(const ImposedFlow& flow, double eta_f) { return 2.0 * eta_f * flow.strain_rate; }

Mat3 einstein_stress(const Box& box, const ImposedFlow& flow, const Particles& p, double eta_f) {
  double a3 = 0.0;
  for (double r : p.radius) a3 += r * r * r;
  return (kEinsteinStressletFactor * eta_f * a3 * (1.0 / box.volume())) * flow.strain_rate;
}

StressParts measure_stress(const Box& box, const ImposedFlow& flow, const Particles& p,
                           const PairList& list, const PairBuffers& buf, const ContactHistory& history,
                           const InteractionSettings& settings) {
  StressParts s;
  const double inv_v = 1.0 / box.volume();
  s.fluid = fluid_stress(flow, settings.eta_f);
  s.drag = einstein_stress(box, flow, p, settings.eta_f);

  const ContactParams& contact = settings.contact;
  const bool contacts = settings.contacts;
  if (contacts && (int(history.touching.size()) != list.size() ||
                   (contact.has_dashpots() && int(history.force.size()) != list.size())))
    throw std::logic_error("measure_stress: the contact history is not that of the last evaluation with this list "
                           "and these contact parameters");
  if (settings.lubrication && list.size() > 0 &&
      (int(buf.lubrication_force.size()) != list.size() || !buf.lubrication_kept))
    throw std::logic_error("measure_stress: the last evaluation with these pair buffers did not keep the lubrication "
                           "forces of this list (PairBuffers::keep_lubrication_forces)");
  Mat3& lubrication = s.of(PairLaw::lubrication);
  Mat3& contact_part = s.of(PairLaw::contact);
  const std::vector<const CentralLaw*> central = central_laws_in_use(settings);
  const std::vector<const HistoryLaw*> history_laws = history_laws_in_use(contacts, contact);
  for (const HistoryLaw* law : history_laws)
    if (int(history.of(law->state).size()) != list.size())
      throw std::logic_error("measure_stress: the contact history holds no state of a pair law in use for this list");
  for_each_listed_pair(box, p, list, [&](const PairGeometry& g) {
    if (settings.lubrication && lubrication_acts(g.gap, settings.lub)) {
      const Vec3& fh = buf.lubrication_force[std::size_t(g.q)];
      lubrication -= 0.5 * (outer(fh, g.r) + outer(g.r, fh));
    }
    // The contact force is the spring's (with dashpots, kept by the pair loop).
    if (contacts && history.touching[std::size_t(g.q)] != 0) {
      const Vec3 fc = contact.has_dashpots() ? history.force[std::size_t(g.q)]
                                             : spring_contact_force(g.r, g.a1, g.a2, history.spring[g.q], contact);
      contact_part -= outer(fc, g.r);
      for (const HistoryLaw* law : history_laws)  // (in the contact's slot)
        contact_part -= outer(law->force(history.of(law->state)[std::size_t(g.q)], g.n, -g.gap, g.a1, g.a2, contact), g.r);
    }
    for (const CentralLaw* law : central)
      if (g.gap <= law->range(settings))
        s.of(law->law) -= outer(law->magnitude(g.gap, settings) * g.n, g.r);
  });
  for (Mat3& m : s.pair) m *= inv_v;
  return s;
}

}  // namespace rheodem
