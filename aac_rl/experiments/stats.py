"""The statistics of the results tables: per-seed summaries in numpy, aggregates through rliable.

The aggregate statistics follow Agarwal et al., "Deep RL at the Edge of the Statistical
Precipice" (NeurIPS 2021), computed by its library, `rliable
<https://github.com/google-research/rliable>`_: interquartile mean (IQM; with a handful of
seeds less noisy than the median and less outlier-driven than the mean), optimality gap,
probability of improvement, performance profiles, each with a percentile confidence interval
from rliable's *stratified* bootstrap, which resamples runs with replacement within each task.
Scores are arranged as rliable expects: ``(runs, tasks)``, one score per run and task (here a
seed's mean over its last evaluations); a 1-D array is one task. Standard deviations
elsewhere are population ones (``ddof=0``), the same as the ±std bands of the curves.

The resampling is rliable's (and arch's); the two statistics evaluated once per resample, the
IQM and the probability of improvement, are rliable's definitions written in numpy. rliable
computes them through SciPy (``trim_mean``; ``mannwhitneyu``, which also works out a p-value
that is discarded), whose per-call argument handling costs ~1 ms: with 2000 resamples per
interval that overhead was most of a report's time. The numpy versions give the same floats
(checked against rliable's in the tests; ``benchmarks/stats_speed.py`` times both).

What a resample draws is the *bootstrap unit* (``unit``):

- ``"run"`` (rliable's default): every ``(run, task)`` cell on its own, independently from
  task to task;
- ``"seed"``: whole rows -- row ``k`` is one seed's scores on every task -- with arch's
  ``IIDBootstrap`` / ``IndependentSamplesBootstrap`` (the classes rliable's bootstraps
  extend). Where the tasks pooled are settings run with the same seeds, and a seed's outcome
  carries over from one setting to the next (a seed that fails in one fails in the others),
  the per-cell draw counts each setting's copy of that seed as fresh evidence and its
  interval is too narrow (too wide where a seed's runs offset: good at one setting, bad at
  the other); the per-seed draw keeps a seed's runs together.
"""

from __future__ import annotations

import contextlib
from collections.abc import Callable, Iterator, Mapping, Sequence
from typing import NamedTuple

import numpy as np
from arch.bootstrap import IIDBootstrap, IndependentSamplesBootstrap
from rliable import library as rly
from rliable import metrics as rly_metrics

Statistic = Callable[[np.ndarray], float]

BOOTSTRAP_UNITS = ("run", "seed")


class Estimate(NamedTuple):
    """A point estimate and its confidence interval."""

    point: float
    low: float
    high: float


def interquartile_mean(scores: np.ndarray) -> float:
    """Mean of the middle 50% of all ``scores`` pooled (rliable's ``aggregate_iqm``: a 25%
    trimmed mean, trimming ``floor(n / 4)`` values from each end)."""
    scores = np.asarray(scores, dtype=float)
    if scores.size == 0:
        raise ValueError("interquartile_mean of no values")
    return float(_iqm(scores))


def _iqm(scores: np.ndarray) -> float:
    """rliable's ``aggregate_iqm`` (SciPy's ``trim_mean(scores, 0.25, axis=None)``): the same
    partition of the pooled scores, so the same float; NaN if any score is NaN."""
    pooled = scores.ravel()
    if np.isnan(pooled).any():
        return np.nan
    cut = int(0.25 * pooled.size)
    kept = slice(cut, pooled.size - cut)
    return np.partition(pooled, (kept.start, kept.stop - 1))[kept].mean()


def _probability_of_improvement(x: np.ndarray, y: np.ndarray) -> float:
    """rliable's ``probability_of_improvement``: per task the Mann-Whitney U of X over Y -- the
    pairs (x, y) with x > y, ties counting half -- over the number of pairs, then the mean
    over tasks; NaN if any score is NaN."""
    if np.isnan(x).any() or np.isnan(y).any():
        return np.nan
    pairs_x, pairs_y = x[:, None, :], y[None, :, :]
    wins = (pairs_x > pairs_y).sum(axis=(0, 1)) + 0.5 * (pairs_x == pairs_y).sum(axis=(0, 1))
    return (wins / (x.shape[0] * y.shape[0])).mean()


