"""Statistics of the results table, checked against values worked out by hand."""

import numpy as np
import pytest

from aac_rl.experiments.stats import (
    frames_to_settle,
    frames_to_threshold,
    improvement_change_estimate,
    improvement_estimate,
    interquartile_mean,
    interval_estimate,
    last_window,
    optimality_gap,
    performance_profiles,
    probability_of_improvement,
)


def test_interquartile_mean_trims_a_quarter_from_each_end():
    assert interquartile_mean(np.arange(1, 9)) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    # Outliers in the outer quartiles do not move it; the mean would.
    assert interquartile_mean([[-1e6, 3, 4], [5, 6, 1e6]]) == pytest.approx(4.5)
    assert interquartile_mean([2.0, 4.0, 9.0]) == pytest.approx(5.0)  # n < 4: nothing trimmed
    assert interquartile_mean([0.1, 0.9, 0.5, 0.7, 0.3]) == pytest.approx(0.5)  # 5 seeds: 3 kept
    with pytest.raises(ValueError, match="no values"):
        interquartile_mean([])


def test_the_numpy_statistics_give_rliables_floats():
    """The IQM and P(X > Y) are computed in numpy, not through rliable's SciPy calls (for
    speed); on scores like the study's -- success rates in tenths, so many ties -- and on
    continuous ones, of every shape a report passes, they must return rliable's floats."""
    from rliable import metrics as rly_metrics

    rng = np.random.default_rng(0)
    for trial in range(300):
        (runs_x, runs_y), tasks = rng.integers(1, 11, size=2), rng.integers(1, 5)
        x, y = rng.random((runs_x, tasks)), rng.random((runs_y, tasks))
        if trial % 2:  # ten evaluation episodes: rates in tenths, ties within and across
            x, y = np.round(x, 1), np.round(y, 1)
        assert interquartile_mean(x) == rly_metrics.aggregate_iqm(x)
        assert probability_of_improvement(x, y) == rly_metrics.probability_of_improvement(x, y)
        assert probability_of_improvement(x, x) == 0.5
    x[0, 0] = np.nan  # SciPy propagates a NaN; so do they
    assert np.isnan(interquartile_mean(x)) and np.isnan(rly_metrics.aggregate_iqm(x))
    assert np.isnan(probability_of_improvement(x, y))
    assert np.isnan(probability_of_improvement(y, x))


def test_optimality_gap_is_the_mean_shortfall_from_the_target():
    assert optimality_gap([[0.5], [1.0], [1.2]]) == pytest.approx((0.5 + 0 + 0) / 3)
    assert optimality_gap(np.ones((5, 3))) == 0.0
    assert optimality_gap([0.0, 0.0], target=0.5) == pytest.approx(0.5)


def test_probability_of_improvement_of_dominating_and_dominated_runs():
    low = np.array([[0.1, 0.2], [0.2, 0.1], [0.0, 0.3]])
    high = low + 0.5
    assert probability_of_improvement(high, low) == 1.0
    assert probability_of_improvement(low, high) == 0.0
    assert probability_of_improvement(low, low) == 0.5
    # Mann-Whitney: of the 2 x 2 pairs, X wins 3 ((3 > 1), (3 > 2), (2 > 1)) and ties none.
    assert probability_of_improvement([2.0, 3.0], [1.0, 2.5]) == pytest.approx(3 / 4)
    with pytest.raises(ValueError, match="tasks"):
        probability_of_improvement(np.zeros((3, 2)), np.zeros((3, 1)))


def test_interval_estimate_resamples_seeds():
    point, low, high = interval_estimate(np.full((4, 3), 0.7))
    assert (point, low, high) == pytest.approx((0.7, 0.7, 0.7))
    scores = np.array([0.0, 0.5, 0.9, 0.2, 0.6, 0.35, 0.8])
    estimate = interval_estimate(scores, resamples=2000, seed=1)
    assert estimate.point == pytest.approx(interquartile_mean(scores))
    assert estimate.low < estimate.point < estimate.high
    assert estimate == interval_estimate(scores, resamples=2000, seed=1)  # reproducible
    assert estimate != interval_estimate(scores, resamples=2000, seed=2)
    narrow = interval_estimate(np.tile(scores, 8), resamples=2000, seed=1)
    assert narrow.high - narrow.low < estimate.high - estimate.low  # more seeds, tighter
    # Any statistic, e.g. the mean: its interval lies within the range of the seeds' scores.
    mean = interval_estimate(scores, np.mean, resamples=500)
    assert scores.min() <= mean.low < scores.mean() < mean.high <= scores.max()
    with pytest.raises(ValueError, match="confidence=1.5"):
        interval_estimate(scores, confidence=1.5)
    with pytest.raises(ValueError, match="resamples=0"):
        interval_estimate(scores, resamples=0)
    with pytest.raises(ValueError, match="scores must be a non-empty"):
        interval_estimate(np.zeros((2, 2, 2)))


def test_bootstrap_is_stratified_by_task_and_leaves_numpys_generator_alone():
    """Runs are resampled within each task: two tasks whose runs all score 0 and 1 keep an
    IQM of exactly 0.5 in every resample, which an unstratified resampling would not."""
    scores = np.column_stack([np.zeros(6), np.ones(6)])
    assert interval_estimate(scores, resamples=300) == pytest.approx((0.5, 0.5, 0.5))
    np.random.seed(123)
    expected = np.random.random()
    np.random.seed(123)
    interval_estimate(scores, resamples=10)
    assert np.random.random() == expected


