"""Checkpoints that survive a kill at any moment.

A run folder holds ``checkpoint.pt`` (agent, counters, RNG states, logger state) and, when the
replay buffer is saved, a ``buffer-<frames>/`` folder named by the checkpoint that owns it
(``buffer-<checkpoint>-<frames>/`` beside a population's own checkpoint). A
population of several runs keeps the same content for all its members, stacked, in
``population.pt`` beside its members' folders; each member's ``checkpoint.pt`` then holds that
member alone (a population of one, without the buffer).
A finished run also holds ``networks.pt``: its trained networks alone and the frames they
were trained for, what a transfer (``init_from``) and ``aac-rl evaluate`` read
(:mod:`aac_rl.agents.transfer`); a results folder keeps it in place of the checkpoint.
Everything is written beside its final name and moved into place with an atomic rename, the
checkpoint last; older buffer folders are deleted only after that. So whatever instant a run is
killed at, the folder holds one complete, consistent checkpoint.
"""

from __future__ import annotations

import os
import random
import re
import shutil
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import torch
from torchrl.data import ReplayBuffer

CHECKPOINT_NAME = "checkpoint.pt"
POPULATION_CHECKPOINT_NAME = "population.pt"
NETWORKS_NAME = "networks.pt"
NETWORKS_FILES = (NETWORKS_NAME, CHECKPOINT_NAME)
"""Where a run folder's trained networks are read from, in order: a finished run's
``networks.pt``, else its checkpoint (a run still training, or one finished before runs wrote
``networks.pt``)."""


@dataclass
class Progress:
    """The trainer's counters."""

    frames: int = 0
    updates: int = 0
    segments: int = 0
    next_eval: int = 0
    seconds: dict[str, float] = field(default_factory=dict)
    """Wall seconds per phase (collect, update, ...), summed over every process that worked
    on the run, so a resumed or extended run reports its whole cost."""
    learning: list[dict[str, list[float]]] = field(default_factory=list)
    """Per member: ``train/*`` metric -> [sum, count] over the batches since the last
    evaluation; the means join that evaluation's row of the member's ``metrics.jsonl``."""


def checkpoint_path(path: str | os.PathLike) -> Path:
    """Accept a run folder or a checkpoint file."""
    path = Path(path)
    resolved = path / CHECKPOINT_NAME if path.is_dir() else path
    if not resolved.is_file():
        raise FileNotFoundError(f"no checkpoint at {resolved}")
    return resolved


def save_checkpoint(
    run_dir: Path,
    *,
    agent_state: dict[str, Any],
    progress: Progress,
    logger_states: list[dict[str, Any] | None],
    replay_buffer: ReplayBuffer | None,
    name: str = CHECKPOINT_NAME,
) -> Path:
    """Write ``name`` into ``run_dir`` atomically; ``logger_states`` holds one per member."""
    prefix = _buffer_prefix(name)
    buffer_dir = None
    if replay_buffer is not None:
        buffer_dir = f"{prefix}-{progress.frames}"
        _replace_dir(run_dir / buffer_dir, replay_buffer.dumps)
    state = {
        "agent": agent_state,
        "progress": vars(progress).copy(),
        "rng": _rng_state(),
        "loggers": logger_states,
        "buffer_dir": buffer_dir,
    }
    target = run_dir / name
    tmp = target.with_suffix(".tmp")
    torch.save(state, tmp)
    os.replace(tmp, target)
    for stale in _buffer_dirs(run_dir, name):
        if stale.name != buffer_dir:
            shutil.rmtree(stale, ignore_errors=True)
    return target


def delete_checkpoint(run_dir: Path, name: str = CHECKPOINT_NAME) -> None:
    """Delete the checkpoint ``name`` of ``run_dir`` and the replay buffers saved with it: a
    finished run's resume state, which only resuming or extending the run reads (its results
    and ``networks.pt`` stay). The checkpoint goes first, so a deletion cut short never
    leaves a checkpoint whose buffer is gone. Nothing to delete is not an error."""
    (run_dir / name).unlink(missing_ok=True)
    for buffer_dir in _buffer_dirs(run_dir, name):
        shutil.rmtree(buffer_dir, ignore_errors=True)


