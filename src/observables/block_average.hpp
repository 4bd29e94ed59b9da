// Standard error of the mean of a correlated series by blocking (Flyvbjerg &
// Petersen, J. Chem. Phys. 91, 461, 1989): consecutive samples are averaged in pairs,
// repeatedly; the naive standard error of the block means grows with the block
// length until blocks outlast the correlation time, then stays flat. The first level
// (keeping at least `min_blocks` blocks) whose successor does not rise by more than
// the level's own uncertainty, se / sqrt(2 (n - 1)), is the plateau. Without a
// plateau the largest estimate is returned and `plateau` is false: the series is
// shorter than a few correlation times and the error is a lower bound.
// (python/rheodem/stats.py implements the same rule for ad-hoc analysis.)
#pragma once

#include <vector>

namespace rheodem {

struct BlockEstimate {
  double mean = 0.0;
  double sem = 0.0;       // standard error of the mean
  long block_length = 1;  // samples per block at the chosen level
  bool plateau = false;
  bool enough = false;    // at least 2 * min_blocks samples
};

BlockEstimate block_average(const std::vector<double>& x, long min_blocks = 8);

}  // namespace rheodem
