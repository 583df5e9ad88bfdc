"""Cost of the report's statistics: one interval of each kind, as `aac-rl plot` runs them, on
made-up scores of the paper's shape (5 seeds, 3 settings, 9 algorithms), beside the same
interval from rliable alone (its bootstrap with its own SciPy-based statistic), and the ratio.
Both give the same interval (asserted).

Each timing is the best of ``--rounds`` rounds of CPU time of this process (a shared machine's
wall time mostly measures the other processes).

    python benchmarks/stats_speed.py                     # 2000 resamples, the table default
    python benchmarks/stats_speed.py --resamples 500
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np
from rliable import library as rly
from rliable import metrics as rly_metrics

from aac_rl.experiments.report import PROFILE_THRESHOLDS
from aac_rl.experiments.stats import (
    improvement_estimate,
    interval_estimate,
    performance_profiles,
)


def rliable_interval(scores: dict, statistic: Callable, resamples: int) -> tuple[float, float]:
    """rliable's percentile interval of ``statistic``, drawn from numpy's global generator
    seeded as the wrapper seeds it."""
    np.random.seed(0)
    _, intervals = rly.get_interval_estimates(
        scores, lambda *s: np.array([statistic(*s)]), reps=resamples, method="percentile")
    low, high = next(iter(intervals.values())).ravel()
    return float(low), float(high)


def best_cpu_seconds(work: Callable[[], object], rounds: int) -> float:
    times = []
    for _ in range(rounds):
        start = time.process_time()
        work()
        times.append(time.process_time() - start)
    return min(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--resamples", type=int, default=2000)
    parser.add_argument("--rounds", type=int, default=3)
    args = parser.parse_args()
    rng = np.random.default_rng(0)
    seeds, settings, algorithms = 5, 3, 9
    finals = rng.random(seeds)
    x, y = rng.random((seeds, settings)), rng.random((seeds, settings))
    profiles = {f"algo{i}": rng.random((seeds, settings)) for i in range(algorithms)}
    cases = {  # name: (ours, rliable alone)
        f"IQM interval, {seeds} seeds (one table cell)": (
            lambda: interval_estimate(finals, resamples=args.resamples)[1:],
            lambda: rliable_interval({"s": finals[:, None]}, rly_metrics.aggregate_iqm,
                                     args.resamples)),
        f"P(improvement) interval, {seeds} x {settings} vs {seeds} x {settings}": (
            lambda: improvement_estimate(x, y, resamples=args.resamples)[1:],
            lambda: rliable_interval({"p": [x, y]}, rly_metrics.probability_of_improvement,
                                     args.resamples)),
    }
    print(f"{args.resamples} resamples, best of {args.rounds} rounds (CPU s)")
    for name, (ours, alone) in cases.items():
        if tuple(ours()) != alone():
            raise AssertionError(f"{name}: {ours()} here, {alone()} from rliable alone")
        ours_s, alone_s = best_cpu_seconds(ours, args.rounds), best_cpu_seconds(alone, args.rounds)
        print(f"  {name}: {ours_s:.3f} (rliable alone {alone_s:.3f}, {alone_s / ours_s:.0f}x)")
    profiles_s = best_cpu_seconds(
        lambda: performance_profiles(profiles, PROFILE_THRESHOLDS, resamples=args.resamples),
        args.rounds)
    print(f"  performance profiles, {algorithms} algorithms, {len(PROFILE_THRESHOLDS)} "
          f"thresholds (rliable's own): {profiles_s:.3f}")


if __name__ == "__main__":
    main()