def load_checkpoint(path: str | os.PathLike) -> dict[str, Any]:
    # On the CPU whatever device trained it: a GPU run is evaluated anywhere, and resuming
    # copies every tensor onto the agent's own device.
    state = torch.load(checkpoint_path(path), weights_only=False, map_location="cpu")
    if "loggers" not in state:
        raise ValueError(
            f"{checkpoint_path(path)} was written before runs were trained as populations "
            "(its networks are not stacked along a run dimension); retrain it with this version"
        )
    return state


def save_networks(run_dir: Path, networks: dict[str, Any], frames: int) -> Path:
    """Write a run's trained ``networks`` (an agent's ``networks_of``) and their ``frames``."""
    target = run_dir / NETWORKS_NAME
    tmp = target.with_suffix(".tmp")
    torch.save({"networks": networks, "frames": frames}, tmp)
    os.replace(tmp, target)
    return target


def networks_path(path: str | os.PathLike) -> Path:
    """The file a run's trained networks are read from: ``path`` itself if a file, else the
    first of :data:`NETWORKS_FILES` in the folder."""
    path = Path(path)
    if path.is_file():
        return path
    for name in NETWORKS_FILES:
        if (path / name).is_file():
            return path / name
    raise FileNotFoundError(f"no {' or '.join(NETWORKS_FILES)} in {path}")


def load_networks(path: str | os.PathLike, networks_of: Callable[[dict[str, Any]], dict[str, Any]]
                  ) -> tuple[dict[str, Any], int, Path]:
    """A run's trained networks, the frames they were trained for and the file read
    (:func:`networks_path`); a checkpoint's are picked out of its agent by ``networks_of``."""
    path = networks_path(path)
    if path.name == NETWORKS_NAME:
        saved = torch.load(path, weights_only=True, map_location="cpu")
        return saved["networks"], saved["frames"], path
    state = load_checkpoint(path)
    return networks_of(state["agent"]), state["progress"]["frames"], path


def restore_replay_buffer(
    run_dir: Path, state: dict[str, Any], replay_buffer: ReplayBuffer
) -> bool:
    """Load the buffer saved with ``state``; False when the checkpoint has none."""
    if state.get("buffer_dir") is None:
        return False
    replay_buffer.loads(run_dir / state["buffer_dir"])
    return True


def restore_rng(state: dict[str, Any]) -> None:
    rng = state["rng"]
    torch.set_rng_state(rng["torch"])
    if rng.get("cuda") and torch.cuda.is_available():
        torch.cuda.set_rng_state_all(rng["cuda"])
    np.random.set_state(rng["numpy"])
    random.setstate(rng["python"])


def _rng_state() -> dict[str, Any]:
    return {
        "torch": torch.get_rng_state(),
        # the learner's draws (target smoothing, replay indices) on a GPU come from its own
        "cuda": torch.cuda.get_rng_state_all() if torch.cuda.is_initialized() else None,
        "numpy": np.random.get_state(),
        "python": random.getstate(),
    }


def _buffer_prefix(name: str) -> str:
    # Named by the checkpoint that owns it: populations of one suite may share a folder.
    return "buffer" if name == CHECKPOINT_NAME else f"buffer-{Path(name).stem}"


def _buffer_dirs(run_dir: Path, name: str) -> list[Path]:
    """The replay-buffer folders that checkpoint ``name`` of ``run_dir`` wrote."""
    prefix = _buffer_prefix(name)
    owned = re.compile(rf"{re.escape(prefix)}-\d+")
    return [path for path in run_dir.glob(f"{prefix}-*") if owned.fullmatch(path.name)]


def _replace_dir(target: Path, write) -> None:
    tmp = target.with_name(target.name + ".tmp")
    shutil.rmtree(tmp, ignore_errors=True)
    write(tmp)
    shutil.rmtree(target, ignore_errors=True)
    os.replace(tmp, target)