def optimality_gap(scores: np.ndarray, target: float = 1.0) -> float:
    """How far the scores fall short of ``target`` on average, scores above it counting as
    ``target`` (rliable's ``aggregate_optimality_gap``; lower is better). For success rates,
    ``target=1``: the mean shortfall from always succeeding."""
    scores = np.asarray(scores, dtype=float)
    if scores.size == 0:
        raise ValueError("optimality_gap of no values")
    return float(rly_metrics.aggregate_optimality_gap(scores, gamma=target))


def probability_of_improvement(scores_x: np.ndarray, scores_y: np.ndarray) -> float:
    """P(X > Y): the chance that a run of X scores higher than a run of Y on the same task
    (ties count half), averaged over tasks (rliable's Mann-Whitney based estimate)."""
    x, y = _runs_by_tasks(scores_x, "scores_x"), _runs_by_tasks(scores_y, "scores_y")
    if x.shape[1] != y.shape[1]:
        raise ValueError(f"scores_x has {x.shape[1]} tasks and scores_y {y.shape[1]}; "
                         "allowed: the same tasks")
    return float(_probability_of_improvement(x, y))


def interval_estimate(
    scores: np.ndarray,
    statistic: Statistic = interquartile_mean,
    *,
    resamples: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
    unit: str = "run",
) -> Estimate:
    """``statistic`` of ``scores`` ``(runs, tasks)`` with its percentile bootstrap confidence
    interval: each resample draws as many runs as there are, with replacement, within each
    task (``unit="run"``, rliable's ``get_interval_estimates``) or as many whole rows
    (``unit="seed"``)."""
    scores = _runs_by_tasks(scores, "scores")
    _check_bootstrap(resamples, confidence, unit)

    def func(s):
        return np.array([statistic(s)])

    if unit == "seed":
        bootstrap = IIDBootstrap(scores, seed=seed)
        return _percentile(func(scores), bootstrap, func, resamples, confidence)
    with _seeded_numpy(seed):
        points, intervals = rly.get_interval_estimates(
            {"scores": scores}, func, reps=resamples, confidence_interval_size=confidence,
            method="percentile")
    low, high = intervals["scores"].ravel()
    return Estimate(float(points["scores"][0]), float(low), float(high))


def improvement_estimate(
    scores_x: np.ndarray,
    scores_y: np.ndarray,
    *,
    resamples: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
    unit: str = "run",
) -> Estimate:
    """:func:`probability_of_improvement` of X over Y with its confidence interval, X's and
    Y's runs resampled independently of each other, per cell (``unit="run"``, rliable's
    ``StratifiedIndependentBootstrap``) or per row (``unit="seed"``)."""
    x, y = _runs_by_tasks(scores_x, "scores_x"), _runs_by_tasks(scores_y, "scores_y")
    probability_of_improvement(x, y)  # checks the tasks match
    _check_bootstrap(resamples, confidence, unit)

    def func(a, b):
        return np.array([_probability_of_improvement(a, b)])

    if unit == "seed":
        bootstrap = IndependentSamplesBootstrap(x, y, seed=seed)
        return _percentile(func(x, y), bootstrap, func, resamples, confidence)
    with _seeded_numpy(seed):
        points, intervals = rly.get_interval_estimates(
            {"pair": [x, y]}, func, reps=resamples, confidence_interval_size=confidence,
            method="percentile")
    low, high = intervals["pair"].ravel()
    return Estimate(float(points["pair"][0]), float(low), float(high))


