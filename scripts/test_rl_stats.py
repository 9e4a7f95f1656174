#!/usr/bin/python3
"""Unit tests of rl_stats.py: known values of the IQM, the bootstrap intervals, the probability of improvement and
the learning-curve bands.

Usage: /usr/bin/python3 scripts/test_rl_stats.py (or python3 -m unittest test_rl_stats in scripts/). Exits with
status 77 (a skipped test for ctest) when numpy is not available.
"""

import math
import os
import sys
import unittest

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))

try:
    import numpy as np
except ImportError:  # pragma: no cover - the machine lacks numpy
    if __name__ == "__main__":
        print("test_rl_stats: numpy is not available; skipped", file=sys.stderr)
        sys.exit(77)
    raise

import rl_stats

try:
    import scipy.stats
except ImportError:  # the cross-checks against scipy are skipped
    scipy = None


class InterquartileMean(unittest.TestCase):
    def test_divisible_by_four(self):
        # The middle two of four: (2 + 3) / 2, whatever the order and the outer values.
        self.assertAlmostEqual(float(rl_stats.iqm([1, 2, 3, 4])), 2.5)
        self.assertAlmostEqual(float(rl_stats.iqm([4, 1000, 2, -50])), 3.0)
        # Eight values: the middle four.
        self.assertAlmostEqual(float(rl_stats.iqm([8, 7, 6, 5, 4, 3, 2, 1])), (3 + 4 + 5 + 6) / 4)

    def test_fractional_weights(self):
        # n = 5: 1.25 runs cut each side; 1 and 100 out, 2 and 8 weighted 3/4, 4 whole: (1.5 + 4 + 6) / 2.5.
        self.assertAlmostEqual(float(rl_stats.iqm([100, 2, 8, 1, 4])), 4.6)
        # n = 3: 3/4 run cut each side: (x1 / 4 + x2 + x3 / 4) / 1.5 = (x1 + 4 x2 + x3) / 6.
        self.assertAlmostEqual(float(rl_stats.iqm([0, 3, 9])), (0 + 12 + 9) / 6)
        # n = 1 and n = 2: the value and the mean.
        self.assertAlmostEqual(float(rl_stats.iqm([7.5])), 7.5)
        self.assertAlmostEqual(float(rl_stats.iqm([1, 4])), 2.5)

    def test_weights(self):
        for n in range(1, 30):
            weights = rl_stats.iqm_weights(n)
            self.assertAlmostEqual(float(weights.sum()), 1.0, msg=n)
            self.assertTrue(np.allclose(weights, weights[::-1]), n)  # symmetric
        self.assertTrue(np.allclose(rl_stats.iqm_weights(6), np.array([0, 0.5, 1, 1, 0.5, 0]) / 3))

    @unittest.skipIf(scipy is None, "scipy is not available")
    def test_matches_trim_mean_when_divisible_by_four(self):
        rng = np.random.default_rng(3)
        for n in (4, 8, 12, 40):
            x = rng.normal(size=n)
            self.assertAlmostEqual(float(rl_stats.iqm(x)), float(scipy.stats.trim_mean(x, 0.25)), msg=n)
        # Otherwise trim_mean cuts whole values only: for n = 3 it is the plain mean.
        self.assertAlmostEqual(float(scipy.stats.trim_mean([0, 3, 9], 0.25)), 4.0)
        self.assertNotAlmostEqual(float(rl_stats.iqm([0, 3, 9])), 4.0)

    def test_axis(self):
        x = np.array([[1, 2, 3, 4], [10, 40, 30, 20]], dtype=float)
        self.assertTrue(np.allclose(rl_stats.iqm(x), [2.5, 25.0]))
        self.assertTrue(np.allclose(rl_stats.iqm(x.T, axis=0), [2.5, 25.0]))

    def test_no_values(self):
        with self.assertRaises(ValueError):
            rl_stats.iqm([])


