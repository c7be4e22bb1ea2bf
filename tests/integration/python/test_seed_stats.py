"""The report's seed-level statistics (tools/report/seed_stats.py) on hand-computed cases: the IQM (as
rliable's, scipy.stats.trim_mean(x, 0.25)), the stratified bootstrap (strata kept apart, percentile
interval, determinism), the probability of improvement (Mann-Whitney with ties 1/2) and the slope of a
margin against the feature count. Run by ctest (Python.Pytest) with the other Python tests."""
import math
import os
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", "tools", "report"))
import seed_stats as st  # noqa: E402


def test_iqm_drops_a_quarter_of_the_runs_rounded_down_from_each_end():
    assert st.iqm([0, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]) == pytest.approx(0.5)  # 2 off each end
    assert st.iqm([0, 0, 0, 0, 1, 2, 3, 10]) == pytest.approx(0.75)  # 2 off each end: mean of 0, 0, 1, 2
    assert st.iqm([100, 0, 2, 1]) == pytest.approx(1.5)  # 4 runs: 1 off each end
    assert st.iqm([5, 1, 0, 3, 100]) == pytest.approx(3.0)  # 5 runs: 1 off each end: mean of 1, 3, 5
    assert st.iqm([0, 0.5, 10]) == pytest.approx(3.5)  # below 4 runs: nothing trimmed, the mean
    assert st.iqm([0.25, 0.75]) == pytest.approx(0.5)
    assert [st.trimmed(n) for n in (1, 3, 4, 7, 8, 11, 12)] == [0, 0, 1, 1, 2, 2, 3]
    assert st.iqm_rows(np.array([[3, 0, 1, 2], [9, 9, 9, 1]])) == pytest.approx([1.5, 9.0])


def test_iqm_is_scipys_trimmed_mean_at_a_quarter():
    stats = pytest.importorskip("scipy.stats")  # not a dependency of the report; checked where it is installed
    rng = np.random.default_rng(3)
    for n in range(1, 23):
        x = rng.random(n)
        assert st.iqm(x) == pytest.approx(stats.trim_mean(x, 0.25)), n


def test_every_seed_equal_gives_a_degenerate_interval():
    assert st.iqm_interval([np.full(5, 0.5)]) == (0.5, 0.5, 0.5)
    assert st.iqm_interval([[0.5, 0.5], [0.5, 0.5, 0.5]]) == (0.5, 0.5, 0.5)


def test_the_bootstrap_resamples_within_each_task_never_across():
    # Pooled, the six runs are 0, 0, 0, 1, 1, 1 and their IQM (one off each end) 0.5. Resampled within each
    # task the pool is the same on every resample; resampled across tasks it would not be.
    assert st.iqm_interval([[0, 0, 0], [1, 1, 1]]) == (0.5, 0.5, 0.5)
    # Task a's two runs 0 and 1: a resample's mean is 0 (1/4), 0.5 (1/2) or 1 (1/4), so the 2.5th and 97.5th
    # percentiles are 0 and 1; task b's runs are always 10.
    est = st.bootstrap(lambda s: np.column_stack([s[0].mean(axis=1), s[1].min(axis=1)]), [[0, 1], [10, 10, 10]])
    assert est == [(0.5, 0.0, 1.0), (10.0, 10.0, 10.0)]
    replicates = st.resample([np.array([0.0, 1.0]), np.array([10.0, 10.0, 10.0])], 4000, np.random.default_rng(1))
    means = replicates[0].mean(axis=1)
    assert replicates[0].shape == (4000, 2) and replicates[1].shape == (4000, 3)
    assert set(np.unique(means)) == {0.0, 0.5, 1.0} and abs(np.mean(means == 0.5) - 0.5) < 0.03


def test_the_interval_is_the_percentile_interval_of_the_stated_resamples():
    x = np.array([0.1, 0.4, 0.5, 0.9])
    rng = np.random.default_rng(st.RNG_SEED)
    replicates = st.iqm_rows(x[rng.integers(0, 4, size=(st.RESAMPLES, 4))])
    lo, hi = np.percentile(replicates, [2.5, 97.5])
    assert st.iqm_interval([x]) == (pytest.approx(0.45), pytest.approx(lo), pytest.approx(hi))
    assert st.RESAMPLES >= 2000


def test_the_bootstrap_is_the_same_every_time_and_moves_with_its_seed():
    x, y = [0.1, 0.3, 0.35, 0.8, 0.9], [0.0, 0.2, 0.6]
    first = st.iqm_interval([x, y])
    assert st.iqm_interval([x, y]) == first
    assert st.improvement_interval([x], [y]) == st.improvement_interval([x], [y])
    other = st.iqm_interval([x, y], seed=st.RNG_SEED + 1)
    assert other.value == first.value and (other.low, other.high) != (first.low, first.high)


