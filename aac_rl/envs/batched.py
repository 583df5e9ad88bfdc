"""``BatchedPegInHoleEnv``: many independent peg-in-hole envs as one TorchRL env.

A population trainer steps N runs in lockstep, and an evaluation steps E episodes at once; with
one TorchRL env per member, TorchRL's per-step bookkeeping (spec checks, TensorDict building,
``step_mdp``, done handling) costs more than the physics of a member (~1.7 ms against ~0.2-1 ms
of composer + MuJoCo per control step). This env holds one ``composer.Environment`` per member,
steps them in a plain loop, stacks their outputs into preallocated NumPy buffers and returns one
TensorDict for all of them, so the bookkeeping is paid once per batch.

Each member is the env :func:`~aac_rl.envs.make_env` builds for that member's seed: its own
compiled model and its own ``numpy.random.RandomState``, which draws, in this order per episode,
the domain-randomised dynamics (:class:`~aac_rl.envs.DomainRandomization`), the task's
initial-state noise and the per-step F/T noise. Nothing is shared between members, so member
``i`` of a batch seeded ``[s0, s1, ...]`` reproduces ``make_env(config, seed=s_i)`` step for
step under the same actions, across its own resets, whatever the other members do.

Episode boundaries are per member: TorchRL's ``"_reset"`` mask (written by
``step_and_maybe_reset`` and collectors) resets only the members that are done, and the
``"_step"`` mask (written by ``rollout(..., break_when_all_done=True)``) steps only the members
still running, so a finished evaluation episode costs nothing while the others go on.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from dm_control import composer
from tensordict import TensorDict, TensorDictBase
from torchrl.data.utils import DEVICE_TYPING
from torchrl.envs import EnvBase

from aac_rl.envs.composer_env import ComposerWrapper
from aac_rl.envs.config import PegInHoleConfig
from aac_rl.envs.task import make_composer_env

MAX_SEED = 2**32 - 1
"""Largest seed a ``numpy.random.RandomState`` (each member's generator) accepts."""

_DONE_KEYS = ("done", "terminated", "truncated")


def check_seeds(seeds: Any, name: str = "seeds") -> np.ndarray:
    """``seeds`` as an int64 array (its shape is the batch shape); ``ValueError`` naming
    ``name`` unless it is a non-empty, rectangular array of integers in [0, 2**32 - 1]."""
    try:
        array = np.asarray(seeds)
    except ValueError as error:  # ragged nesting
        raise ValueError(f"{name} must be a rectangular array of integers: {error}") from None
    if array.size == 0 or array.ndim == 0:
        raise ValueError(f"{name}={seeds!r} is invalid; allowed: a non-empty sequence of "
                         f"integers (nested for a multi-dimensional batch)")
    if array.dtype == bool or not np.issubdtype(array.dtype, np.integer):
        raise ValueError(f"{name} must hold integers, got dtype {array.dtype}")
    if array.min() < 0 or array.max() > MAX_SEED:
        raise ValueError(f"{name} must lie in [0, {MAX_SEED}], got min {array.min()} "
                         f"and max {array.max()}")
    return array.astype(np.int64)


class BatchedPegInHoleEnv(EnvBase):
    """Independent peg-in-hole envs, one per seed, stepped as one env of batch ``seeds.shape``.

    Keys and specs are those of :func:`~aac_rl.envs.make_env`'s env with the batch dims in
    front: ``action`` ``[*batch, 6]``; ``observation`` ``[*batch, 12]``; ``reward``,
    ``done`` / ``terminated`` / ``truncated``, ``success``, ``unstable``, ``max_force``
    ``[*batch, 1]``; ``dr_params`` ``[*batch, 5]``. A member whose physics goes unstable ends
    its episode (``unstable`` and ``terminated`` set, finite observation, reward 0) like the
    single env; the others are unaffected.

    Build it with :func:`~aac_rl.envs.make_batched_env` (which also attaches the per-member
    domain randomisation).

    Args:
        config: the task of every member.
        seeds: one seed per member; a nested sequence gives a multi-dimensional batch (e.g.
            ``[N][E]`` for E evaluation episodes of each of N runs).
        device: device of the output TensorDicts (the physics runs on the CPU).

    Examples:
        >>> env = BatchedPegInHoleEnv(PegInHoleConfig(), seeds=[0, 1, 2])
        >>> env.rollout(5)["next", "observation"].shape
        torch.Size([3, 5, 12])
    """

    def __init__(self, config: PegInHoleConfig | None = None, *, seeds: Sequence[int] | Any,
                 device: DEVICE_TYPING | None = "cpu") -> None:
        seeds = check_seeds(seeds)
        super().__init__(device=device, batch_size=torch.Size(seeds.shape))
        self.config = config or PegInHoleConfig()
        self.members: list[composer.Environment] = [
            make_composer_env(self.config, seed=int(seed)) for seed in seeds.flat]
        """The members' composer envs, in the row-major order of the batch."""
        self.set_member_seeds(seeds)
        self._make_specs()
        n = len(self.members)
        self._infos = [env.task.info for env in self.members]  # live views, updated in place
        spec = self.full_observation_spec
        self._outputs = {key: np.zeros((n, *spec[key].shape[self.batch_dims:]),
                                       dtype=_numpy_dtype(spec[key].dtype))
                         for key in spec.keys()}
        """The latest output of every member (row i = member i), written in place."""
        self._reward = np.zeros((n, 1), dtype=_numpy_dtype(self.reward_spec.dtype))
        self._done = {key: np.zeros((n, 1), dtype=bool) for key in _DONE_KEYS}
        self.is_closed = False

    # --------------------------------------------------------------------------------- specs
    def _make_specs(self) -> None:
        # The single env's specs, read from a wrapper around the first member (wrapping neither
        # resets it nor draws from its generator), with the batch dims in front.
        single = ComposerWrapper(env=self.members[0], device=self.device)
        batch = self.batch_size
        self.full_action_spec = single.full_action_spec.expand(*batch)
        self.full_observation_spec = single.full_observation_spec.expand(*batch)
        self.full_reward_spec = single.full_reward_spec.expand(*batch)
        self.full_done_spec = single.full_done_spec.expand(*batch)
        single.is_closed = True  # it shares member 0's env: its __del__ must not close that

    # ---------------------------------------------------------------------------- seeding
    def set_member_seeds(self, seeds: Sequence[int] | Any) -> None:
        """Re-seed every member in place (shape: the batch shape); the next reset of member
        ``i`` starts the stream of ``make_env(config, seed=seeds[i])``."""
        seeds = check_seeds(seeds)
        if seeds.shape != tuple(self.batch_size):
            raise ValueError(f"seeds must have the batch shape {tuple(self.batch_size)}, "
                             f"got {seeds.shape}")
        for env, seed in zip(self.members, seeds.flat):
            env.random_state.seed(int(seed))  # in place: the task's hooks hold this generator

    def _set_seed(self, seed: int | None) -> None:
        """TorchRL's ``set_seed(seed)``: member ``i`` (row-major) gets ``seed + i``."""
        if seed is None:
            return
        self.set_member_seeds(seed + np.arange(len(self.members)).reshape(self.batch_size))

    def resetting_members(self, tensordict: TensorDictBase | None) -> list[int]:
        """Indices (row-major) of the members a reset with ``tensordict`` resets: those its
        ``"_reset"`` mask selects, or all of them."""
        mask = None if tensordict is None else tensordict.get("_reset", None)
        if mask is None:
            return list(range(len(self.members)))
        return mask.reshape(len(self.members)).nonzero().flatten().tolist()

    # ------------------------------------------------------------------------ reset / step
    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        for i in self.resetting_members(tensordict):
            self._write(i, self.members[i].reset().observation)
            for flag in self._done.values():
                flag[i] = False
        # Members not reset keep their current values here; EnvBase.reset keeps the caller's.
        return self._output(with_reward=False)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        actions = tensordict.get("action").detach().cpu().numpy().reshape(len(self.members), -1)
        stepping = tensordict.get("_step", None)
        indices = (range(len(self.members)) if stepping is None
                   else stepping.reshape(-1).nonzero().flatten().tolist())
        finite = np.isfinite(actions[indices]).all(-1)
        if not finite.all():  # before any member steps: no half-stepped batch
            i = indices[int(np.flatnonzero(~finite)[0])]
            member = tuple(int(k) for k in np.unravel_index(i, tuple(self.batch_size)))
            raise ValueError(f"action must be finite numbers in [-1, 1]; member {member} got "
                             f"{actions[i]!r}")
        reward, done, terminated, truncated = (self._reward, self._done["done"],
                                               self._done["terminated"], self._done["truncated"])
        for i in indices:
            timestep = self.members[i].step(actions[i])
            self._write(i, timestep.observation)
            reward[i] = timestep.reward
            last = timestep.last()
            # As ComposerWrapper reads it: a last step with discount 1 is a truncation.
            terminated[i] = last and not math.isclose(timestep.discount, 1.0)
            truncated[i] = last and not terminated[i]
            done[i] = last
        # Members left out by a "_step" mask report their previous output (rollout replaces it).
        return self._output(with_reward=True)

    def _write(self, i: int, observation: dict[str, np.ndarray]) -> None:
        outputs = self._outputs
        for key, value in observation.items():
            outputs[key][i] = value
        for key, value in self._infos[i].items():
            outputs[key][i] = value

    def _output(self, *, with_reward: bool) -> TensorDictBase:
        """One TensorDict of copies of the buffers, shaped to the batch."""
        batch = tuple(self.batch_size)

        def tensor(array: np.ndarray) -> torch.Tensor:
            return torch.from_numpy(array.reshape(*batch, *array.shape[1:]).copy())

        out = {key: tensor(array) for key, array in self._outputs.items()}
        out.update((key, tensor(flag)) for key, flag in self._done.items())
        if with_reward:
            out["reward"] = tensor(self._reward)
        td = TensorDict._new_unsafe(out, batch_size=self.batch_size)
        return td if self.device is None or self.device.type == "cpu" else td.to(self.device)

    def close(self, *, raise_if_closed: bool = True) -> None:
        if not self.is_closed:  # composer's close frees the physics: only once
            for env in self.members:
                env.close()
        super().close(raise_if_closed=raise_if_closed)


def _numpy_dtype(dtype: torch.dtype) -> np.dtype:
    return torch.empty((), dtype=dtype).numpy().dtype
