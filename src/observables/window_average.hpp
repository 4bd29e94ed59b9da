// Steady-state averages of time-series columns over a strain window.
#pragma once

#include <string>
#include <vector>

namespace rheodem {

struct ColumnAverage {
  std::string name;
  double mean = 0.0;
  double stddev = 0.0;  // sample standard deviation of the rows (not an error of the mean)
  double sem = 0.0;     // standard error of the mean, by block averaging (block_average.hpp)
  long block = 1;       // rows per block at the blocking plateau
  bool converged = false;  // the blocking found a plateau (else sem is a lower bound)
};

struct WindowAverage {
  double start = 0.0, end = 0.0;  // requested window
  double reached = 0.0;           // largest strain in the data
  bool complete = false;          // the data cover the whole window
  long rows = 0;
  std::vector<ColumnAverage> columns;
};

// `strain_column` indexes the strain in each row; rows with start <= strain <= end count.
WindowAverage window_average(const std::vector<std::vector<double>>& rows,
                             const std::vector<std::string>& names, int strain_column,
                             double start, double end);

}  // namespace rheodem