class StratifiedBootstrap(unittest.TestCase):
    def test_covers_the_true_mean(self):
        rng = np.random.default_rng(20210810)
        sample = rng.normal(10.0, 2.0, size=30)
        interval = rl_stats.mean_ci(sample)
        self.assertLess(interval.low, 10.0)
        self.assertGreater(interval.high, 10.0)
        self.assertLessEqual(interval.low, interval.estimate)
        self.assertLessEqual(interval.estimate, interval.high)
        self.assertAlmostEqual(interval.estimate, float(np.mean(sample)))
        interval = rl_stats.iqm_ci(sample)  # symmetric distribution: the IQM estimates the same centre
        self.assertLess(interval.low, 10.0)
        self.assertGreater(interval.high, 10.0)

    def test_coverage(self):
        # 200 simulated experiments of 20 runs: the 95 % interval of the mean covers the true mean in about 95 % of
        # them (the percentile bootstrap is a little short of nominal with few runs).
        rng = np.random.default_rng(7)
        covered = 0
        for trial in range(200):
            sample = rng.normal(5.0, 1.0, size=20)
            interval = rl_stats.mean_ci(sample, resamples=500, seed=trial)
            covered += interval.low <= 5.0 <= interval.high
        self.assertGreaterEqual(covered, 170)
        self.assertLessEqual(covered, 199)

    def test_reproducible(self):
        sample = [3.0, 1.0, 4.0, 1.0, 5.0, 9.0, 2.0, 6.0]
        self.assertEqual(rl_stats.iqm_ci(sample), rl_stats.iqm_ci(sample))
        self.assertEqual(rl_stats.iqm_ci(sample, seed=5), rl_stats.iqm_ci(sample, seed=5))
        self.assertNotEqual(rl_stats.mean_ci(sample, seed=1), rl_stats.mean_ci(sample, seed=2))

    def test_resampled_within_each_stratum(self):
        # Two strata, all 0 and all 1: resampled within themselves, the pooled mean is always 3/8 (3 zeros, 5 ones
        # kept); pooled into one stratum, it varies.
        strata = [np.zeros(3), np.ones(5)]
        interval = rl_stats.pooled_ci(strata, rl_stats.mean)
        self.assertEqual((interval.estimate, interval.low, interval.high), (0.625, 0.625, 0.625))
        unstratified = rl_stats.mean_ci(np.concatenate(strata))
        self.assertLess(unstratified.low, 0.625)
        self.assertGreater(unstratified.high, 0.625)

    def test_confidence(self):
        sample = np.random.default_rng(1).normal(size=15)
        narrow = rl_stats.mean_ci(sample, confidence=0.5)
        wide = rl_stats.mean_ci(sample, confidence=0.99)
        self.assertLess(wide.low, narrow.low)
        self.assertGreater(wide.high, narrow.high)

    def test_one_run_has_no_interval(self):
        self.assertEqual(rl_stats.mean_ci([4.0]), rl_stats.Interval(4.0, None, None))
        # One stratum of one value is enough to have no interval.
        interval = rl_stats.pooled_ci([[1.0, 2.0, 3.0], [5.0]], rl_stats.mean)
        self.assertEqual((interval.low, interval.high), (None, None))
        self.assertAlmostEqual(interval.estimate, 11.0 / 4)

    def test_two_runs(self):
        # The bootstrap distribution of the mean of two values is x1, the mean, x2 with 1/4, 1/2, 1/4.
        interval = rl_stats.mean_ci([2.0, 6.0])
        self.assertEqual((interval.estimate, interval.low, interval.high), (4.0, 2.0, 6.0))

    def test_bad_arguments(self):
        with self.assertRaises(ValueError):
            rl_stats.stratified_bootstrap_ci([], lambda s: 0.0)
        with self.assertRaises(ValueError):
            rl_stats.stratified_bootstrap_ci([[1.0, 2.0], []], lambda s: 0.0)
        with self.assertRaises(ValueError):
            rl_stats.mean_ci([1.0, 2.0], resamples=0)
        with self.assertRaises(ValueError):
            rl_stats.mean_ci([1.0, 2.0], confidence=1.0)


