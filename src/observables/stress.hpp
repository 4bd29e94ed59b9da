// Bulk stress by origin, Cauchy convention (positive viscosity, P > 0 in
// compression; MODEL.md corrects the paper's mixed signs):
//   sigma = 2 eta_f E_inf                                   (fluid)
//         + (1/V) sum_i (20 pi/3) eta_f a_i^3 E_inf          (drag: Einstein stresslets)
//         + (1/V) sum_pairs -(1/2)(F_h r^T + r F_h^T)        (lubrication)
//         + (1/V) sum_contacts -F_c r^T                      (contact)
// with r = x1 - x2 and F the force on particle 1. The contact part is not symmetric
// when contacts carry tangential forces; it is kept whole here.
#pragma once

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
  Mat3 lubrication;
  Mat3 contact;
  Mat3 total() const { return fluid + drag + lubrication + contact; }
};

// The fluid and Einstein (drag) terms: the parts that follow from the imposed flow alone.
Mat3 fluid_stress(const ImposedFlow& flow, double eta_f);
Mat3 einstein_stress(const Box& box, const ImposedFlow& flow, const Particles& p, double eta_f);

// From the last evaluation of compute_forces with `buffers` and `history` (its pair forces,
// touching flags and springs; its contact forces where there are dashpots) and the same
// contact parameters. Sums run serially in pair order: the result is independent of the
// thread count.
StressParts measure_stress(const Box& box, const ImposedFlow& flow, const Particles& p,
                           const PairList& list, const PairBuffers& buffers, const ContactHistory& history,
                           const ContactParams& contact, double eta_f);

}  // namespace rheodem
