"""The few statistics of the results table, in numpy.

The interquartile mean and its percentile-bootstrap confidence interval follow Agarwal et al.,
"Deep RL at the Edge of the Statistical Precipice" (NeurIPS 2021): with a handful of seeds the
IQM is less noisy than the median and less outlier-driven than the mean. The bootstrap resamples
*seeds* (rows), each with all of its evaluations, because seeds are the independent units.
Standard deviations are population ones (``ddof=0``), the same as the ±std bands of the curves.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np


def interquartile_mean(values: np.ndarray) -> float:
    """Mean of the middle 50% of ``values`` (all axes pooled): a 25% trimmed mean, trimming
    ``floor(n / 4)`` values from each end as ``scipy.stats.trim_mean(x, 0.25)`` does."""
    flat = np.sort(np.asarray(values, dtype=float).ravel())
    if flat.size == 0:
        raise ValueError("interquartile_mean of no values")
    cut = flat.size // 4
    return float(flat[cut:flat.size - cut].mean())


def bootstrap_ci(
    scores: np.ndarray,
    statistic: Callable[[np.ndarray], float] = interquartile_mean,
    *,
    resamples: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[float, float]:
    """Percentile bootstrap interval of ``statistic`` over the rows (seeds) of ``scores``.

    ``scores`` is (seeds, evaluations); each resample draws as many rows as there are, with
    replacement, and applies ``statistic`` to all their values.
    """
    scores = np.asarray(scores, dtype=float)
    if scores.ndim != 2 or scores.shape[0] == 0:
        raise ValueError(f"scores must be a non-empty (seeds, evaluations) array, got shape "
                         f"{scores.shape}")
    if resamples < 1:
        raise ValueError(f"resamples={resamples} is invalid; allowed: >= 1")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence={confidence} is invalid; allowed: (0, 1)")
    rows = np.random.default_rng(seed).integers(0, scores.shape[0], (resamples, scores.shape[0]))
    estimates = np.array([statistic(scores[r]) for r in rows])
    tail = 100.0 * (1.0 - confidence) / 2.0
    low, high = np.percentile(estimates, [tail, 100.0 - tail])
    return float(low), float(high)


def frames_to_threshold(frames: np.ndarray, values: np.ndarray, threshold: float) -> np.ndarray:
    """Per seed (row of ``values``), the first evaluated frame count at which the metric
    reaches ``threshold``; NaN for a seed that never does (sample efficiency)."""
    return _first_frame(frames, np.asarray(values, dtype=float) >= threshold)


def frames_to_settle(frames: np.ndarray, values: np.ndarray, threshold: float) -> np.ndarray:
    """Per seed, the first evaluated frame count from which the metric stays at or above
    ``threshold`` up to the last evaluation; NaN for a seed whose last evaluation is below it.
    Unlike :func:`frames_to_threshold` it is not fooled by a lucky early evaluation, e.g. a
    residual policy that starts out good, collapses while it learns, and recovers."""
    above = np.asarray(values, dtype=float) >= threshold
    # above from here to the end: a cumulative AND over the reversed evaluations
    stays = np.flip(np.logical_and.accumulate(np.flip(above, axis=1), axis=1), axis=1)
    return _first_frame(frames, stays)


def _first_frame(frames: np.ndarray, mask: np.ndarray) -> np.ndarray:
    """Per row of ``mask``, the frame count of its first True entry; NaN for a row without."""
    frames = np.asarray(frames, dtype=float)
    return np.where(mask.any(axis=1), frames[np.argmax(mask, axis=1)], np.nan)


def drops_after_threshold(values: np.ndarray, threshold: float) -> np.ndarray:
    """Per seed, how many evaluations after the first one that reaches ``threshold`` fall
    below it again (stability: a policy that has learnt the task and then forgets it); 0 for a
    seed that never reaches it."""
    reached = np.asarray(values, dtype=float) >= threshold
    since = np.cumsum(reached, axis=1) > 0  # from the first evaluation that reached it on
    return (since & ~reached).sum(axis=1)


def last_window(values: np.ndarray, window: int) -> np.ndarray:
    """The last ``window`` evaluations of each seed, (seeds, min(window, evaluations))."""
    if window < 1:
        raise ValueError(f"window={window} is invalid; allowed: >= 1")
    return np.asarray(values, dtype=float)[:, -window:]
