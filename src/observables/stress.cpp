#include "observables/stress.hpp"

#include <stdexcept>

#include "core/constants.hpp"

namespace rheodem {

Mat3 fluid_stress(const ImposedFlow& flow, double eta_f) { return 2.0 * eta_f * flow.strain_rate; }

Mat3 einstein_stress(const Box& box, const ImposedFlow& flow, const Particles& p, double eta_f) {
  double a3 = 0.0;
  for (double r : p.radius) a3 += r * r * r;
  return (kEinsteinStressletFactor * eta_f * a3 * (1.0 / box.volume())) * flow.strain_rate;
}

StressParts measure_stress(const Box& box, const ImposedFlow& flow, const Particles& p,
                           const PairList& list, const PairBuffers& buf, const ContactHistory& history,
                           const ContactParams& contact, double eta_f) {
  StressParts s;
  const double inv_v = 1.0 / box.volume();
  s.fluid = fluid_stress(flow, eta_f);
  s.drag = einstein_stress(box, flow, p, eta_f);

  if (int(history.touching.size()) != list.size() ||
      (contact.has_dashpots() && int(history.force.size()) != list.size()))
    throw std::logic_error("measure_stress: the contact history is not that of the last evaluation with this list "
                           "and these contact parameters");
  const int n = int(p.size());
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const bool touching = history.touching[q] != 0;
      if (!touching && buf.pair[q].force == Vec3{}) continue;
      const Vec3 r = pair_vector(box, p.position, list, i, q);
      // The pair loop keeps the pair's force, lubrication + contact: the contact part is
      // the spring's (with dashpots, kept by the pair loop), the rest lubrication (for a
      // touching pair to rounding, as is the recomputed spring force).
      const int j = list.partner[q];
      const Vec3 fc = !touching                ? Vec3{}
                      : contact.has_dashpots() ? history.force[q]
                                               : spring_contact_force(r, p.radius[i], p.radius[j],
                                                                      history.spring[q], contact);
      const Vec3 fh = buf.pair[q].force - fc;
      s.lubrication -= 0.5 * (outer(fh, r) + outer(r, fh));
      s.contact -= outer(fc, r);
    }
  s.lubrication *= inv_v;
  s.contact *= inv_v;
  return s;
}

}  // namespace rheodem
