"""Statistics of a few runs per task, after Agarwal et al. (2021), "Deep reinforcement learning at the edge of the
statistical precipice" (NeurIPS): the interquartile mean, stratified percentile-bootstrap confidence intervals, the
probability of improvement and confidence bands of learning curves.

Pure functions of numpy arrays (numpy only). A "run's score" is one number per training run (e.g. the mean return of
its evaluation episodes); a task's scores are a 1-D array over its runs.

- iqm(scores): the interquartile mean, the mean of the middle 50 % of the scores. It is the 25 % trimmed mean of
  the scores' empirical distribution, with fractional weights when the number of runs n is not divisible by 4: the
  sorted scores each carry weight 1/n, the lowest and the highest n/4 of that weight are cut (partly cutting a score
  that straddles the cut) and the rest is averaged. For n divisible by 4 this equals scipy.stats.trim_mean(x, 0.25);
  otherwise trim_mean cuts only floor(n/4) whole scores each side (for n = 3 it is the plain mean, here
  (x1 + 4 x2 + x3) / 6).
- stratified_bootstrap_ci(strata, statistic): the percentile bootstrap: each stratum (a task, or one agent's runs on a
  task) is resampled with replacement within itself, independently of the others, `resamples` times; the interval
  is the (1 - confidence) / 2 and (1 + confidence) / 2 quantiles of the statistic over the resamples. The RNG is
  seeded, so an interval is the same on every call with the same arguments.
- probability_of_improvement(x, y): P(X > Y) of one task, the Mann-Whitney U statistic of x against y divided by
  n m: the fraction of the pairs (x_i, y_j) with x_i > y_j, ties counting 1/2. mean_probability_of_improvement
  averages it over tasks, probability_of_improvement_ci adds its stratified bootstrap interval.
- curve_bands(values): a learning curve's estimate and bootstrap interval at each evaluation point, over runs.

With fewer than 2 runs in any stratum there is no interval: the functions return the estimate with low = high = None
(in curve_bands, NaN).
"""

from typing import NamedTuple, Optional

import numpy as np

BOOTSTRAP_RESAMPLES = 2000  # resamples of a bootstrap interval
BOOTSTRAP_SEED = 0          # the seed of every interval's RNG
CONFIDENCE = 0.95           # the intervals' nominal coverage


class Interval(NamedTuple):
    """A point estimate and its confidence interval; low and high are None when there is none (a stratum with
    fewer than 2 values)."""
    estimate: float
    low: Optional[float]
    high: Optional[float]


def _runs(scores, name="scores"):
    values = np.asarray(scores, dtype=float)
    if values.ndim == 0 or values.shape[-1] == 0:
        raise ValueError(f"{name}: no values (expected at least one run)")
    return values


def iqm_weights(n):
    """The weights of the n sorted scores in the interquartile mean (they sum to 1): the length of
    [i, i + 1] within [n/4, 3n/4], divided by n/2."""
    if n < 1:
        raise ValueError("iqm_weights: n must be >= 1")
    lower, upper = n / 4.0, 3.0 * n / 4.0
    index = np.arange(n, dtype=float)
    overlap = np.clip(np.minimum(index + 1.0, upper) - np.maximum(index, lower), 0.0, None)
    return overlap / (n / 2.0)


def iqm(scores, axis=-1):
    """The interquartile mean of `scores` along `axis` (the runs' axis), with fractional weights (module docstring)."""
    values = np.moveaxis(_runs(scores), axis, -1)
    return np.sort(values, axis=-1) @ iqm_weights(values.shape[-1])


def mean(scores, axis=-1):
    """The mean of `scores` along `axis` (the runs' axis)."""
    return np.mean(_runs(scores), axis=axis)


def stratified_bootstrap_ci(strata, statistic, resamples=BOOTSTRAP_RESAMPLES, confidence=CONFIDENCE,
                            seed=BOOTSTRAP_SEED):
    """The percentile-bootstrap interval of statistic(strata).

    `strata` is a sequence of 1-D arrays (each one stratum's values, e.g. a task's run scores). `statistic` takes a
    list of arrays in the same order, the values along the last axis, and reduces that axis, so that it also takes
    the resampled strata, each of shape (resamples, n_i), and returns one value per resample. Each stratum is
    resampled within itself (its size kept). Returns Interval(estimate, low, high); low and high are None when a
    stratum has fewer than 2 values."""
    arrays = [np.asarray(stratum, dtype=float) for stratum in strata]
    if not arrays:
        raise ValueError("stratified_bootstrap_ci: no strata")
    for i, array in enumerate(arrays):
        if array.ndim != 1 or array.size == 0:
            raise ValueError(f"stratified_bootstrap_ci: stratum {i} must be a non-empty 1-D array")
    if resamples < 1:
        raise ValueError("stratified_bootstrap_ci: resamples must be >= 1")
    if not 0.0 < confidence < 1.0:
        raise ValueError("stratified_bootstrap_ci: confidence must be in (0, 1)")
    estimate = float(statistic(arrays))
    if any(array.size < 2 for array in arrays):
        return Interval(estimate, None, None)
    rng = np.random.default_rng(seed)
    resampled = [array[rng.integers(0, array.size, size=(resamples, array.size))] for array in arrays]
    values = np.asarray(statistic(resampled), dtype=float).reshape(resamples)
    tail = (1.0 - confidence) / 2.0
    low, high = np.quantile(values, [tail, 1.0 - tail])
    return Interval(estimate, float(low), float(high))


