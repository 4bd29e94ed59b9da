// OpenMP parallel regions that cost nothing on one thread.
//
// libgomp makes a futex system call at the end of every parallel region and at every
// barrier, even in a team of one thread and even with an if(false) clause, a dozen a step
// in velocity-Verlet: a sizeable share of a one-thread step of a small system
// (bench/LOG.md, "Eighth round"). With one thread in_parallel calls the body directly,
// outside any region: the constructs inside it (omp for, with or without reductions,
// omp barrier, omp critical) are then orphaned and run as a team of one, without libgomp's
// team code. The body must be written for a team (worksharing constructs, not a serial
// loop) so that it is right both ways.
#pragma once

#include <omp.h>

namespace rheodem {

// Fewer iterations than this are not worth a team (the lanes' last one to three particles).
inline constexpr int kSerialBelow = 64;

// Runs body on every thread of a parallel region; directly on the calling thread (as a
// team of one) with one thread, or when the body's loops have fewer than kSerialBelow
// iterations.
template <class Body>
void in_parallel(Body&& body, int iterations = kSerialBelow) {
  if (omp_get_max_threads() == 1 || iterations < kSerialBelow) {
    body();
    return;
  }
#pragma omp parallel
  body();
}

// for (i = begin; i < end; ++i) f(i), split statically over the threads.
template <class F>
void parallel_for(int begin, int end, F&& f) {
  in_parallel(
      [&] {
#pragma omp for schedule(static)
        for (int i = begin; i < end; ++i) f(i);
      },
      end - begin);
}

}  // namespace rheodem
