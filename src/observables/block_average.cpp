#include "observables/block_average.hpp"

#include <cmath>

namespace rheodem {

namespace {
struct Level {
  long length, blocks;
  double se, err;
};
}  // namespace

BlockEstimate block_average(const std::vector<double>& x, long min_blocks) {
  BlockEstimate b;
  const long n0 = long(x.size());
  if (n0 == 0) return b;
  double sum = 0.0;
  for (double v : x) sum += v;
  b.mean = sum / double(n0);
  b.enough = n0 >= 2 * min_blocks;
  std::vector<Level> levels;
  std::vector<double> y = x;
  long length = 1;
  while (y.size() >= 2) {
    const long n = long(y.size());
    double m = 0.0;
    for (double v : y) m += v;
    m /= double(n);
    double ss = 0.0;
    for (double v : y) ss += (v - m) * (v - m);
    const double se = std::sqrt(ss / double(n - 1) / double(n));
    if (n >= min_blocks) levels.push_back({length, n, se, se / std::sqrt(2.0 * double(n - 1))});
    std::vector<double> z(std::size_t(n / 2));
    for (std::size_t k = 0; k < z.size(); ++k) z[k] = 0.5 * (y[2 * k] + y[2 * k + 1]);
    y.swap(z);
    length *= 2;
  }
  if (levels.empty()) return b;
  for (std::size_t k = 0; k + 1 < levels.size(); ++k)
    if (levels[k + 1].se - levels[k].se < levels[k].err) {
      b.sem = levels[k].se;
      b.block_length = levels[k].length;
      b.plateau = true;
      return b;
    }
  const Level* best = &levels[0];
  for (const Level& l : levels)
    if (l.se > best->se) best = &l;
  b.sem = best->se;
  b.block_length = best->length;
  return b;
}

}  // namespace rheodem