def improvement_change_estimate(
    first: tuple[np.ndarray, np.ndarray],
    last: tuple[np.ndarray, np.ndarray],
    *,
    resamples: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
    unit: str = "run",
) -> Estimate:
    """How much P(X > Y) grows from one set of tasks to another: P on ``last`` minus P on
    ``first`` (each an ``(X, Y)`` pair of ``(runs, tasks)`` scores), with its confidence
    interval, all four resampled independently within their tasks (``unit="run"``); with
    ``unit="seed"`` X's rows are drawn once for both sets of tasks, Y's likewise (row ``k``
    is the same seed in ``first`` and ``last``, so both need as many rows)."""
    pairs = [tuple(_runs_by_tasks(s, name) for s, name in zip(pair, ("X", "Y"), strict=True))
             for pair in (first, last)]
    for x, y in pairs:
        probability_of_improvement(x, y)  # checks the tasks match
    _check_bootstrap(resamples, confidence, unit)

    def change(x0, y0, x1, y1):
        return np.array([_probability_of_improvement(x1, y1)
                         - _probability_of_improvement(x0, y0)])

    if unit == "seed":
        (x0, y0), (x1, y1) = pairs
        for name, a, b in (("X", x0, x1), ("Y", y0, y1)):
            if a.shape[0] != b.shape[0]:
                raise ValueError(f"{name} has {a.shape[0]} runs in first and {b.shape[0]} in "
                                 "last; allowed with unit='seed': the same seeds in both")
        split = x0.shape[1]  # the tasks of ``first``: the same for X and Y

        def joined_change(x, y):
            return change(x[:, :split], y[:, :split], x[:, split:], y[:, split:])

        x, y = np.hstack([x0, x1]), np.hstack([y0, y1])
        bootstrap = IndependentSamplesBootstrap(x, y, seed=seed)
        return _percentile(joined_change(x, y), bootstrap, joined_change, resamples, confidence)
    with _seeded_numpy(seed):
        points, intervals = rly.get_interval_estimates(
            {"change": [*pairs[0], *pairs[1]]}, change, reps=resamples,
            confidence_interval_size=confidence, method="percentile")
    low, high = intervals["change"].ravel()
    return Estimate(float(points["change"][0]), float(low), float(high))


def performance_profiles(
    scores: Mapping[str, np.ndarray],
    thresholds: Sequence[float],
    *,
    resamples: int = 2000,
    confidence: float = 0.95,
    seed: int = 0,
) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Per algorithm, the fraction of its runs (over all tasks) scoring above each threshold
    τ, and the ``(2, len(thresholds))`` lower/upper bounds of its confidence band (rliable's
    ``create_performance_profile``, score distributions)."""
    if not scores:
        raise ValueError("performance_profiles of no algorithms")
    checked = {name: _runs_by_tasks(s, f"scores[{name!r}]") for name, s in scores.items()}
    _check_bootstrap(resamples, confidence)
    with _seeded_numpy(seed):
        profiles, bands = rly.create_performance_profile(
            checked, np.asarray(thresholds, dtype=float), reps=resamples,
            confidence_interval_size=confidence)
    return profiles, bands


def _runs_by_tasks(scores: np.ndarray, name: str) -> np.ndarray:
    scores = np.asarray(scores, dtype=float)
    if scores.ndim == 1:
        scores = scores[:, None]
    if scores.ndim != 2 or 0 in scores.shape:
        raise ValueError(f"{name} must be a non-empty (runs, tasks) array, got shape "
                         f"{np.shape(scores)}")
    return scores


def _check_bootstrap(resamples: int, confidence: float, unit: str = "run") -> None:
    if isinstance(resamples, bool) or not isinstance(resamples, int) or resamples < 1:
        raise ValueError(f"resamples={resamples!r} is invalid; allowed: an int >= 1")
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence={confidence} is invalid; allowed: (0, 1)")
    if unit not in BOOTSTRAP_UNITS:
        raise ValueError(f"unit={unit!r} is invalid; allowed: {', '.join(BOOTSTRAP_UNITS)}")


def _percentile(point: np.ndarray, bootstrap: IIDBootstrap, func: Callable[..., np.ndarray],
                resamples: int, confidence: float) -> Estimate:
    """``point`` with the percentile interval of ``func`` over ``bootstrap``'s resamples --
    what rliable asks of the same arch classes, drawn here from the bootstrap's own seeded
    generator."""
    low, high = bootstrap.conf_int(func, reps=resamples, size=confidence,
                                   method="percentile").ravel()
    return Estimate(float(point[0]), float(low), float(high))


@contextlib.contextmanager
def _seeded_numpy(seed: int) -> Iterator[None]:
    """rliable 1.2's stratified bootstraps draw from numpy's global generator (their
    ``random_state`` argument does not reach the draws): seed it for a reproducible
    interval, and put the caller's state back afterwards."""
    state = np.random.get_state()
    np.random.seed(seed)
    try:
        yield
    finally:
        np.random.set_state(state)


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
