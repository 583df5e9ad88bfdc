"""The entry point of a suite's worker processes: one ticket, one run, in this process.

A top-level function, so that both ``spawn``-started process pools and Ray can import it. It
never raises for a failed run: the failure comes back as an :class:`Outcome`, so that one
diverging run does not take the rest of a suite down, and the runs that depend on it are marked
blocked instead of started.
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
from aac_rl.train.config import Experiment
from aac_rl.train.evaluate_checkpoint import evaluate_checkpoint
from aac_rl.train.trainer import train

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
    metrics = {k: float(v) for k, v in result.items()
               if k.startswith("eval/") and isinstance(v, (int, float)) and math.isfinite(v)}
    return Outcome(ticket.id, "done", time.perf_counter() - start, metrics)
