"""The replay buffer of a population: a ``[T, N]`` storage from which each run samples only its
own transitions.

The N runs of a population step in lockstep, so their transitions are stored as one TorchRL
``LazyTensorStorage`` with ``ndim=2``: time along the first dimension, the run along the
second (the buffer is extended with the collector's ``[N, frames]`` batches,
``dim_extend=1``). TorchRL's default sampler on such a storage draws each dimension
independently, which would hand run 0 transitions of run 3; :class:`PerRunSampler` draws
``batch_size`` time indices *per run* and pairs them with that run's column, so a sample is
``[N, B]`` and row ``n`` holds run ``n``'s transitions only. Uniform over each run's own
stored frames, as the single-run ``RandomSampler`` is over its buffer; with one run it draws
the same indices from the same generator calls, so a population of one samples what a single
run samples.

TorchRL saves a tensor storage whole, capacity included: a population of five at the paper's
1e6 transitions per run writes 630 MB with every checkpoint, however few frames it has seen.
:class:`FilledStepsOnly` hooks into TorchRL's storage checkpointer so that a buffer saves the
time steps written so far and pads them back to capacity when loaded.
"""

from __future__ import annotations

from typing import Any

import torch
from tensordict import TensorDictBase
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.data.replay_buffers.samplers import Sampler
from torchrl.data.replay_buffers.storages import Storage


class PerRunSampler(Sampler):
    """Uniform sampling with replacement of ``batch_size`` time steps for every run of a
    ``[T, N]`` storage; returns the index pair ``(time [N, B], run [N, B])``."""

    def sample(self, storage: Storage, batch_size: int) -> tuple[tuple[torch.Tensor, ...], dict]:
        if len(storage) == 0:
            raise RuntimeError("cannot sample from an empty replay buffer")
        if storage.ndim != 2:
            raise ValueError(
                f"PerRunSampler needs a [time, run] storage (ndim=2), got ndim={storage.ndim}"
            )
        steps, runs = storage.shape
        device = getattr(storage, "device", None)
        time = torch.randint(0, steps, (runs, batch_size), generator=storage._rng, device=device)
        run = torch.arange(runs, device=device).unsqueeze(-1).expand(runs, batch_size)
        return (time, run), {}

    def _empty(self) -> None:
        pass

    def dumps(self, path) -> None:  # stateless: nothing to save
        pass

    def loads(self, path) -> None:
        pass

    def state_dict(self) -> dict[str, Any]:
        return {}

    def load_state_dict(self, state_dict: dict[str, Any]) -> None:
        pass


class FilledStepsOnly:
    """Save and load hooks for a tensor storage: save only the time steps written so far,
    and pad a saved buffer back to the storage's ``capacity_steps`` when it is loaded.

    The instance is the save hook: TorchRL's checkpointer sets its ``shift`` (the steps
    written along the first dimension) and ``is_full`` before each save, and a full ring is
    saved as it is. :meth:`load` is the load hook: the storage gets the saved steps at the
    same indices and zeros after them, which no sampler reaches (the checkpointer restores
    the storage's length with them).
    """

    def __init__(self, capacity_steps: int) -> None:
        self.capacity_steps = capacity_steps
        self.shift = 0
        self.is_full = False

    def __call__(self, data: TensorDictBase, path=None) -> TensorDictBase:
        return data if self.is_full else data[: self.shift]

    def load(self, data: TensorDictBase, out: TensorDictBase | None = None) -> TensorDictBase:
        steps = data.shape[0]
        if steps == self.capacity_steps:
            return data
        if out is None:
            out = data.new_zeros(self.capacity_steps, *data.shape[1:])
        out[:steps] = data
        return out


def make_population_replay_buffer(
    size: int, batch_size: int, num_members: int, device: str | torch.device = "cpu"
) -> ReplayBuffer:
    """``size`` transitions per run, ``batch_size`` per run and sample, on ``device``; its
    ``dumps`` writes the steps filled so far (:class:`FilledStepsOnly`)."""
    buffer = ReplayBuffer(
        storage=LazyTensorStorage(size * num_members, ndim=2, device=device),
        sampler=PerRunSampler(),
        batch_size=batch_size,
        dim_extend=1,  # extend() takes the collector's [N, frames] batch, stored as [T, N]
    )
    hooks = FilledStepsOnly(capacity_steps=size)
    buffer.register_save_hook(hooks)
    buffer.register_load_hook(hooks.load)
    return buffer
