#include "observables/stress.hpp"

#include "core/constants.hpp"

namespace rheodem {

Mat3 fluid_stress(const ImposedFlow& flow, double eta_f) { return 2.0 * eta_f * flow.strain_rate; }

Mat3 einstein_stress(const Box& box, const ImposedFlow& flow, const Particles& p, double eta_f) {
  double a3 = 0.0;
  for (double r : p.radius) a3 += r * r * r;
  return (kEinsteinStressletFactor * eta_f * a3 * (1.0 / box.volume())) * flow.strain_rate;
}

StressParts measure_stress(const Box& box, const ImposedFlow& flow, const Particles& p,
                           const PairList& list, const PairBuffers& buf, double eta_f) {
  StressParts s;
  const double inv_v = 1.0 / box.volume();
  s.fluid = fluid_stress(flow, eta_f);
  s.drag = einstein_stress(box, flow, p, eta_f);

  const int n = int(p.size());
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const Vec3& fh = buf.pair[q].lubrication_force;
      const Vec3& fc = buf.pair[q].contact_force;
      if (norm2(fh) == 0.0 && norm2(fc) == 0.0) continue;
      const Vec3 r = pair_vector(box, p.position, list, i, q);
      s.lubrication -= 0.5 * (outer(fh, r) + outer(r, fh));
      s.contact -= outer(fc, r);
    }
  s.lubrication *= inv_v;
  s.contact *= inv_v;
  return s;
}

}  // namespace rheodem
