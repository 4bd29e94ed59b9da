#include "observables/window_average.hpp"

#include "observables/block_average.hpp"

#include <algorithm>
#include <cmath>

namespace rheodem {

WindowAverage window_average(const std::vector<std::vector<double>>& rows,
                             const std::vector<std::string>& names, int strain_column,
                             double start, double end) {
  WindowAverage w;
  w.start = start;
  w.end = end;
  const std::size_t m = names.size();
  std::vector<double> sum(m, 0.0), sum2(m, 0.0);
  // Strains on the output grid carry rounding: include rows within a hair of the ends.
  const double tol = 1e-9 * (end - start);
  auto inside = [&](double s) { return s >= start - tol && s <= end + tol; };
  for (const auto& r : rows) {
    const double s = r[strain_column];
    w.reached = std::max(w.reached, s);
    if (!inside(s)) continue;
    ++w.rows;
    for (std::size_t k = 0; k < m; ++k) sum[k] += r[k];
  }
  // Tolerate rounding of the last strain value against the window end.
  w.complete = w.reached >= end - tol;
  w.columns.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    w.columns[k].name = names[k];
    w.columns[k].mean = w.rows ? sum[k] / double(w.rows) : 0.0;
  }
  for (const auto& r : rows) {
    const double s = r[strain_column];
    if (!inside(s)) continue;
    for (std::size_t k = 0; k < m; ++k) {
      const double d = r[k] - w.columns[k].mean;
      sum2[k] += d * d;
    }
  }
  for (std::size_t k = 0; k < m; ++k)
    w.columns[k].stddev = w.rows > 1 ? std::sqrt(sum2[k] / double(w.rows - 1)) : 0.0;
  std::vector<double> series;
  for (std::size_t k = 0; k < m; ++k) {
    series.clear();
    for (const auto& r : rows)
      if (inside(r[strain_column])) series.push_back(r[k]);
    const BlockEstimate b = block_average(series);
    w.columns[k].sem = b.sem;
    w.columns[k].block = b.block_length;
    w.columns[k].converged = b.plateau && b.enough;
  }
  return w;
}

}  // namespace rheodem
