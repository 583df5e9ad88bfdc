"""The entry points of a suite's worker processes: one ticket (a test) or one population of
training runs, in this process.

Top-level functions, so that both ``spawn``-started process pools and Ray can import them. They
never raise for a failed run: the failure comes back as an :class:`Outcome` (one per run), so
that one diverging population does not take the rest of a suite down, and the runs that depend
on it are marked blocked instead of started.
"""

from __future__ import annotations

import math
import shutil
import time
import traceback
from dataclasses import dataclass, field
from pathlib import Path
from typing import Literal

import torch
from omegaconf import OmegaConf

from aac_rl.experiments.plan import Ticket
from aac_rl.experiments.populations import Population, Unit, unit_sources
from aac_rl.train.checkpoint import CHECKPOINT_NAME
from aac_rl.train.config import Experiment
from aac_rl.train.evaluate_checkpoint import evaluate_checkpoint
from aac_rl.train.trainer import train, train_population

Status = Literal["done", "skipped", "failed", "blocked"]


@dataclass(frozen=True)
class Outcome:
    id: str
    status: Status
    seconds: float = 0.0
    metrics: dict[str, float] = field(default_factory=dict)
    """The run's final evaluation (``eval/*``), or the test's metrics."""
    error: str = ""

    @property
    def ok(self) -> bool:
        return self.status in ("done", "skipped")


def run_job(ticket: Ticket, *after: Outcome) -> Outcome:
    """Run ``ticket`` unless a run it depends on (``after``) did not finish.

    ``after`` carries the outcomes of the ticket's dependencies; Ray passes them as resolved
    object references, which is how Ray itself orders the runs of a suite.
    """
    blocked = [o.id for o in after if not o.ok]
    if blocked:
        return Outcome(ticket.id, "blocked", error=f"source run {blocked[0]} did not finish")
    torch.set_num_threads(ticket.threads)
    start = time.perf_counter()
    try:
        cfg = OmegaConf.create(ticket.config_yaml)
        if ticket.job.kind == "test":
            Path(ticket.path).mkdir(parents=True, exist_ok=True)
            result = evaluate_checkpoint(cfg, use_run_env=False)
        else:
            if ticket.state == "new" and Path(ticket.path).exists():
                # Killed or failed before its first checkpoint: start clean, or the new run's
                # evaluations would be appended to the old ones.
                shutil.rmtree(ticket.path)
            result = train(Experiment.from_config(cfg), resume=ticket.state == "resume")
    except Exception:  # noqa: BLE001 - reported per run; the suite goes on with the others
        return Outcome(ticket.id, "failed", time.perf_counter() - start,
                       error=traceback.format_exc())
    return Outcome(ticket.id, "done", time.perf_counter() - start, _final_metrics(result))


def run_unit(unit: Unit, *after: Outcome | list[Outcome]) -> list[Outcome]:
    """Run a ticket or a population unless a run it depends on did not finish; one outcome
    per run. ``after`` holds the outcomes of the units its sources belong to (Ray passes
    them as resolved object references)."""
    if isinstance(unit, Ticket):
        return [run_job(unit, *_flatten(after))]
    sources = unit_sources(unit)
    blocked = [o.id for o in _flatten(after) if o.id in sources and not o.ok]
    if blocked:
        return [Outcome(run_id, "blocked", error=f"source run {blocked[0]} did not finish")
                for run_id in unit.ids]
    return run_population(unit)


def run_population(population: Population) -> list[Outcome]:
    """Train ``population``'s runs as one population (:func:`train_population`)."""
    torch.set_num_threads(population.threads)
    start = time.perf_counter()
    checkpoint = population.path / (population.checkpoint_name or CHECKPOINT_NAME)
    resume = population.state == "resume" and checkpoint.is_file()
    try:
        if not resume:
            for ticket in population.tickets:
                # Killed before its first checkpoint, or resumed in another grouping (no
                # population checkpoint to resume exactly from): start clean, or the new
                # run's evaluations would be appended to the old ones.
                if Path(ticket.path).exists():
                    shutil.rmtree(ticket.path)
        members = [Experiment.from_config(OmegaConf.create(t.config_yaml))
                   for t in population.tickets]
        summaries = train_population(members, population.path, resume=resume,
                                     checkpoint_name=population.checkpoint_name)
    except Exception:  # noqa: BLE001 - reported per run; the suite goes on with the others
        error = traceback.format_exc()
        seconds = time.perf_counter() - start
        return [Outcome(run_id, "failed", seconds, error=error) for run_id in population.ids]
    seconds = time.perf_counter() - start
    return [Outcome(run_id, "done", seconds, _final_metrics(summary))
            for run_id, summary in zip(population.ids, summaries)]


def _final_metrics(result: dict) -> dict[str, float]:
    return {k: float(v) for k, v in result.items()
            if k.startswith("eval/") and isinstance(v, (int, float)) and math.isfinite(v)}


def _flatten(after) -> list[Outcome]:
    flat: list[Outcome] = []
    for item in after:
        flat.extend(item if isinstance(item, list) else [item])
    return flat
