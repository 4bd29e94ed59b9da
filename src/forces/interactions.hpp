// The pair loop: evaluates the pair laws (pair_laws.hpp) on every listed pair once
// (Newton's third law: particle j gets -F). It runs over batches of consecutive
// particles, in stages across each batch's pairs (separations, then distances of the
// pairs within reach, the lubrication law, the contact law, the central laws), so that
// consecutive pairs' long chains of dependent operations overlap; where the CPU has AVX2
// and FMA the stages take four pairs at a time in SIMD lanes. The geometry (distances,
// gaps: which pairs touch) is bit for bit the scalar stages', so every part of the code
// that decides contacts from the positions decides alike; the laws' lanes fuse
// multiply-adds, so their results agree with the scalar laws' to rounding
// (InteractionSettings::simd_lanes; the same on every such CPU, and for any thread
// count). Each first particle
// of a pair then adds its pairs' forces and torques to its Stokes drag; what the second
// particle receives goes to per-pair buffers, which a second pass sums per particle.
// Both sums run in a fixed order (drag, own pairs, then pairs where the particle is
// second), so forces do not depend on the thread count or the batching at all.
#pragma once

#include <cstdint>
#include <vector>

#include "box/box.hpp"
#include "flow/imposed_flow.hpp"
#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "forces/pair_laws.hpp"
#include "neighbours/pair_list.hpp"
#include "state/contact_history.hpp"
#include "state/particles.hpp"

namespace rheodem {


// What the last evaluation left for one listed pair: the force on the first particle
// (lubrication + contact, added in this order; the stress by origin takes the contact
// part from the spring, observables/stress.hpp), and the torque on the second (the first
// particle's own sums are made in the pair loop itself). Kept together and small, so the
// pass that sums the second particles' shares reads one pair's share at once (48 bytes;
// a share that also held the force by origin, 72 bytes, made that pass and the loop that
// clears the shares slower out of cache: bench/LOG.md, "Sixth round").
struct PairShare {
  Vec3 force;
  Vec3 torque2;
};

// The pair loop's results per listed pair, and its workspace: the lubrication
// coefficients of each pair of distinct radii and each particle's radius class (index
// into `radii`).
struct PairBuffers {
  std::vector<PairShare> pair;
  // The lubrication force on the first particle of each pair the last evaluation
  // lubricated (entries of other pairs are left from earlier evaluations): the stress
  // takes the lubrication part from it, each law's part from that law. Kept only where
  // `keep_lubrication_forces` (a store per lubricated pair in the explicit step's hottest
  // loop: a run keeps them at the steps it measures; bench/LOG.md, tenth round); `lubrication_kept` says whether the last evaluation did.
  std::vector<Vec3> lubrication_force;
  bool keep_lubrication_forces = true;
  bool lubrication_kept = false;

  std::vector<double> radii;       // distinct radii seen so far
  LubricationTable table;          // coefficients by pair of radius classes
  std::vector<std::uint8_t> radius_class;  // per particle, refreshed at each evaluation
  // Each thread's share of the pair loop's estimated work, adapted to the times measured
  // (a thread whose partners lie on the other threads' cores waits on them); the forces do
  // not depend on the split.
  std::vector<double> thread_weight;
  std::vector<double> thread_seconds;

  void resize(int pairs);
};


// Systems with more distinct radii than this compute coefficients pair by pair.
inline constexpr int kMaxRadiusClasses = 16;

struct ForceReport {
  double max_overlap = 0.0;  // largest overlap / smaller radius of its pair
  bool finite = true;        // every force and torque is a finite number
  int first_bad = -1;        // a particle with a non-finite force, if any
};

// Updates p.force and p.torque (and, for contacts, the springs and forces in `history`,
// the springs advanced over `dt`).
ForceReport compute_forces(const Box& box, const ImposedFlow& flow, const PairList& list,
                           const InteractionSettings& s, double dt, Particles& p,
                           ContactHistory& history, PairBuffers& buffers);

// The overlapping pair with the largest overlap ratio (for error messages); -1 if none.
int largest_overlap_pair(const Box& box, const Particles& p, const PairList& list);

}  // namespace rheodem
