"""A suite spec expanded into its runs, each with a deterministic folder.

The folder of a run is a function of what the run is, not of when or where it was started:
``train/<algorithm>/<task>_<setting>/seed<k>`` for learning curves (and the transfers' source
runs, which are the same runs), ``scratch/<algorithm>/<task>_<setting>/seed<k>`` for the
from-scratch baselines of the transfer targets, and
``transfer/<transfer>/<algorithm>/{test,retrain}/seed<k>`` for the transferred policies. So a
re-run of a suite finds every run it already did, two transfers with the same target share one
baseline, and a suite with both learning curves and transfers trains each source once.

A from-scratch baseline on a target the suite also draws learning curves on is not run at all:
it is the first ``transfer_frames`` frames of those curves' runs (:func:`runs_of`). Nothing the
trainer does before a frame depends on the run's total, so a run trained for more frames passes
through the very run a shorter one is (``tests/train/test_trainer.py`` checks it bit for bit);
that halves the training runs of a transfer to a target with learning curves.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from aac_rl.experiments.spec import Condition, SuiteSpec, override_key

JobKind = Literal["train", "scratch", "retrain", "test"]
"""A learning curve (or transfer source), and the three ways to a transfer target: the source
policy re-trained, tested as is, or a policy learnt there from scratch."""


@dataclass(frozen=True)
class Job:
    """One run of a suite, before any config is composed."""

    id: str
    """The run's folder relative to the suite's output folder."""
    kind: JobKind
    algorithm: str
    condition: Condition
    """The env the run trains or is tested on (a transfer's target for transfer jobs)."""
    seed: int
    frames: int
    """Frames trained (a from-scratch baseline read from a learning curve: the frames read);
    0 for a test."""
    overrides: tuple[str, ...]
    """``aac-rl train`` overrides (without the folders, which are known only at plan time);
    for a test, the ``env.*`` overrides its env shares with the training runs."""
    source: str | None = None
    """Id of the run whose policy this job starts from (re-train, test)."""
    transfer: str | None = None


def expand(spec: SuiteSpec) -> list[Job]:
    """All runs of ``spec``, every run after the run it depends on, without duplicates."""
    jobs: dict[str, Job] = {}

    def add(job: Job) -> None:
        jobs.setdefault(job.id, job)

    for algorithm, algo_overrides in spec.algorithms.items():
        for condition in spec.curves:
            for seed in spec.seeds:
                add(_training(spec, "train", algorithm, algo_overrides, condition, seed,
                              spec.frames))
    for transfer in spec.transfers:
        for algorithm in transfer.algorithms or tuple(spec.algorithms):
            algo_overrides = spec.algorithms[algorithm]
            for seed in spec.seeds:
                source = _training(spec, "train", algorithm, algo_overrides, transfer.source,
                                   seed, spec.frames)
                add(source)
                base = f"transfer/{transfer.name}/{algorithm}"
                env_overrides = tuple(o for o in spec.overrides
                                      if override_key(o).startswith("env."))
                if "test" in spec.transfer_modes:
                    add(Job(id=f"{base}/test/seed{seed}", kind="test", algorithm=algorithm,
                            condition=transfer.target, seed=seed, frames=0,
                            overrides=env_overrides, source=source.id, transfer=transfer.name))
                if "retrain" in spec.transfer_modes:
                    retrain = _training(spec, "retrain", algorithm, algo_overrides,
                                        transfer.target, seed, spec.transfer_frames)
                    add(dataclasses.replace(
                        retrain, id=f"{base}/retrain/seed{seed}", source=source.id,
                        transfer=transfer.name,
                        overrides=(*retrain.overrides, *transfer.retrain_overrides)))
                    if not _curves_are_baseline(spec, transfer.target):
                        add(_training(spec, "scratch", algorithm, algo_overrides,
                                      transfer.target, seed, spec.transfer_frames))
    return list(jobs.values())


def runs_of(jobs: Sequence[Job], spec: SuiteSpec, kind: JobKind, algorithm: str,
            condition: Condition, transfer: str | None = None) -> list[Job]:
    """The runs of one group of curves: ``algorithm``'s ``kind`` runs on ``condition`` (of
    ``transfer``, for tests and re-trains). A from-scratch baseline on a learning curve's
    condition is that curve's runs, each as a job of ``transfer_frames`` frames."""
    if kind == "scratch" and _curves_are_baseline(spec, condition):
        return [dataclasses.replace(job, kind="scratch", frames=spec.transfer_frames)
                for job in runs_of(jobs, spec, "train", algorithm, condition)]
    return [j for j in jobs
            if (j.kind, j.algorithm, j.condition, j.transfer) == (kind, algorithm, condition,
                                                                   transfer)]


def _curves_are_baseline(spec: SuiteSpec, target: Condition) -> bool:
    """Whether the learning curves on ``target`` pass through the from-scratch baseline there."""
    return target in spec.curves and spec.frames >= spec.transfer_frames


def _training(spec: SuiteSpec, kind: JobKind, algorithm: str, algo_overrides: tuple[str, ...],
              condition: Condition, seed: int, frames: int) -> Job:
    overrides = (
        *algo_overrides,
        f"env={condition.task}",
        f"setting={condition.setting}",
        f"seed={seed}",
        f"total_frames={frames}",
        *spec.overrides,
    )
    return Job(id=f"{kind}/{algorithm}/{condition.label}/seed{seed}", kind=kind,
               algorithm=algorithm, condition=condition, seed=seed, frames=frames,
               overrides=overrides)
