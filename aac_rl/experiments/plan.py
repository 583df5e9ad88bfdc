"""From the expanded grid to runnable tickets: every config composed, every folder inspected.

Composing each run's config through the trainer's own ``load_config`` and validating it with
``Experiment.from_config`` before the first run starts means that a bad key or value anywhere in
a suite fails at once, naming the run. The state of each run is read from its folder:
``summary.json`` means finished (skipped), ``checkpoint.pt`` means interrupted (resumed), and
anything else starts afresh. A folder whose saved config differs from the one composed now is an
error, not a silent skip: it holds the result of a different experiment. The one difference
allowed is a larger frame budget: a finished run is then *extended* from its last checkpoint,
so a suite can be run at 5e4 frames first and at 1e5 later without redoing the first half. A
transfer built on a source that has since been extended is an error too: it tested or re-trained
the shorter-trained policy.

With a results folder (:mod:`aac_rl.experiments.archive`), a run whose folder is gone but whose
small artefacts were kept there is finished too (checked against the config kept with it), and
the transfers built on it read its kept policy. Such a run cannot be extended: its replay buffer
was not kept, so asking it for more frames is an error that says what to do.
"""

from __future__ import annotations

import json
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from hydra.errors import HydraException
from omegaconf import DictConfig, OmegaConf

from aac_rl.experiments.grid import Job, expand
from aac_rl.experiments.spec import SuiteSpec, override_key
from aac_rl.train.checkpoint import CHECKPOINT_NAME, NETWORKS_FILES, NETWORKS_NAME
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.trainer import EVAL_SEED_OFFSET, SOURCE_FRAMES_KEY, SUMMARY_NAME

RunState = Literal["new", "resume", "done"]

EVALUATION_NAME = "evaluation.json"
"""What a test job writes (the metrics of ``aac-rl evaluate``)."""
_RUN_SPECIFIC_KEYS = ("output_dir", "init_from", "resume", "progress")
"""Saved-config keys that name folders or the console rather than the experiment."""
_PER_RUN_KEYS = frozenset(
    {"seed", "total_frames", "output_dir", "init_from", "progress", "checkpoint", "episodes",
     "output"}
)
"""Plain values that differ between the runs of one group: merged into a config composed once
per group, because a Hydra compose costs ~0.15 s and the paper's grid has 405 runs."""


@dataclass(frozen=True)
class Ticket:
    """A job ready to run in any process: its composed config travels as YAML."""

    job: Job
    path: str
    """The run folder."""
    config_yaml: str
    """The run's config as the trainer saves it (``Experiment.to_config``), or the composed
    ``evaluate`` config of a test."""
    state: RunState
    work: int
    """Environment steps the job simulates (frames, or episodes x steps for a test): the unit
    of the suite's progress bar."""
    threads: int = 1
    kept: str | None = None
    """The run's folder in the results folder; None without a results folder."""
    weights: str = ""
    """The folder whose ``networks.pt`` holds the run's trained networks, for the transfers built
    on it: the run folder, or the results folder when only that one has the finished run."""

    @property
    def id(self) -> str:
        return self.job.id


def plan(spec: SuiteSpec, suite_dir: Path, *, threads: int = 1,
         results_dir: Path | None = None) -> list[Ticket]:
    """Compose and validate every run of ``spec`` under ``suite_dir``; read each run's state
    there, or in ``results_dir`` for the runs kept there and gone from ``suite_dir``."""
    tickets: dict[str, Ticket] = {}
    compose = _Composer()
    for job in expand(spec):
        path = suite_dir / job.id
        kept = None if results_dir is None else Path(results_dir) / job.id
        if job.kind == "test":
            source = tickets[job.source]
            trained = OmegaConf.create(source.config_yaml)
            episodes = trained.eval_episodes
            cfg = compose("evaluate", job, [
                f"checkpoint={source.weights}",
                f"env={job.condition.task}",
                f"setting={job.condition.setting}",
                f"episodes={episodes}",
                # The trainer's evaluation seed: the test meets the same episodes as the
                # re-trained run's evaluations, so the two curves are paired.
                f"seed={job.seed + EVAL_SEED_OFFSET}",
                f"output={path / EVALUATION_NAME}",
                *job.overrides,
            ])
            record = _finished_folder(path, kept, EVALUATION_NAME)
            state: RunState = "done" if record is not None else "new"
            work = episodes * cfg.env.episode_steps
        else:
            folders = [f"output_dir={path}", "progress=false"]
            if job.source is not None:
                folders.append(f"init_from={tickets[job.source].weights}")
            cfg = _validated(compose("train", job, [*job.overrides, *folders]), job)
            started = (path / SUMMARY_NAME).is_file() or (path / CHECKPOINT_NAME).is_file()
            record = path if started else _finished_folder(path, kept, SUMMARY_NAME)
            _check_same_experiment(record or path, cfg, job)
            state = _train_state(record or path, job, kept_only=record not in (None, path))
            work = job.frames
        if job.source is not None and state != "done":
            _check_source_weights(job, tickets[job.source])
        if state == "done" and job.source is not None:
            _check_built_on_final_source(record, job, tickets[job.source])
        tickets[job.id] = Ticket(job=job, path=str(path), state=state, work=work,
                                 config_yaml=OmegaConf.to_yaml(cfg, resolve=True), threads=threads,
                                 kept=None if kept is None else str(kept),
                                 weights=str(record if record is not None else path))
    return list(tickets.values())


