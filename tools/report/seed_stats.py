"""Seed-level statistics (Agarwal et al. 2021, "Deep RL at the edge of the statistical precipice", and
their library rliable): the unit of every statistic here is a run, i.e. one training seed's evaluation
(its success rate, say), never an episode. A task is a scene; the runs of an agent on a task are its
seeds' scores there.

  iqm                         the interquartile mean of the pooled run scores, as rliable's
                              aggregate_iqm: scipy.stats.trim_mean(x, 0.25), which drops
                              floor(0.25 n) scores from each end (so below 4 runs it is the mean)
  probability_of_improvement  P(X > Y) of a run of X against a run of Y (Mann-Whitney, ties 1/2),
                              averaged over tasks, as rliable's probability_of_improvement
  slope                       least squares slope of y against x (iqm_slope: of an agent's IQMs
                              against the tasks' feature counts; margin_slope: of a margin's)
  bootstrap                   any of them with a stratified bootstrap 95% percentile interval:
                              every stratum (an agent's runs on one task) resampled with replacement
                              on its own, RESAMPLES times, from a generator seeded with RNG_SEED

Every statistic is written for a batch: it takes the resampled strata as (replicates x runs) arrays
and returns one value (or one row of values) per replicate, so a bootstrap is a few numpy operations.
numpy only (Debian's python3-numpy); tested against hand-computed cases in
tests/integration/python/test_seed_stats.py."""
import collections
import math

import numpy as np

RESAMPLES = 10_000  # bootstrap replicates of every interval
RNG_SEED = 20210827  # every bootstrap starts from this seed: the report is the same each time it is drawn
LEVEL = 0.95  # of every interval: the 2.5th and 97.5th percentiles of the replicates

Estimate = collections.namedtuple("Estimate", "value low high")


def trimmed(n):
    """How many scores the IQM drops from each end of n: int(0.25 n), as scipy.stats.trim_mean."""
    return int(0.25 * n)


def iqm_rows(scores):
    """The IQM of every row of a (replicates x runs) array: the mean of the sorted row without its
    trimmed(runs) lowest and highest scores."""
    s = np.sort(np.asarray(scores, float), axis=1)
    k = trimmed(s.shape[1])
    return s[:, k:s.shape[1] - k].mean(axis=1)


def iqm(scores):
    """The interquartile mean of SCORES (any shape, pooled)."""
    return float(iqm_rows(np.asarray(scores, float).reshape(1, -1))[0])


def pooled_iqm(strata):
    """IQM of the runs of several tasks pooled (rliable's aggregate over a runs x tasks matrix)."""
    return iqm_rows(np.hstack(strata))


def improvement_rows(x, y, higher_is_better=True):
    """P(X > Y) per replicate for runs x (replicates x m) against runs y (replicates x n): the share of the
    m n pairs where X's run scores higher, a tie counting 1/2. With higher_is_better=False, P(X < Y)."""
    a, b = (x[:, :, None], y[:, None, :]) if higher_is_better else (y[:, None, :], x[:, :, None])
    return ((a > b) + 0.5 * (a == b)).mean(axis=(1, 2))


def probability_of_improvement(x, y, higher_is_better=True):
    """P(X > Y) of the runs X against the runs Y of one task (ties 1/2)."""
    x, y = np.asarray(x, float).reshape(1, -1), np.asarray(y, float).reshape(1, -1)
    return float(improvement_rows(x, y, higher_is_better)[0])


def slope_rows(xs, ys):
    """Least squares slope of every row of ys (replicates x points) against xs (points)."""
    xc = np.asarray(xs, float) - np.mean(xs)
    ys = np.asarray(ys, float)
    return (ys - ys.mean(axis=1, keepdims=True)) @ xc / (xc @ xc)


def slope(xs, ys):
    """Least squares slope of ys against xs (two distinct xs at least)."""
    return float(slope_rows(xs, np.asarray(ys, float).reshape(1, -1))[0])


def resample(strata, reps, rng):
    """Every stratum (a 1-D array of runs) resampled with replacement on its own, `reps` times: a list of
    (reps x len(stratum)) arrays, drawn in the strata's order."""
    return [s[rng.integers(0, len(s), size=(reps, len(s)))] for s in strata]


def bootstrap(statistic, strata, reps=RESAMPLES, seed=RNG_SEED, level=LEVEL):
    """STATISTIC on STRATA with its stratified bootstrap percentile interval. STATISTIC takes a list of
    (replicates x runs) arrays, one per stratum, and returns a value per replicate (or a row of values:
    then one Estimate per column). Every stratum is resampled on its own; a stratum of one run has no
    seed-to-seed variation to resample, so then the interval is (nan, nan)."""
    strata = [np.asarray(s, float).ravel() for s in strata]
    raw = np.asarray(statistic([s.reshape(1, -1) for s in strata]), float)
    point = np.atleast_1d(raw[0])
    if min(len(s) for s in strata) < 2:
        low = high = np.full(point.shape, math.nan)
    else:
        replicates = np.asarray(statistic(resample(strata, reps, np.random.default_rng(seed))), float)
        replicates = replicates.reshape(reps, -1)
        tail = 100 * (1 - level) / 2
        low, high = np.percentile(replicates, [tail, 100 - tail], axis=0)
    found = [Estimate(float(v), float(lo), float(hi)) for v, lo, hi in zip(point, low, high)]
    return found if raw.ndim > 1 else found[0]


def iqm_interval(tasks, **kw):
    """IQM of the runs of TASKS (a list of 1-D arrays, one per task) pooled, with its stratified bootstrap
    interval (runs resampled within each task)."""
    return bootstrap(pooled_iqm, tasks, **kw)


def iqm_difference(x_tasks, y_tasks, **kw):
    """IQM(X) - IQM(Y) over the same tasks, X's and Y's runs resampled independently within each task."""
    k = len(x_tasks)
    return bootstrap(lambda s: pooled_iqm(s[:k]) - pooled_iqm(s[k:]), list(x_tasks) + list(y_tasks), **kw)


def improvement_interval(x_tasks, y_tasks, higher_is_better=True, **kw):
    """P(X > Y) averaged over tasks (rliable's probability_of_improvement), X's and Y's runs resampled
    independently within each task."""
    k = len(x_tasks)

    def statistic(s):
        return np.mean([improvement_rows(s[t], s[k + t], higher_is_better) for t in range(k)], axis=0)
    return bootstrap(statistic, list(x_tasks) + list(y_tasks), **kw)


def margin_slope(dims, ref_runs, other_runs, **kw):
    """The margin IQM(reference) - IQM(other) on each task and its least squares slope against the tasks'
    DIMS: a list of len(dims) + 1 Estimates, the margins in the tasks' order and then the slope, all
    from the same replicates (each task's runs of either agent resampled independently)."""
    k = len(dims)

    def statistic(s):
        margins = np.column_stack([iqm_rows(s[2 * t]) - iqm_rows(s[2 * t + 1]) for t in range(k)])
        return np.column_stack([margins, slope_rows(dims, margins)])
    return bootstrap(statistic, [r for pair in zip(ref_runs, other_runs) for r in pair], **kw)


def iqm_slope(dims, tasks, **kw):
    """The least squares slope of the IQMs of TASKS (a list of 1-D arrays of runs, one per task) against
    the tasks' DIMS, each task's runs resampled on their own."""
    return bootstrap(lambda s: slope_rows(dims, np.column_stack([iqm_rows(t) for t in s])), tasks, **kw)


def distinct_resamples(n):
    """How many different multisets a bootstrap draw of n runs from n can give: C(2n - 1, n)."""
    return math.comb(2 * n - 1, n)
