// The pair laws a run can use, and what the rest of the code asks of them: which act on a
// pair, how far beyond contact they reach, and each law's stress slot. One header per law
// holds the law itself (lubrication.hpp, contact.hpp, repulsion.hpp); this one registers
// them. A law registered here gets its settings, its reach in the neighbour list, its part
// of the stress (observables/stress.hpp) and its time-series columns.
#pragma once

#include <algorithm>
#include <array>
#include <vector>

#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "forces/pair_kinematics.hpp"
#include "forces/repulsion.hpp"
#include "forces/rolling_resistance.hpp"
#include "state/pair_state.hpp"

namespace rheodem {

enum class PairLaw : int { lubrication, contact, repulsion };
inline constexpr int kPairLaws = 3;

struct PairLawInfo {
  PairLaw law;
  const char* column;  // the stem of its stress columns in the time series (lub_xy, ...)
  const char* title;   // in plots and messages
  bool hydrodynamic;   // depends on the velocities through the fluid (else: on positions and history)
  bool optional;       // not in the paper's model: its columns only where a run uses it
};

inline constexpr std::array<PairLawInfo, kPairLaws> kPairLawInfo = {{
    {PairLaw::lubrication, "lub", "lubrication", true, false},
    {PairLaw::contact, "contact", "contact", false, false},
    {PairLaw::repulsion, "rep", "repulsion", false, true},
}};

inline constexpr int slot(PairLaw l) { return int(l); }

struct InteractionSettings {
  bool lubrication = true;
  bool contacts = true;
  bool repulsion = false;
  double eta_f = 0.0;
  LubricationParams lub;
  ContactParams contact;
  RepulsionParams rep;
  // Evaluate the pair laws four pairs at a time in AVX lanes where the CPU has AVX2 and
  // FMA (checked at run time). The results agree with the scalar laws' to rounding (fused
  // multiply-adds); tests switch it off to compare the two.
  bool simd_lanes = true;

  bool acts(PairLaw l) const {
    switch (l) {
      case PairLaw::lubrication: return lubrication;
      case PairLaw::contact: return contacts;
      case PairLaw::repulsion: return repulsion;
    }
    return false;
  }
};

// A central law: a force F(h) n on particle 1 (n from 2 to 1) that depends on the gap h
// alone, with no torques and no history. Registered below, such a law is evaluated by the
// pair loop's central stage (interactions.cpp), has its part of the stress in its slot
// (observables/stress.cpp), its stiffness in the inertialess step's Newton matrix
// (overdamped/resistance_matrix.cpp) and in the explicit time step's bound (config/
// derived.cpp), and its reach in the neighbour list: a new one is its own header, an
// entry here, a PairLaw slot and its settings.
struct CentralLaw {
  PairLaw law;                                                  // its stress slot
  bool (*on)(const InteractionSettings&);
  double (*range)(const InteractionSettings&);                  // the largest gap it acts at
  double (*magnitude)(double gap, const InteractionSettings&);  // F1 = magnitude n
  double (*stiffness)(double gap, const InteractionSettings&);  // -d magnitude / d gap
  double (*max_stiffness)(const InteractionSettings&);          // the largest, for explicit steps
};

inline constexpr CentralLaw kCentralLaws[] = {
    {PairLaw::repulsion, [](const InteractionSettings& s) { return s.repulsion; },
     [](const InteractionSettings& s) { return s.rep.h_cut; },
     [](double gap, const InteractionSettings& s) { return repulsion_magnitude(gap, s.rep); },
     [](double gap, const InteractionSettings& s) { return repulsion_stiffness(gap, s.rep); },
     [](const InteractionSettings& s) { return repulsion_max_stiffness(s.rep); }},
};

// The central laws in use.
inline std::vector<const CentralLaw*> central_laws_in_use(const InteractionSettings& s) {
  std::vector<const CentralLaw*> out;
  for (const CentralLaw& law : kCentralLaws)
    if (law.on(s)) out.push_back(&law);
  return out;
}

// A law on touching pairs with a state of its own per pair (state/pair_state.hpp), its
// parameters among the contact's (ContactParams): a force and torques, evaluated after the
// contact springs, from the pair's velocities and its state, which the evaluation advances
// over the step. Registered below, such a law is evaluated by the pair loop (interactions.cpp,
// with its part of the stress in the contact's slot), its state is kept where it is on,
// carried through rebuilds and checkpoints and forgotten when the contact opens
// (ContactHistory), and its resistance over an implicit step enters the inertialess step's
// matrix (overdamped/contact_resistance.hpp): a new one is its own header, an entry here
// and a PairStateSlot.
struct HistoryLaw {
  PairStateSlot state;
  bool (*on)(const ContactParams&);
  // F and torques of a touching pair (normal n from 2 to 1, overlap delta; k.r unused),
  // with its state advanced over dt.
  PairForce (*evaluate)(Vec3& state, const PairKinematics& k, const Vec3& n, double delta, double dt,
                        const ContactParams&);
  // Its force on particle 1 from the state it left (for the stress, observables/stress.cpp).
  Vec3 (*force)(const Vec3& state, const Vec3& n, double delta, double a1, double a2, const ContactParams&);
  // Its resistance scalars (force per velocity, as lubrication's) over an implicit step h.
  LubricationScalars (*resistance)(double a1, double a2, double delta, const Vec3& state, double h,
                                   const ContactParams&);
};

inline constexpr HistoryLaw kHistoryLaws[] = {
    {PairStateSlot::rolling_spring, [](const ContactParams& p) { return p.rolls(); }, rolling_resistance_step,
     [](const Vec3&, const Vec3&, double, double, double, const ContactParams&) { return Vec3{}; },  // a couple
     rolling_resistance_scalars},
};

// The laws with a history of their own in use (none without contacts).
inline std::vector<const HistoryLaw*> history_laws_in_use(bool contacts, const ContactParams& p) {
  std::vector<const HistoryLaw*> out;
  if (contacts)
    for (const HistoryLaw& law : kHistoryLaws)
      if (law.on(p)) out.push_back(&law);
  return out;
}

// How far beyond contact (a1 + a2) the laws in use reach: the pair loop evaluates the pairs
// within it, and the neighbour list must list them.
inline double reach_beyond_contact(const InteractionSettings& s) {
  double reach = 0.0;
  if (s.lubrication) reach = std::max(reach, s.lub.h_cut);
  for (const CentralLaw& law : kCentralLaws)
    if (law.on(s)) reach = std::max(reach, law.range(s));
  return reach;
}

// The stiffest central law's largest stiffness (0: none in use).
inline double central_max_stiffness(const InteractionSettings& s) {
  double k = 0.0;
  for (const CentralLaw& law : kCentralLaws)
    if (law.on(s)) k = std::max(k, law.max_stiffness(s));
  return k;
}

// The laws that do not act through the fluid (no drag, lubrication or contact dashpots):
// the forces of the inertialess balance's right-hand side, evaluated at the step's end,
// and what advances the contact springs (dashpots enter its matrix).
inline InteractionSettings non_hydrodynamic(const InteractionSettings& s) {
  InteractionSettings c = s;
  c.lubrication = false;
  c.eta_f = 0.0;
  c.lub.eta_f = 0.0;
  c.contact.gamma_n = c.contact.gamma_t = 0.0;
  return c;
}

}  // namespace rheodem