def _finished_folder(path: Path, kept: Path | None, record: str) -> Path | None:
    """Where the run's finishing ``record`` is: its run folder, else its results folder."""
    for folder in (path, kept):
        if folder is not None and (folder / record).is_file():
            return folder
    return None


def _check_source_weights(job: Job, source: Ticket) -> None:
    """A transfer still to run needs the trained networks of a source kept in the results
    folder only (kept without them when no transfer started from it at the time)."""
    kept_only = source.state == "done" and source.weights == source.kept
    weights = Path(source.weights)
    if kept_only and not any((weights / n).is_file() for n in NETWORKS_FILES):
        raise ValueError(
            f"run {job.id}: its source {source.id} finished, but {source.weights} has no "
            f"{NETWORKS_NAME} to start from (it was kept when no transfer needed it); "
            f"delete {source.weights} to train the source again"
        )


class _Composer:
    """``load_config`` with the per-run values merged into one composition per group."""

    def __init__(self) -> None:
        self._groups: dict[tuple[str, ...], DictConfig] = {}

    def __call__(self, name: str, job: Job, overrides: list[str]) -> DictConfig:
        shared = tuple(o for o in overrides if override_key(o) not in _PER_RUN_KEYS)
        per_run = [o for o in overrides if override_key(o) in _PER_RUN_KEYS]
        key = (name, *shared)
        if key not in self._groups:
            try:
                self._groups[key] = load_config(name, list(shared))
            except HydraException as error:
                raise ValueError(f"run {job.id}: {error}") from error
        return OmegaConf.merge(self._groups[key], OmegaConf.from_dotlist(per_run))


def _validated(cfg: DictConfig, job: Job) -> DictConfig:
    """The config as the trainer itself writes it (``Experiment.to_config``), validated."""
    try:
        return Experiment.from_config(cfg).to_config()
    except ValueError as error:
        raise ValueError(f"run {job.id}: {error}") from error


def _train_state(path: Path, job: Job, *, kept_only: bool) -> RunState:
    """``path``: the run folder, or (``kept_only``) the results folder when only that one has
    the finished run."""
    checkpointed = (path / CHECKPOINT_NAME).is_file() and not kept_only
    if (path / SUMMARY_NAME).is_file():
        trained = json.loads((path / SUMMARY_NAME).read_text()).get("frames", job.frames)
        if trained >= job.frames:
            return "done"
        if kept_only:
            raise ValueError(
                f"run {job.id}: finished at {trained} frames and is now asked for {job.frames}, "
                f"but only its results folder {path} is left, without the replay buffer an "
                f"extension resumes from; run the suite with frames={trained}, or delete "
                f"{path} to train it again for {job.frames} frames"
            )
        if not checkpointed:
            raise ValueError(f"run {job.id}: finished at {trained} frames and is now asked for "
                             f"{job.frames}, but {path} has no checkpoint to extend it from "
                             "(deleted by keep_checkpoints=false?); delete the folder to train "
                             f"it again for {job.frames} frames")
    return "resume" if checkpointed else "new"


def _check_built_on_final_source(path: Path, job: Job, source: Ticket) -> None:
    """A finished test or re-train must have started from the policy its source ends with."""
    record = path / (EVALUATION_NAME if job.kind == "test" else SUMMARY_NAME)
    built_on = json.loads(record.read_text()).get(SOURCE_FRAMES_KEY)
    if built_on is not None and built_on != source.job.frames:
        raise ValueError(
            f"run {job.id}: was built on {source.id} after {built_on} frames, but that run now "
            f"trains for {source.job.frames}; delete {path} to redo it from the final policy"
        )


def _check_same_experiment(path: Path, cfg: DictConfig, job: Job) -> None:
    saved_path = path / "config.yaml"
    if not saved_path.is_file():
        return
    saved = _experiment_keys(OmegaConf.to_container(_validated(OmegaConf.load(saved_path), job)))
    wanted = _experiment_keys(OmegaConf.to_container(cfg))
    if saved.get("total_frames", 0) > wanted["total_frames"]:
        raise ValueError(
            f"run {job.id}: {path} was trained for total_frames={saved['total_frames']}, more "
            f"than the {wanted['total_frames']} asked now; a suite extends runs, it does not "
            "shorten them (give the suite another output_dir and results_dir)"
        )
    saved["total_frames"] = wanted["total_frames"]  # a larger budget extends the run
    differing = sorted(k for k in saved.keys() | wanted.keys() if saved.get(k) != wanted.get(k))
    if differing:
        shown = ", ".join(f"{k}: {saved.get(k)!r} -> {wanted.get(k)!r}" for k in differing[:5])
        raise ValueError(
            f"run {job.id}: {saved_path} was written for a different experiment ({shown}); "
            "delete that run folder or give the suite another output_dir and results_dir"
        )


def _experiment_keys(config: Mapping[str, Any], prefix: str = "") -> dict[str, Any]:
    """The config flattened to dotted keys, without the run-specific ones."""
    flat: dict[str, Any] = {}
    for key, value in config.items():
        name = f"{prefix}{key}"
        if isinstance(value, Mapping):
            flat.update(_experiment_keys(value, f"{name}."))
        elif name not in _RUN_SPECIFIC_KEYS:
            flat[name] = value
    return flat
