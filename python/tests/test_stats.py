import math
import os
import sys
import unittest

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), ".."))
from rheodem.stats import block_average, ensemble  # noqa: E402


class BlockAverage(unittest.TestCase):
    def test_ar1_series_standard_error_matches_its_closed_form(self):
        # x_t = r x_{t-1} + e_t with var(e) = 1: var(x) = 1/(1 - r^2) and, for n >> the
        # correlation time, var(mean) = var(x) (1 + r)/(1 - r) / n.
        r, n = 0.9, 2 ** 17
        exact = math.sqrt(1.0 / (1 - r * r) * (1 + r) / (1 - r) / n)
        rng = np.random.default_rng(3)
        estimates = []
        for _ in range(8):
            e = rng.standard_normal(n)
            x = np.empty(n)
            x[0] = e[0] / math.sqrt(1 - r * r)
            for t in range(1, n):
                x[t] = r * x[t - 1] + e[t]
            mean, se, length = block_average(x)
            estimates.append(se)
            self.assertGreater(length, 16)  # well past the correlation time ~ 19 samples
        # Each estimate is itself uncertain by ~ 1/sqrt(2 * blocks) ~ 5-10 %; the mean of 8
        # is within 8 % of the exact value, and the naive error is 4x too small.
        self.assertAlmostEqual(np.mean(estimates) / exact, 1.0, delta=0.08)
        self.assertLess(x.std(ddof=1) / math.sqrt(n), 0.3 * exact)

    def test_uncorrelated_series_keeps_the_naive_error(self):
        rng = np.random.default_rng(5)
        x = rng.standard_normal(4096) * 2.0 + 7.0
        mean, se, _ = block_average(x)
        self.assertAlmostEqual(se / (2.0 / 64.0), 1.0, delta=0.15)
        self.assertAlmostEqual(mean, 7.0, delta=4 * se)

    def test_too_short_a_series_is_refused(self):
        with self.assertRaises(ValueError):
            block_average(np.ones(10))


class Ensemble(unittest.TestCase):
    def test_mean_spread_and_standard_error(self):
        e = ensemble([1.0, 2.0, 3.0, 6.0])
        self.assertEqual(e["n"], 4)
        self.assertEqual(e["mean"], 3.0)
        self.assertEqual((e["min"], e["max"]), (1.0, 6.0))
        self.assertAlmostEqual(e["sem"], math.sqrt(14.0 / 3.0) / 2.0, places=14)


if __name__ == "__main__":
    unittest.main()