def mean_ci(scores, **options):
    """The mean of one task's run scores with its bootstrap interval (options: resamples, confidence, seed)."""
    return stratified_bootstrap_ci([scores], lambda s: mean(s[0]), **options)


def iqm_ci(scores, **options):
    """The IQM of one task's run scores with its bootstrap interval (options: resamples, confidence, seed)."""
    return stratified_bootstrap_ci([scores], lambda s: iqm(s[0]), **options)


def pooled_ci(scores_by_task, statistic=iqm, **options):
    """statistic (iqm or mean) of the scores of several tasks pooled (e.g. normalised scores), with the stratified
    bootstrap interval: each task's runs are resampled within the task."""
    return stratified_bootstrap_ci(scores_by_task, lambda s: statistic(np.concatenate(s, axis=-1)), **options)


def probability_of_improvement(x, y):
    """P(X > Y) on one task: the fraction of the pairs (x_i, y_j) with x_i > y_j, ties counting 1/2 (the
    Mann-Whitney U statistic of x over y divided by n m). x and y hold the runs along the last axis; leading axes
    (e.g. resamples) must match and are kept."""
    x = _runs(x, "x")[..., :, None]
    y = _runs(y, "y")[..., None, :]
    return np.mean((x > y) + 0.5 * (x == y), axis=(-2, -1))


def mean_probability_of_improvement(xs, ys):
    """P(X > Y) averaged over tasks: xs[k] and ys[k] are the two agents' run scores on task k."""
    if len(xs) != len(ys) or len(xs) == 0:
        raise ValueError("mean_probability_of_improvement: xs and ys must list the same tasks, at least one")
    return np.mean([probability_of_improvement(x, y) for x, y in zip(xs, ys)], axis=0)


def probability_of_improvement_ci(xs, ys, **options):
    """mean_probability_of_improvement(xs, ys) with its stratified bootstrap interval: each agent's runs on each
    task are resampled within themselves (options: resamples, confidence, seed)."""
    tasks = len(xs)
    if len(ys) != tasks or tasks == 0:
        raise ValueError("probability_of_improvement_ci: xs and ys must list the same tasks, at least one")
    return stratified_bootstrap_ci(list(xs) + list(ys),
                                   lambda s: mean_probability_of_improvement(s[:tasks], s[tasks:]), **options)


STATISTICS = {"mean": mean, "iqm": iqm}


def curve_bands(values, statistic="mean", resamples=BOOTSTRAP_RESAMPLES, confidence=CONFIDENCE,
                seed=BOOTSTRAP_SEED):
    """A learning curve over runs with its confidence band.

    `values` is a 2-D array, runs x evaluation points, NaN where a run has no value at a point; `statistic` is
    "mean", "iqm" or a function like them. At each point the runs with a value are bootstrapped (every point with
    the same seed, so where all runs have values the points see the same resampled runs, as when whole curves are
    resampled). Returns (estimate, low, high), arrays over the points: the estimate is NaN where no run has a value,
    low and high are NaN where fewer than 2 runs have one."""
    reduce = STATISTICS[statistic] if isinstance(statistic, str) else statistic
    matrix = np.asarray(values, dtype=float)
    if matrix.ndim != 2:
        raise ValueError("curve_bands: values must be a 2-D array (runs x points)")
    points = matrix.shape[1]
    estimate, low, high = np.full(points, np.nan), np.full(points, np.nan), np.full(points, np.nan)
    for point in range(points):
        column = matrix[:, point]
        column = column[~np.isnan(column)]
        if column.size == 0:
            continue
        interval = stratified_bootstrap_ci([column], lambda s: reduce(s[0]), resamples=resamples,
                                           confidence=confidence, seed=seed)
        estimate[point] = interval.estimate
        if interval.low is not None:
            low[point], high[point] = interval.low, interval.high
    return estimate, low, high
