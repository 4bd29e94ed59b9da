#include "init/packing.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "state/wrap.hpp"
#include "core/constants.hpp"
#include "forces/pair_geometry.hpp"
#include "neighbours/pair_list.hpp"

namespace rheodem {

namespace {

// Uniform in [0,1) from 53 random bits: the same on every platform.
double uniform(std::mt19937_64& rng) { return double(rng() >> 11) * 0x1.0p-53; }

struct OverlapForces {
  double max_overlap = 0.0;
  double energy = 0.0;
};

// Harmonic repulsion f = delta n (unit stiffness) on overlapping listed pairs.
OverlapForces overlap_forces(const Box& box, const Particles& p, const PairList& list,
                             std::vector<Vec3>& pair_force, std::vector<Vec3>& force) {
  const int n = int(p.size());
  pair_force.resize(list.size());
  double max_overlap = 0.0;
#pragma omp parallel for schedule(dynamic, 64) reduction(max : max_overlap)
  for (int i = 0; i < n; ++i)
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) {
      const PairGeometry g = listed_pair_geometry(box, p, list, i, q);
      const double delta = -g.gap;
      if (delta > 0.0 && g.dist > 0.0) {
        pair_force[q] = (delta / g.dist) * g.r;
        max_overlap = std::max(max_overlap, delta / std::min(g.a1, g.a2));
      } else {
        pair_force[q] = Vec3{};
      }
    }
  force.resize(n);
#pragma omp parallel for schedule(static)
  for (int i = 0; i < n; ++i) {
    Vec3 f;
    for (int q = list.first[i]; q < list.first[i + 1]; ++q) f += pair_force[q];
    for (int m = list.rev_first[i]; m < list.rev_first[i + 1]; ++m) f -= pair_force[list.rev_pair[m]];
    force[i] = f;
  }
  OverlapForces out;
  out.max_overlap = max_overlap;
  for (const Vec3& f : pair_force) out.energy += 0.5 * norm2(f);
  return out;
}

}  // namespace

PackingResult random_packing(const PackingSpec& spec,
                             const std::function<void(int, double)>& progress) {
  if (spec.n < 2 || spec.n % 2 != 0) throw std::invalid_argument("packing needs an even N >= 2");
  if (!(spec.phi > 0.0 && spec.phi < 1.0)) throw std::invalid_argument("packing needs 0 < phi < 1");
  PackingResult out;
  const double a_small = spec.radius;
  const double a_large = spec.radius * spec.radius_ratio;
  const int half = spec.n / 2;
  const double vs = 4.0 / 3.0 * kPi * (half * a_small * a_small * a_small +
                                      half * a_large * a_large * a_large);
  const double shape_volume = determinant(spec.shape);
  if (!(shape_volume > 0.0)) throw std::invalid_argument("packing needs a cell shape of positive volume");
  out.box = Box(std::cbrt(vs / spec.phi / shape_volume) * spec.shape);

  std::mt19937_64 rng(spec.seed);
  Particles& p = out.particles;
  for (int i = 0; i < spec.n; ++i) {
    const Vec3 s{uniform(rng), uniform(rng), uniform(rng)};
    const bool small = i < half;
    p.add(out.box.to_cartesian(s), small ? a_small : a_large, small ? 1 : 2, spec.density);
  }

  // FIRE on unit masses with unit stiffness; lengths in units of the small radius.
  const double skin = 0.2 * a_small;  // no larger than the runs' default, so thin cells pack too
  const double max_step = 0.1 * a_small;
  NeighbourList nl(0.0, skin);
  nl.build(out.box, p.position, p.radius);
  std::vector<Vec3> pair_force, force, vel(spec.n);
  const double dt_max = 0.5, f_inc = 1.1, f_dec = 0.5, alpha0 = 0.1, f_alpha = 0.99;
  const int n_min = 5;
  double dt = 0.05, alpha = alpha0;
  int positive = 0;
  OverlapForces of = overlap_forces(out.box, p, nl.pairs(), pair_force, force);
  double energy_checkpoint = of.energy;
  int it = 0;
  for (; it < spec.max_iterations; ++it) {
    if (of.max_overlap < spec.overlap_tolerance) {
      out.converged = true;
      break;
    }
    double power = 0.0, vnorm2 = 0.0, fnorm2 = 0.0, fmax2 = 0.0;
    for (int i = 0; i < spec.n; ++i) {
      power += dot(force[i], vel[i]);
      vnorm2 += norm2(vel[i]);
      fnorm2 += norm2(force[i]);
      fmax2 = std::max(fmax2, norm2(force[i]));
    }
    // A jammed packing at its energy minimum: no further relaxation is possible.
    if (fmax2 < 1e-28 * a_small * a_small) break;
    if (power > 0.0) {
      const double mix = fnorm2 > 0.0 ? alpha * std::sqrt(vnorm2 / fnorm2) : 0.0;
      for (int i = 0; i < spec.n; ++i) vel[i] = (1.0 - alpha) * vel[i] + mix * force[i];
      if (++positive > n_min) {
        dt = std::min(dt * f_inc, dt_max);
        alpha *= f_alpha;
      }
    } else {
      for (auto& v : vel) v = Vec3{};
      dt *= f_dec;
      alpha = alpha0;
      positive = 0;
    }
    for (int i = 0; i < spec.n; ++i) {
      vel[i] += dt * force[i];
      Vec3 step = dt * vel[i];
      const double len = norm(step);
      if (len > max_step) step *= max_step / len;
      p.position[i] += step;
    }
    if (nl.needs_rebuild(out.box, p.position)) {
      wrap_particles(out.box, Mat3::zero(), p);
      nl.build(out.box, p.position, p.radius);
    }
    of = overlap_forces(out.box, p, nl.pairs(), pair_force, force);
    if (it % 1000 == 999) {
      // Stop at a jammed minimum: the energy no longer falls.
      if (of.energy > (1.0 - 1e-6) * energy_checkpoint && of.energy > 0.0 &&
          of.max_overlap < 0.05)
        break;
      energy_checkpoint = of.energy;
    }
    if (progress && it % 10 == 0) progress(it, of.max_overlap);
  }
  wrap_particles(out.box, Mat3::zero(), p);
  out.iterations = it;
  out.max_overlap = of.max_overlap;
  for (auto& f : p.force) f = Vec3{};
  return out;
}

}  // namespace rheodem
