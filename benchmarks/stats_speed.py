"""Cost of the report's statistics (rliable): one interval of each kind, as `aac-rl plot` runs
them, on made-up scores of the paper's shape (5 seeds, 3 settings, 9 algorithms).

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

from aac_rl.experiments.report import PROFILE_THRESHOLDS
from aac_rl.experiments.stats import (
    improvement_estimate,
    interval_estimate,
    performance_profiles,
)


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
    cases = {
        f"IQM interval, {seeds} seeds (one table cell)":
            lambda: interval_estimate(finals, resamples=args.resamples),
        f"P(improvement) interval, {seeds} x {settings} vs {seeds} x {settings}":
            lambda: improvement_estimate(x, y, resamples=args.resamples),
        f"performance profiles, {algorithms} algorithms, {len(PROFILE_THRESHOLDS)} thresholds":
            lambda: performance_profiles(profiles, PROFILE_THRESHOLDS, resamples=args.resamples),
    }
    print(f"{args.resamples} resamples, best of {args.rounds} rounds (CPU s)")
    for name, work in cases.items():
        print(f"  {name}: {best_cpu_seconds(work, args.rounds):.3f}")


if __name__ == "__main__":
    main()
