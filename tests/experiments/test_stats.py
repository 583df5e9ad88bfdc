"""Statistics of the results table, checked against values worked out by hand."""

import numpy as np
import pytest

from aac_rl.experiments.stats import (
    bootstrap_ci,
    frames_to_settle,
    frames_to_threshold,
    interquartile_mean,
    last_window,
)


def test_interquartile_mean_trims_a_quarter_from_each_end():
    assert interquartile_mean(np.arange(1, 9)) == pytest.approx(4.5)  # mean of 3, 4, 5, 6
    # Outliers in the outer quartiles do not move it; the mean would.
    assert interquartile_mean([[-1e6, 3, 4], [5, 6, 1e6]]) == pytest.approx(4.5)
    assert interquartile_mean([2.0, 4.0, 9.0]) == pytest.approx(5.0)  # n < 4: nothing trimmed
    with pytest.raises(ValueError, match="no values"):
        interquartile_mean([])


def test_bootstrap_ci_resamples_seeds():
    assert bootstrap_ci(np.full((4, 3), 0.7)) == pytest.approx((0.7, 0.7))
    scores = np.array([[0.0, 0.1], [0.5, 0.5], [0.9, 1.0], [0.2, 0.3], [0.6, 0.8]])
    low, high = bootstrap_ci(scores, np.mean, resamples=4000, seed=1)
    assert low < scores.mean() < high
    assert (low, high) == bootstrap_ci(scores, np.mean, resamples=4000, seed=1)  # reproducible
    narrow = bootstrap_ci(np.tile(scores, (8, 1)), np.mean, resamples=4000, seed=1)
    assert narrow[1] - narrow[0] < high - low  # more seeds, tighter interval
    with pytest.raises(ValueError, match="confidence=1.5"):
        bootstrap_ci(scores, confidence=1.5)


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
