// Contact springs taken implicitly (backward Euler) in the inertialess integrator.
// Over a step dt at velocities V, a touching pair's overlap grows by dt n.(U2 - U1) and
// its tangential spring by dt P s, s = U1 - U2 - (a1 W1 + a2 W2) x n the slip velocity
// (contact.hpp). To first order in dt the contact force and torques at the step's end are
// therefore those at its start plus the linear pair law (lubrication.hpp,
// pair_resistance_force) with the resistance scalars
//   XA = c_n, YA = c_t, |YB11| = a1 c_t, |YB21| = a2 c_t,
//   YC11 = a1^2 c_t, YC22 = a2^2 c_t, YC12 = a1 a2 c_t,
// c_n = dt k_n and c_t = dt k_t: a dashpot of those coefficients. Entered into the
// resistance matrix, they make the force balance hold with the contact forces at the end
// of the step, which keeps stiff springs stable at any step. (The terms from the rotation
// of n over the step are left explicit: relative to the contact force they are of size
// dt^2 |slip|^2 / (2 r overlap), not small for stiff springs; bench/implicit_step_error.cpp
// measures them.) Nor is Coulomb's limit: a sticking contact whose spring the solved
// velocities carry past it over the step is held by the linear law, and capped only by
// the contact law after the step. A sliding contact
// (its spring at the Coulomb limit) keeps only the normal part: its tangential force
// does not grow with the slip. Contact dashpots (contact.hpp) have exactly this form with
// c_n = gamma_n and c_t = gamma_t, and enter the matrix with the springs.
#pragma once

#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "forces/pair_laws.hpp"
#include "state/contact_history.hpp"

namespace rheodem {

inline LubricationScalars contact_resistance_scalars(double a1, double a2, double c_n, double c_t) {
  return {c_n, c_t, a1 * c_t, a2 * c_t, a1 * a1 * c_t, a2 * a2 * c_t, a1 * a2 * c_t};
}

// The implicit springs' scalars of a touching pair over a step dt.
inline LubricationScalars implicit_contact_scalars(double a1, double a2, double delta, const Vec3& spring,
                                                   double dt, const ContactParams& p) {
  const double c_t = contact_at_coulomb_limit(spring, delta, p) ? 0.0 : dt * p.k_t;
  return contact_resistance_scalars(a1, a2, dt * p.k_n, c_t);
}

// Everything a touching pair enters into the resistance matrix over a step dt: its springs
// taken implicitly (dt = 0: none) and its dashpots (contact.hpp), which have the same form
// with c_n = gamma_n, c_t = gamma_t (tangential parts dropped while it slides).
inline LubricationScalars contact_matrix_scalars(double a1, double a2, double delta, const Vec3& spring,
                                                 double dt, const ContactParams& p) {
  const bool sliding = contact_at_coulomb_limit(spring, delta, p);
  return contact_resistance_scalars(a1, a2, dt * p.k_n + p.gamma_n, sliding ? 0.0 : dt * p.k_t + p.gamma_t);
}

// The resistance over a step dt of the laws with a history of their own in use (pair_laws.hpp,
// HistoryLaw: the rolling spring) on touching pair q of overlap delta, from their states in
// `h` (zero where it keeps none; null: every state zero).
inline LubricationScalars history_laws_scalars(double a1, double a2, double delta, const ContactHistory* h, int q,
                                               double dt, const ContactParams& p) {
  LubricationScalars s;
  for (const HistoryLaw& law : kHistoryLaws)
    if (law.on(p)) s = s + law.resistance(a1, a2, delta, h ? h->at(law.state, q) : Vec3{}, dt, p);
  return s;
}

// The implicit springs' scalars with those of the laws with a history of their own over dt.
inline LubricationScalars implicit_contact_and_history_scalars(double a1, double a2, double delta,
                                                               const ContactHistory& h, int q, double dt,
                                                               const ContactParams& p) {
  return implicit_contact_scalars(a1, a2, delta, h.spring[std::size_t(q)], dt, p) +
         history_laws_scalars(a1, a2, delta, &h, q, dt, p);
}

}  // namespace rheodem
