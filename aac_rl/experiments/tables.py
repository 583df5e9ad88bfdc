"""The results table: one row per algorithm (and transfer mode), as markdown.

Columns, over the seeds of a row:

- final success rate and return: each seed's mean over its last ``final_window`` evaluations,
  then mean ± std over seeds;
- frames to reach the success threshold (sample efficiency): mean ± std over the seeds that
  reach it, with how many did;
- frames to settle at it: from which evaluation on the seed stays at or above it to the end
  (sample efficiency without the luck of an early evaluation);
- spread of the return over the last evaluations (stability): the std of all last-window
  returns of all seeds together, so a run that oscillates and seeds that disagree both widen it;
- drops (stability): evaluations below the success threshold after a seed first reached it,
  summed over seeds, and how many seeds had any — a policy that learnt the task and lost it;
- interquartile mean over seeds of the final return and success rate, each with its
  percentile bootstrap confidence interval over seeds (rliable,
  :func:`~aac_rl.experiments.stats.interval_estimate`; ``bootstrap_unit`` says what a resample
  draws).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aac_rl.experiments.results import Curves
from aac_rl.experiments.stats import (
    BOOTSTRAP_UNITS,
    Estimate,
    drops_after_threshold,
    frames_to_settle,
    frames_to_threshold,
    improvement_estimate,
    interval_estimate,
    last_window,
    optimality_gap,
)

SUCCESS = "eval/success_rate"
RETURN = "eval/mean_return"


@dataclass(frozen=True)
class TableOptions:
    success_threshold: float = 0.8
    """Success rate that counts as "solved" for the sample-efficiency column."""
    final_window: int = 5
    """Last evaluations per seed that make up its final score."""
    bootstrap_resamples: int = 2000
    confidence: float = 0.95
    seed: int = 0
    """Seed of the bootstrap, so the table is reproducible."""
    bootstrap_unit: str = "run"
    """What a bootstrap resample draws (:mod:`aac_rl.experiments.stats`): ``"run"``, each
    run of each setting on its own (rliable's stratified bootstrap), or ``"seed"``, a seed's
    runs in all the settings pooled together -- the interval to trust where outcomes follow
    the seed across settings."""

    def __post_init__(self) -> None:
        if not 0.0 < self.success_threshold <= 1.0:
            raise ValueError(f"success_threshold={self.success_threshold!r} is invalid; "
                             "allowed: (0, 1]")
        for name in ("final_window", "bootstrap_resamples"):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, int) or value < 1:
                raise ValueError(f"{name}={value!r} is invalid; allowed: an int >= 1")
        if not 0.0 < self.confidence < 1.0:
            raise ValueError(f"confidence={self.confidence!r} is invalid; allowed: (0, 1)")
        if self.bootstrap_unit not in BOOTSTRAP_UNITS:
            raise ValueError(f"bootstrap_unit={self.bootstrap_unit!r} is invalid; allowed: "
                             f"{', '.join(BOOTSTRAP_UNITS)}")

    @property
    def bootstrap_text(self) -> str:
        """What the intervals resample, for the reports' legends."""
        return ("seeds, each with its runs in every setting pooled (arch)"
                if self.bootstrap_unit == "seed" else "runs within each setting (rliable's "
                "stratified bootstrap)")

    @property
    def bootstrap(self) -> dict:
        """The keyword arguments of the :mod:`~aac_rl.experiments.stats` intervals."""
        return dict(resamples=self.bootstrap_resamples, confidence=self.confidence,
                    seed=self.seed, unit=self.bootstrap_unit)


def columns(options: TableOptions) -> list[str]:
    level = f"{100 * options.confidence:g}%"
    return [
        "run", "seeds", "frames", "final success", "final return",
        f"frames to {100 * options.success_threshold:g}% success",
        f"settled at {100 * options.success_threshold:g}% (frames)",
        f"drops below {100 * options.success_threshold:g}% (seeds)",
        "return spread (last evals)", f"IQM return [{level} CI]", f"IQM success [{level} CI]",
    ]


def table_row(label: str, curves: Curves, options: TableOptions, *, efficiency: bool = True
              ) -> list[str]:
    """The row of one group of runs; ``efficiency=False`` for a test (no learning curve)."""
    success = last_window(curves[SUCCESS], options.final_window)
    returns = last_window(curves[RETURN], options.final_window)
    seeds = len(curves.seeds)
    if efficiency:
        threshold = options.success_threshold
        to_threshold = _frames(frames_to_threshold(curves.frames, curves[SUCCESS], threshold),
                               "not reached")
        settled = _frames(frames_to_settle(curves.frames, curves[SUCCESS], threshold),
                          "not settled")
        drops = drops_after_threshold(curves[SUCCESS], options.success_threshold)
        dropped = f"{drops.sum()} ({np.count_nonzero(drops)}/{seeds})"
    else:
        to_threshold = settled = dropped = "n/a (test)"
    finished = "" if curves.finished == seeds else f" ({curves.finished} finished)"
    return [
        label,
        f"{seeds}{finished}",
        f"{curves.frames[-1]:.0f}",
        _mean_std(success.mean(axis=1), ".2f"),
        _mean_std(returns.mean(axis=1), ".2f"),
        to_threshold,
        settled,
        dropped,
        f"{returns.std():.2f}",
        _iqm(returns.mean(axis=1), options),
        _iqm(success.mean(axis=1), options),
    ]


def final_scores(curves: Curves, metric: str, options: TableOptions) -> np.ndarray:
    """Each seed's mean over its last ``final_window`` evaluations of ``metric``: (seeds,)."""
    return last_window(curves[metric], options.final_window).mean(axis=1)


def aggregate_columns(options: TableOptions, baseline: str) -> list[str]:
    level = f"{100 * options.confidence:g}%"
    return ["run", "seeds x settings", "frames", f"IQM success [{level} CI]",
            f"optimality gap [{level} CI]", f"P(better than {baseline}) [{level} CI]"]


def aggregate_rows(curves: Mapping[str, Sequence[Curves]], options: TableOptions, baseline: str
                   ) -> list[list[str]]:
    """One row per algorithm over several settings (its ``Curves``, one per setting, in the
    same order for every algorithm): the final success rates as a (seeds, settings) score
    matrix on the seeds all its settings have, summarised by rliable's statistics with
    bootstrap intervals (``options.bootstrap_unit``)."""
    matrices = {name: success_matrix(per_setting, options) for name, per_setting in curves.items()}
    rows = []
    for name, scores in matrices.items():
        frames = min(c.frames[-1] for c in curves[name])
        gap = interval_estimate(scores, optimality_gap, **options.bootstrap)
        improvement = "(baseline)" if name == baseline else format_estimate(
            improvement_estimate(scores, matrices[baseline], **options.bootstrap))
        rows.append([name, f"{scores.shape[0]} x {scores.shape[1]}", f"{frames:.0f}",
                     _iqm(scores, options), format_estimate(gap), improvement])
    return rows


def success_matrix(per_setting: Sequence[Curves], options: TableOptions) -> np.ndarray:
    """The (seeds, settings) matrix of final success rates, rliable's (runs, tasks) layout."""
    return seed_matrix([final_scores(c, SUCCESS, options) for c in per_setting],
                       [c.seeds for c in per_setting])


def seed_matrix(scores: Sequence[np.ndarray], seeds: Sequence[Sequence[int]]) -> np.ndarray:
    """Per-seed scores of several settings (``scores[i][j]``: seed ``seeds[i][j]`` in setting
    ``i``) as a ``(seeds, settings)`` matrix on the seeds every setting has, in seed order:
    row ``k`` is one seed in every column, the row that ``bootstrap_unit="seed"`` draws."""
    common = sorted(set.intersection(*(set(s) for s in seeds)))
    if not common:
        raise ValueError(f"the settings share no seed (seeds: {[list(s) for s in seeds]})")
    return np.stack([np.asarray(column)[[list(ids).index(seed) for seed in common]]
                     for column, ids in zip(scores, seeds, strict=True)], axis=1)


def markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join("---" for _ in header) + "|"]
    lines += ["| " + " | ".join(row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def _frames(per_seed: np.ndarray, missing: str) -> str:
    """Frame counts of the seeds that have one (NaN: none), as mean ± std (k/seeds)."""
    hits = per_seed[~np.isnan(per_seed)]
    if not hits.size:
        return f"{missing} (0/{per_seed.size})"
    return f"{_mean_std(hits, '.0f')} ({hits.size}/{per_seed.size})"


def _mean_std(values: np.ndarray, fmt: str) -> str:
    return f"{np.mean(values):{fmt}} ± {np.std(values):{fmt}}"


def _iqm(scores: np.ndarray, options: TableOptions) -> str:
    """IQM of final scores, one per seed (and setting), with its bootstrap CI."""
    return format_estimate(interval_estimate(scores, **options.bootstrap))


def format_estimate(estimate: Estimate) -> str:
    return f"{estimate.point:.2f} [{estimate.low:.2f}, {estimate.high:.2f}]"
