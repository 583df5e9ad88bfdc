"""The results folder: what of a finished run is kept, so that the next session goes on from it.

A suite's run folders (``output_dir``) hold everything a run needs to resume: the checkpoint,
the replay buffer, a population's stacked checkpoint. They are large and live outside git. The
results folder (``results_dir``, e.g. ``results/<suite>``, committed) holds, in the same layout
(one folder per run id, and the suite's ``suite.json``), only what the figures, the tables and
the transfers read:

- a training run: ``config.yaml``, ``metrics.jsonl`` and ``summary.json``;
- a training run that a transfer starts from: its ``networks.pt`` too (its trained networks
  alone, 1-4 MB at 400-300, where the checkpoint with targets, AAC's snapshots and optimiser
  states is 4-16 MB), which is all ``init_from`` and ``aac-rl evaluate`` read
  (:mod:`aac_rl.agents.transfer`), so a re-train or a test read from the results folder is the
  one read from the run folder;
- a test: ``evaluation.json``.

A run is kept as soon as it finishes; ``summary.json`` (``evaluation.json``) is written last, so
a copy cut short is not taken for a finished run. The planner (:mod:`aac_rl.experiments.plan`)
treats a run found only here as finished, and ``aac-rl plot suite_dir=<results_dir>`` draws
from it alone. What is never kept: replay buffers and population checkpoints, so a run found
only here cannot be *extended* to more frames (that needs its buffer); the planner says so.
"""

from __future__ import annotations

import os
import shutil
from pathlib import Path

from aac_rl.experiments.plan import EVALUATION_NAME, Ticket
from aac_rl.train.checkpoint import NETWORKS_FILES
from aac_rl.train.trainer import METRICS_NAME, SUMMARY_NAME

CONFIG_NAME = "config.yaml"


def kept_files(ticket: Ticket, *, with_weights: bool) -> list[str]:
    """The files of ``ticket``'s run that the results folder keeps, the finishing record last."""
    if ticket.job.kind == "test":
        return [EVALUATION_NAME]
    weights = [weights_file(Path(ticket.path))] if with_weights else []
    return [CONFIG_NAME, METRICS_NAME, *weights, SUMMARY_NAME]


def weights_file(run_dir: Path) -> str:
    """What a transfer source keeps of its agent: the file its networks are read from
    (``networks.pt``, or the checkpoint of a run finished before runs wrote one)."""
    return next((n for n in NETWORKS_FILES if (run_dir / n).is_file()), NETWORKS_FILES[-1])


def keep_run(ticket: Ticket, *, with_weights: bool) -> bool:
    """Copy ``ticket``'s finished run into its results folder (``ticket.kept``); False when
    there is nothing new to copy (no results folder, or already kept as it is)."""
    if ticket.kept is None:
        return False
    source, target = Path(ticket.path), Path(ticket.kept)
    names = kept_files(ticket, with_weights=with_weights)
    record = names[-1]
    if not (source / record).is_file():
        return False  # finished in an earlier session: only the results folder has it
    if all((target / n).is_file() for n in names) and _same(source / record, target / record):
        return False
    target.mkdir(parents=True, exist_ok=True)
    (target / record).unlink(missing_ok=True)  # until the copy is complete, it is unfinished
    for name in names:
        tmp = target / f".{name}.tmp"
        shutil.copyfile(source / name, tmp)
        os.replace(tmp, target / name)
    return True


def _same(a: Path, b: Path) -> bool:
    return a.read_bytes() == b.read_bytes()