class ProbabilityOfImprovement(unittest.TestCase):
    def test_separated(self):
        self.assertEqual(float(rl_stats.probability_of_improvement([10, 11, 12], [1, 2, 3, 4])), 1.0)
        self.assertEqual(float(rl_stats.probability_of_improvement([1, 2, 3, 4], [10, 11, 12])), 0.0)

    def test_identical(self):
        x = [1.0, 5.0, 2.0, 8.0]
        self.assertEqual(float(rl_stats.probability_of_improvement(x, x)), 0.5)
        self.assertEqual(float(rl_stats.probability_of_improvement([3, 3], [3, 3, 3])), 0.5)

    def test_ties_count_half(self):
        # Pairs: 1 < 2, 1 < 3, 2 = 2 (1/2), 2 < 3: 0.5 / 4.
        self.assertEqual(float(rl_stats.probability_of_improvement([1, 2], [2, 3])), 0.125)
        # Pairs: 2 = 2 (1/2), 2 < 3, 3 > 2, 3 = 3 (1/2): 2 / 4.
        self.assertEqual(float(rl_stats.probability_of_improvement([2, 3], [2, 3])), 0.5)

    def test_antisymmetric(self):
        rng = np.random.default_rng(11)
        x, y = rng.integers(0, 5, size=7), rng.integers(0, 5, size=9)
        total = rl_stats.probability_of_improvement(x, y) + rl_stats.probability_of_improvement(y, x)
        self.assertAlmostEqual(float(total), 1.0)

    @unittest.skipIf(scipy is None, "scipy is not available")
    def test_is_mann_whitney_u_over_nm(self):
        rng = np.random.default_rng(5)
        for n, m in ((3, 3), (5, 8), (10, 4)):
            x, y = rng.integers(0, 6, size=n).astype(float), rng.integers(0, 6, size=m).astype(float)  # with ties
            u = scipy.stats.mannwhitneyu(x, y, alternative="two-sided").statistic
            self.assertAlmostEqual(float(rl_stats.probability_of_improvement(x, y)), u / (n * m), msg=(x, y))

    def test_mean_over_tasks(self):
        xs = [[10, 11, 12], [1, 2, 3]]
        ys = [[1, 2, 3], [1, 2, 3]]
        self.assertEqual(float(rl_stats.mean_probability_of_improvement(xs, ys)), 0.75)
        # The tasks as the rows of arrays give the same, and no task at all is refused.
        self.assertEqual(float(rl_stats.mean_probability_of_improvement(np.array(xs), np.array(ys))), 0.75)
        with self.assertRaises(ValueError):
            rl_stats.mean_probability_of_improvement(np.empty((0, 3)), np.empty((0, 3)))
        interval = rl_stats.probability_of_improvement_ci(xs, ys)
        self.assertEqual(interval.estimate, 0.75)
        # The first task is 1 in every resample, the second varies around 1/2.
        self.assertGreater(interval.low, 0.5)
        self.assertLess(interval.low, 0.75)
        self.assertGreater(interval.high, 0.75)
        self.assertLessEqual(interval.high, 1.0)

    def test_interval(self):
        separated = rl_stats.probability_of_improvement_ci([[10, 11, 12]], [[1, 2, 3]])
        self.assertEqual((separated.estimate, separated.low, separated.high), (1.0, 1.0, 1.0))
        one_run = rl_stats.probability_of_improvement_ci([[10]], [[1, 2, 3]])
        self.assertEqual(one_run, rl_stats.Interval(1.0, None, None))

    def test_vectorised(self):
        x = np.array([[1, 2], [5, 6]], dtype=float)
        y = np.array([[3, 4], [3, 4]], dtype=float)
        self.assertTrue(np.allclose(rl_stats.probability_of_improvement(x, y), [0.0, 1.0]))


class CurveBands(unittest.TestCase):
    def test_bands(self):
        nan = math.nan
        values = [[1.0, 2.0, 3.0, nan, nan],
                  [3.0, 2.0, 5.0, 7.0, nan],
                  [5.0, 2.0, 4.0, nan, nan]]
        estimate, low, high = rl_stats.curve_bands(values)
        self.assertTrue(np.allclose(estimate[:4], [3.0, 2.0, 4.0, 7.0]))
        self.assertTrue(math.isnan(estimate[4]))        # no run at the last point
        self.assertEqual((low[1], high[1]), (2.0, 2.0))  # all runs equal
        self.assertTrue(math.isnan(low[3]) and math.isnan(high[3]))  # one run: no band
        for point in (0, 2):
            self.assertLessEqual(low[point], estimate[point])
            self.assertGreaterEqual(high[point], estimate[point])
            self.assertGreaterEqual(low[point], min(v[point] for v in values))
            self.assertLessEqual(high[point], max(v[point] for v in values))
        # Each point is the interval of its own runs.
        interval = rl_stats.mean_ci([1.0, 3.0, 5.0])
        self.assertEqual((low[0], high[0]), (interval.low, interval.high))

    def test_iqm(self):
        values = [[0.0, 1.0], [3.0, 1.0], [9.0, 1.0]]
        estimate, _, _ = rl_stats.curve_bands(values, "iqm")
        self.assertTrue(np.allclose(estimate, [3.5, 1.0]))
        estimate, _, _ = rl_stats.curve_bands(values, rl_stats.iqm)
        self.assertTrue(np.allclose(estimate, [3.5, 1.0]))

    def test_bad_shape(self):
        with self.assertRaises(ValueError):
            rl_stats.curve_bands([1.0, 2.0])


if __name__ == "__main__":
    unittest.main(verbosity=2)
