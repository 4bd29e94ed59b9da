// Bulk stress by origin, Cauchy convention (positive viscosity, P > 0 in
// compression; MODEL.md corrects the paper's mixed signs):
//   sigma = 2 eta_f E_inf                                   (fluid)
//         + (1/V) sum_i (20 pi/3) eta_f a_i^3 E_inf          (drag: Einstein stresslets)
//         + sum over the pair laws (forces/pair_laws.hpp) of their parts:
//           (1/V) sum_pairs -(1/2)(F_h r^T + r F_h^T)        (lubrication)
//           (1/V) sum_contacts -F_c r^T                      (contact)
//           (1/V) sum_pairs -F r^T                           (each central law, e.g. the
//                                                             repulsion: symmetric)
// with r = x1 - x2 and F the force on particle 1 of that law alone. The contact part is not
// symmetric when contacts carry tangential forces; it is kept whole here. Each law's part
// comes from that law's own force on the pair (never from the pair's total less the others).
#pragma once

#include <array>

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/interactions.hpp"
#include "neighbours/pair_list.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct StressParts {
  Mat3 fluid;
  Mat3 drag;
  std::array<Mat3, kPairLaws> pair;  // by law: pair[slot(law)]

  const Mat3& of(PairLaw l) const { return pair[std::size_t(slot(l))]; }
  Mat3& of(PairLaw l) { return pair[std::size_t(slot(l))]; }
  // The laws that do not act through the fluid (pair_laws.hpp): what stress control holds
  // at the inertialess balance's end-of-step forces.
  Mat3 non_hydrodynamic() const {
    Mat3 s;
    for (const PairLawInfo& law : kPairLawInfo)
      if (!law.hydrodynamic) s += of(law.law);
    return s;
  }
  Mat3 total() const {
    Mat3 s = fluid + drag;
    for (const Mat3& m : pair) s += m;
    return s;
  }
};

// The fluid and Einstein (drag) terms: the parts that follow from the imposed flow alone.
Mat3 fluid_stress(const ImposedFlow& flow, double eta_f);
Mat3 einstein_stress(const Box& box, const ImposedFlow& flow, const Particles& p, double eta_f);

// From the last evaluation of compute_forces with `buffers` and `history` and the same
// settings: the lubrication forces it kept, the contacts' springs and touching flags (their
// forces where there are dashpots), the repulsion from the geometry. Sums run serially in
// pair order: the result is independent of the thread count.
StressParts measure_stress(const Box& box, const ImposedFlow& flow, const Particles& p,
                           const PairList& list, const PairBuffers& buffers, const ContactHistory& history,
                           const InteractionSettings& settings);

}  // namespace rheodem
