// Google Benchmark micro-benchmarks of the hot kernels: the lubrication and contact
// pair laws, a neighbour-list build, and one full time step of a dense frictional
// suspension. Run: build/bench/rheodem_micro [--benchmark_filter=...]
#include <benchmark/benchmark.h>

#include <random>

#include "forces/contact.hpp"
#include "forces/lubrication.hpp"
#include "init/packing.hpp"
#include "neighbours/pair_list.hpp"
#include "neighbours/spatial_order.hpp"
#include "sim/simulation.hpp"

using namespace rheodem;

namespace {
std::vector<PairKinematics> random_pairs(int n, double max_gap) {
  std::mt19937_64 rng(1);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-0.001, max_gap);
  std::vector<PairKinematics> out(n);
  for (auto& k : out) {
    Vec3 d{g(rng), g(rng), g(rng)};
    d = d / norm(d);
    k.a1 = 0.5;
    k.a2 = (rng() & 1) ? 0.7 : 0.5;
    k.r = (k.a1 + k.a2 + u(rng)) * d;
    k.U1 = {g(rng), g(rng), g(rng)};
    k.U2 = {g(rng), g(rng), g(rng)};
    k.W1 = {g(rng), g(rng), g(rng)};
    k.W2 = {g(rng), g(rng), g(rng)};
  }
  return out;
}

void BM_LubricationPair(benchmark::State& state) {
  const auto pairs = random_pairs(4096, 0.025);
  const LubricationParams p{0.1, 0.025, 0.0005};
  for (auto _ : state)
    for (const auto& k : pairs) benchmark::DoNotOptimize(lubrication_force(k, p));
  state.SetItemsProcessed(state.iterations() * long(pairs.size()));
}
BENCHMARK(BM_LubricationPair);

void BM_ContactPair(benchmark::State& state) {
  auto pairs = random_pairs(4096, 0.0);
  for (auto& k : pairs) k.r = (k.a1 + k.a2 - 1e-4) * (k.r / norm(k.r));
  const ContactParams p{50000.0, 50000.0 * 2 / 7.0, 1.0};
  const Vec3 spring{1e-6, 0, 0};
  for (auto _ : state)
    for (const auto& k : pairs) benchmark::DoNotOptimize(contact_force(k, spring, 1e-4, p));
  state.SetItemsProcessed(state.iterations() * long(pairs.size()));
}
BENCHMARK(BM_ContactPair);

PackingResult dense(int n) {
  PackingSpec s;
  s.n = n;
  s.phi = 0.58;
  s.seed = 2;
  return random_packing(s);
}

// Particles in the spatial order the simulation keeps them in (it sorts before each build).
void BM_NeighbourBuild(benchmark::State& state) {
  PackingResult r = dense(int(state.range(0)));
  NeighbourList nl(0.025, 0.1);
  r.particles.permute(spatial_order(r.box, r.particles.position, nl.cell_size(r.particles.radius)));
  for (auto _ : state) nl.build(r.box, r.particles.position, r.particles.radius);
  state.SetItemsProcessed(state.iterations() * state.range(0));
}
BENCHMARK(BM_NeighbourBuild)->Arg(1000)->Arg(12000)->Arg(50000);

void BM_FullStep(benchmark::State& state) {
  const PackingResult r = dense(int(state.range(0)));
  SimulationSettings s;
  s.flow = FlowKind::shear;
  s.gradient = preset_gradient(FlowKind::shear);
  s.rate = 0.02;
  s.dt = 1.44e-4;
  s.skin = 0.1;
  s.max_overlap = 0.5;
  s.interactions.eta_f = 0.1;
  s.interactions.lub = {0.1, 0.025, 0.0005};
  s.interactions.contact = {50000.0, 50000.0 * 2 / 7.0, 1.0};
  Simulation sim(s, r.particles, r.box);
  for (int k = 0; k < 200; ++k) sim.step();  // let contacts form
  for (auto _ : state) sim.step();
  state.SetItemsProcessed(state.iterations() * state.range(0));  // particle-steps
}
BENCHMARK(BM_FullStep)->Arg(1000)->Arg(12000)->Unit(benchmark::kMillisecond);
}  // namespace

BENCHMARK_MAIN();
