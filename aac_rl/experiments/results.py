"""Reading a suite's runs back: learning curves from ``metrics.jsonl``, tests from their JSON.

Runs still in progress are welcome (``aac-rl plot`` can watch a running suite): the seeds of a
group are cut to the evaluations they all have, and runs without any evaluation yet are left
out, so a curve always averages the same seeds at every point.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from aac_rl.experiments.grid import Job
from aac_rl.experiments.plan import EVALUATION_NAME, SUMMARY_NAME
from aac_rl.train.trainer import METRICS_NAME


@dataclass(frozen=True)
class Curves:
    """The evaluations of one group of runs (same algorithm, env and kind) over seeds."""

    frames: np.ndarray
    """(evaluations,) frames at which every seed was evaluated."""
    values: dict[str, np.ndarray]
    """metric -> (seeds, evaluations)."""
    seeds: tuple[int, ...]
    finished: int
    """How many of the seeds' runs have finished (the others are cut at their last eval)."""

    def __getitem__(self, metric: str) -> np.ndarray:
        if metric not in self.values:
            raise KeyError(f"metric {metric!r} not logged; logged: {sorted(self.values)}")
        return self.values[metric]


def load_curves(suite_dir: Path, jobs: Sequence[Job], metrics: Sequence[str], *,
                max_frames: int | None = None) -> Curves | None:
    """The curves of ``jobs`` (training runs of one group); None while none has evaluated.
    Each run is read up to its job's frames (a from-scratch baseline read from a longer
    learning curve: its first ``transfer_frames``), and with ``max_frames`` up to that; a run
    that got there counts as finished."""
    runs = []
    for job in jobs:
        path = Path(suite_dir) / job.id / METRICS_NAME
        rows = [json.loads(line) for line in path.read_text().splitlines()] if path.exists() else []
        limit = job.frames if max_frames is None else min(job.frames, max_frames)
        finished = ((Path(suite_dir) / job.id / SUMMARY_NAME).is_file()
                    or any(row["frames"] >= limit for row in rows))
        rows = [row for row in rows if row["frames"] <= limit]
        if rows:
            runs.append((job, rows, finished))
    if not runs:
        return None
    length = min(len(rows) for _, rows, _ in runs)
    frames = np.array([row["frames"] for row in runs[0][1][:length]], dtype=float)
    for job, rows, _ in runs:
        if [row["frames"] for row in rows[:length]] != frames.tolist():
            raise ValueError(f"{job.id}: evaluated at other frames than {runs[0][0].id}; "
                             "runs of one group must share eval_every")
    values = {m: np.array([[row.get(m, np.nan) for row in rows[:length]] for _, rows, _ in runs],
                          dtype=float)
              for m in metrics}
    return Curves(frames=frames, values=values, seeds=tuple(job.seed for job, _, _ in runs),
                  finished=sum(done for _, _, done in runs))


def load_tests(suite_dir: Path, jobs: Sequence[Job], metrics: Sequence[str]) -> Curves | None:
    """The metrics of test jobs as one-evaluation curves (frames = [0]); None before any ran."""
    found = []
    for job in jobs:
        path = Path(suite_dir) / job.id / EVALUATION_NAME
        if path.is_file():
            found.append((job, json.loads(path.read_text())))
    if not found:
        return None
    values = {m: np.array([[result.get(m, np.nan)] for _, result in found], dtype=float)
              for m in metrics}
    return Curves(frames=np.zeros(1), values=values, seeds=tuple(j.seed for j, _ in found),
                  finished=len(found))
