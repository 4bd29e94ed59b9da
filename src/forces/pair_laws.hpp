// The pair laws a run can use, and what the rest of the code asks of them: which act on a
// pair, how far beyond contact they reach, and each law's stress slot. One header per law
// holds the law itself (lubrication.hpp, contact.hpp, repulsion.hpp); this one registers
// them. A law registered here gets its settings, its reach in the neighbour list, its part
// of the stress (observables/stress.hpp) and its time-series columns.
#pragma once

#include <algorithm>
#include <array>

#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "forces/repulsion.hpp"

namespace rheodem {

enum class PairLaw : int { lubrication, contact, repulsion };
inline constexpr int kPairLaws = 3;

struct PairLawInfo {
  PairLaw law;
  const char* column;  // the stem of its stress columns in the time series (lub_xy, ...)
  const char* title;   // in plots and messages
  bool hydrodynamic;   // depends on the velocities through the fluid (else: on positions and history)
};

inline constexpr std::array<PairLawInfo, kPairLaws> kPairLawInfo = {{
    {PairLaw::lubrication, "lub", "lubrication", true},
    {PairLaw::contact, "contact", "contact", false},
    {PairLaw::repulsion, "rep", "repulsion", false},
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

// How far beyond contact (a1 + a2) the laws in use reach: the pair loop evaluates the pairs
// within it, and the neighbour list must list them.
inline double reach_beyond_contact(const InteractionSettings& s) {
  double reach = 0.0;
  if (s.lubrication) reach = std::max(reach, s.lub.h_cut);
  if (s.repulsion) reach = std::max(reach, s.rep.h_cut);
  return reach;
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