def test_one_run_has_no_interval():
    est = st.iqm_interval([[0.7]])
    assert est.value == 0.7 and math.isnan(est.low) and math.isnan(est.high)
    assert math.isnan(st.iqm_difference([[0.7]], [[0.1, 0.2]]).low)


def test_probability_of_improvement_counts_ties_as_half():
    x, y = [0.2, 0.5, 0.5], [0.5, 0.1, 0.5]
    # x = 0.2 beats 0.1 only: 1; each x = 0.5 beats 0.1 and ties both 0.5s: 2. (1 + 2 + 2) / 9.
    assert st.probability_of_improvement(x, y) == pytest.approx(5 / 9)
    assert st.probability_of_improvement(y, x) == pytest.approx(4 / 9)
    # Lower is better (collisions): P(X < Y) = P(Y > X).
    assert st.probability_of_improvement(x, y, higher_is_better=False) == pytest.approx(4 / 9)
    assert st.probability_of_improvement([1, 2, 3], [1, 2, 3]) == pytest.approx(0.5)
    assert st.probability_of_improvement([3, 3, 3], [0, 1, 2]) == 1.0


def test_probability_of_improvement_averages_tasks_and_bootstraps_each_agent_apart():
    # Task 1: X always beats Y (1); task 2: always tied (1/2); on every resample the mean is 0.75.
    assert st.improvement_interval([[1, 1], [0, 0]], [[0, 0, 0], [0, 0]]) == (0.75, 0.75, 0.75)
    est = st.improvement_interval([[0.2, 0.5, 0.5]], [[0.5, 0.1, 0.5]])
    assert est.value == pytest.approx(5 / 9) and 0 <= est.low < 5 / 9 < est.high <= 1


def test_the_difference_of_iqms():
    est = st.iqm_difference([[0.25, 0.5, 0.5, 0.75]], [[0.0, 0.25, 0.25, 0.5]])
    assert est.value == pytest.approx(0.25) and est.low <= 0.25 <= est.high
    assert st.iqm_difference([[1, 1, 1]], [[0, 0]]) == (1.0, 1.0, 1.0)


def test_the_slope_of_exact_linear_data_is_exact():
    dims = [9, 18, 27, 36]
    assert st.slope(dims, [2 + 0.5 * d for d in dims]) == pytest.approx(0.5)
    assert st.slope([9, 18, 36], [0.25, 0.5, 1.0]) == pytest.approx(10.5 / 378)  # by hand: 1/36
    assert st.slope_rows([0, 1, 2], np.array([[0, 1, 2], [4, 2, 0]])) == pytest.approx([1, -2])


def test_the_margin_slope_gives_each_margin_and_the_slope_from_the_same_resamples():
    dims = [9, 18, 27, 36]
    ref = [np.full(3, 0.1 + 0.02 * d) for d in dims]  # every seed alike: degenerate intervals
    other = [np.full(4, 0.1) for _ in dims]
    est = st.margin_slope(dims, ref, other)
    assert len(est) == 5
    for e, d in zip(est[:4], dims):
        assert e == (pytest.approx(0.02 * d),) * 3
    assert est[4] == (pytest.approx(0.02),) * 3
    varied = st.margin_slope([9, 36], [[0.4, 0.5, 0.6], [0.8, 0.9, 1.0]], [[0.3, 0.3], [0.1, 0.2]])
    assert varied[0].value == pytest.approx(0.2) and varied[1].value == pytest.approx(0.75)
    assert varied[2].value == pytest.approx(0.55 / 27)
    assert varied[2].low > 0  # the margin grows on every resample: 0.1-0.3 at 9 features, 0.6-0.9 at 36
    assert st.distinct_resamples(3) == 10 and st.distinct_resamples(5) == 126


def test_the_slope_of_an_agents_iqm_against_the_feature_count():
    # IQMs 0.5, 0.25, 0 at 9, 18, 36 features: centred x -12, -3, 15; slope (-3 - 3.75) / 378 per feature.
    tasks = [np.array([0.5, 0.5]), np.array([0.25, 0.25]), np.array([0.0, 0.0])]
    e = st.iqm_slope([9, 18, 36], tasks)
    assert e.value == pytest.approx(-6.75 / 378)
    assert (e.low, e.high) == pytest.approx((-6.75 / 378, -6.75 / 378))  # equal runs: every resample alike
    spread = st.iqm_slope([9, 36], [np.array([0.0, 1.0]), np.array([0.0, 1.0])])
    assert spread.value == pytest.approx(0.0) and spread.low < 0 < spread.high
