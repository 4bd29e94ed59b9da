// Times the inertialess integrator's linear algebra on a relaxed packing: assembly of the
// resistance matrix (drag + lubrication, src/overdamped/resistance_matrix.hpp) and its
// solve by CHOLMOD (first call with the symbolic analysis, then with it reused) and by
// preconditioned CG (first call, then warm-started from the previous solution).
// Usage: rheodem_resistance_solvers [N] [phi] [tolerance]   (threads: OMP_NUM_THREADS)
#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "init/packing.hpp"
#include "neighbours/pair_list.hpp"
#include "overdamped/resistance_matrix.hpp"
#include "overdamped/sparse_solver.hpp"

using namespace rheodem;
using Clock = std::chrono::steady_clock;

namespace {
double seconds_since(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }
}  // namespace

int main(int argc, char** argv) {
  PackingSpec spec;
  spec.n = argc > 1 ? std::atoi(argv[1]) : 3000;
  spec.phi = argc > 2 ? std::atof(argv[2]) : 0.55;
  const double tolerance = argc > 3 ? std::atof(argv[3]) : 1e-8;
  spec.seed = 1;
  const PackingResult init = random_packing(spec);
  const LubricationParams lub{0.1, 0.025, 0.0005};  // the paper's eta_f, h_cut, h_min (a = 0.5)
  NeighbourList nl(lub.h_cut, 0.025);
  nl.build(init.box, init.particles.position, init.particles.radius);
  const ImposedFlow flow = ImposedFlow::simple_shear(0.02);
  const int repeats = 5;
  Clock::time_point t = Clock::now();
  ResistanceSystem sys;
  for (int k = 0; k < repeats; ++k) sys = assemble_resistance(init.box, flow, init.particles, nl.pairs(), true, lub);
  std::printf("N = %d, phi = %.3f: %d unknowns, %d pair blocks (%ld non-zeros in the lower triangle); assembly %.2f ms\n",
              spec.n, spec.phi, int(sys.rhs_E.size()), sys.R.blocks(), long(lower_triangle(sys.R).nonZeros()),
              1e3 * seconds_since(t) / repeats);
  for (SolverKind kind : {SolverKind::cholmod, SolverKind::pcg}) {
    ResistanceSolver solver(kind, tolerance);
    Eigen::VectorXd x = Eigen::VectorXd::Zero(sys.rhs_E.size());
    t = Clock::now();
    const SolveReport first = solver.solve(sys.R, sys.rhs_E, x);
    const double t_first = seconds_since(t);
    // A slightly different right-hand side each time, as the next step's would be.
    t = Clock::now();
    SolveReport again;
    int iterations = 0;
    for (int k = 0; k < repeats; ++k) {
      again = solver.solve(sys.R, (1.0 + 0.01 * (k + 1)) * sys.rhs_E, x);
      iterations += again.iterations;
    }
    std::printf("  %-7s first %.1f ms (%d iterations), repeated %.1f ms (%d iterations), residual %.1e%s\n",
                kind == SolverKind::cholmod ? "cholmod" : "pcg", 1e3 * t_first, first.iterations,
                1e3 * seconds_since(t) / repeats, iterations / repeats, again.residual, again.ok ? "" : " FAILED");
  }
  return 0;
}
