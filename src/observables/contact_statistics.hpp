// Contact statistics and fabric over touching pairs (abs(r) < a1 + a2):
//   Z = 2 N_c / N, sliding fraction (contacts held at the Coulomb limit; with mu = 0
//   every touching contact slides freely and counts), largest overlap (fraction of the
//   smaller radius), and A_ij = <n_i n_j> - delta_ij / 3.
#pragma once

#include "box/box.hpp"
#include "neighbours/pair_list.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {

struct ContactStatistics {
  long contacts = 0;
  double mean_contacts = 0.0;     // Z
  double sliding_fraction = 0.0;  // 0 when there are no contacts
  double max_overlap = 0.0;
  Mat3 fabric;                    // zero when there are no contacts
};

ContactStatistics measure_contacts(const Box& box, const Particles& p, const PairList& list,
                                   const ContactHistory& history);

}  // namespace rheodem