def test_improvement_estimate_brackets_its_point():
    rng = np.random.default_rng(0)
    better, worse = rng.normal(1.0, 0.5, (5, 3)), rng.normal(0.0, 0.5, (5, 3))
    estimate = improvement_estimate(better, worse, resamples=500)
    assert estimate.point == pytest.approx(probability_of_improvement(better, worse))
    assert estimate.low <= estimate.point <= estimate.high
    assert estimate.low > 0.5  # X better than Y, beyond the noise at 5 seeds
    dominated = improvement_estimate(worse - 10, better, resamples=200)
    assert dominated == pytest.approx((0.0, 0.0, 0.0))


def test_seed_bootstrap_draws_a_seeds_runs_in_every_setting_together():
    """Row k is one seed in every setting. A second setting that repeats the first (the
    extreme of a seed effect: every seed scores there what it scored in the first) adds no
    evidence: drawn per seed, P(X > Y) has exactly the one-setting interval; drawn per run, the
    copy counts as independent and the interval shrinks."""
    rng = np.random.default_rng(3)
    x, y = rng.uniform(0.3, 1.0, (5, 1)), rng.uniform(0.0, 0.7, (5, 1))
    one = improvement_estimate(x, y, resamples=1000, seed=4, unit="seed")
    repeated = improvement_estimate(np.hstack([x, x]), np.hstack([y, y]), resamples=1000,
                                    seed=4, unit="seed")
    assert repeated == pytest.approx(one)
    per_run = improvement_estimate(np.hstack([x, x]), np.hstack([y, y]), resamples=1000,
                                   seed=4, unit="run")
    assert per_run.point == pytest.approx(one.point)
    assert per_run.high - per_run.low < one.high - one.low
    assert improvement_estimate(x, y, resamples=200, seed=4, unit="seed") == \
        improvement_estimate(x, y, resamples=200, seed=4, unit="seed")  # reproducible
    # Any statistic likewise, e.g. the mean: two settings in which every seed repeats itself
    # resample as one.
    scores = rng.uniform(size=(6, 1))
    twice = interval_estimate(np.hstack([scores, scores]), np.mean, resamples=500, seed=2,
                              unit="seed")
    assert twice == pytest.approx(interval_estimate(scores, np.mean, resamples=500, seed=2,
                                                    unit="seed"))
    with pytest.raises(ValueError, match="unit='task' is invalid; allowed: run, seed"):
        improvement_estimate(x, y, unit="task")


def test_seed_bootstrap_of_a_trend_draws_each_seed_once_for_both_task_sets():
    rng = np.random.default_rng(5)
    x, y = rng.uniform(0.3, 1.0, (5, 2)), rng.uniform(0.0, 0.7, (5, 2))
    # The same scores at both ends: every resample's change is exactly 0 when a seed is
    # drawn for both ends at once; drawn per run the two ends differ.
    assert improvement_change_estimate((x, y), (x, y), resamples=300, unit="seed") == \
        pytest.approx((0.0, 0.0, 0.0))
    per_run = improvement_change_estimate((x, y), (x, y), resamples=300, unit="run")
    assert per_run.low < 0.0 < per_run.high
    with pytest.raises(ValueError, match="X has 5 runs in first and 4 in last"):
        improvement_change_estimate((x, y), (x[:4], y), resamples=10, unit="seed")


def test_performance_profiles_count_runs_above_each_threshold():
    scores = {"a": np.array([[0.2, 0.4], [0.6, 0.8]]), "b": np.ones((2, 2))}
    profiles, bands = performance_profiles(scores, [0.0, 0.5, 0.9], resamples=200)
    np.testing.assert_allclose(profiles["a"], [1.0, 0.5, 0.0])  # fraction of scores > tau
    np.testing.assert_allclose(profiles["b"], [1.0, 1.0, 1.0])
    assert bands["a"].shape == (2, 3)
    assert np.all(bands["a"][0] <= profiles["a"]) and np.all(profiles["a"] <= bands["a"][1])
    with pytest.raises(ValueError, match="no algorithms"):
        performance_profiles({}, [0.5])


def test_frames_to_threshold_per_seed():
    frames = np.array([100, 200, 300, 400])
    success = np.array([[0.0, 0.8, 0.5, 1.0], [0.0, 0.2, 0.4, 0.6], [0.9, 1.0, 1.0, 1.0]])
    reached = frames_to_threshold(frames, success, 0.8)
    np.testing.assert_array_equal(reached, [200, np.nan, 100])


def test_frames_to_settle_ignores_an_early_lucky_evaluation():
    frames = np.array([100, 200, 300, 400])
    success = np.array([[1.0, 0.0, 0.9, 1.0], [0.0, 0.2, 0.4, 0.6], [0.9, 1.0, 1.0, 1.0],
                        [1.0, 1.0, 1.0, 0.5]])
    settled = frames_to_settle(frames, success, 0.8)
    np.testing.assert_array_equal(settled, [300, np.nan, 100, np.nan])


def test_last_window():
    values = np.arange(12).reshape(2, 6)
    np.testing.assert_array_equal(last_window(values, 2), [[4, 5], [10, 11]])
    assert last_window(values, 10).shape == (2, 6)
    with pytest.raises(ValueError, match="window=0"):
        last_window(values, 0)
