"""``make_env``: the peg-in-hole task as a TorchRL environment; ``make_batched_env``: many
independent ones as one batched env (populations, batched evaluation)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

from torchrl.data.utils import DEVICE_TYPING
from torchrl.envs import TransformedEnv

from aac_rl.envs.batched import BatchedPegInHoleEnv
from aac_rl.envs.composer_env import ComposerWrapper
from aac_rl.envs.config import PegInHoleConfig, RandomizationConfig
from aac_rl.envs.randomization import DomainRandomization
from aac_rl.envs.task import make_composer_env


def make_env(
    config: PegInHoleConfig | None = None,
    *,
    randomization: RandomizationConfig | None = None,
    seed: int | None = None,
    from_pixels: bool = False,
    device: DEVICE_TYPING | None = "cpu",
) -> TransformedEnv:
    """Build the peg-in-hole TorchRL env: composer task -> :class:`ComposerWrapper` ->
    ``TransformedEnv`` (with :class:`DomainRandomization` when ``randomization`` is given).

    Entries (root for inputs, ``"next"`` for outputs): ``action`` (6,) in [-1, 1];
    ``observation`` (12,) float32; ``reward`` (1,); ``done`` / ``terminated`` / ``truncated``;
    ``success``, ``unstable`` bool (1,); ``max_force`` (1,) peak contact force (N) of the
    control step; ``dr_params`` (5,) the episode's true dynamics. With ``from_pixels``, also
    ``pixels`` (240, 320, 3) uint8 from the ``front`` camera.

    The same ``seed`` gives the same trajectory (hole offsets, initial poses, F/T noise and
    randomised dynamics all come from the composer env's generator).
    """
    config = config or PegInHoleConfig()
    if randomization is not None:
        randomization.check_against(config)  # fail before anything is compiled
    base = ComposerWrapper(make_composer_env(config, seed=seed), from_pixels=from_pixels,
                           pixels_only=False, render_kwargs={"camera_id": "front"},
                           device=device)
    if seed is not None:
        base.set_seed(seed)
    env = TransformedEnv(base)
    if randomization is not None:
        env.append_transform(DomainRandomization(randomization))
    return env


def make_batched_env(
    config: PegInHoleConfig | None = None,
    *,
    randomization: RandomizationConfig | None = None,
    seeds: Sequence[int] | Any,
    device: DEVICE_TYPING | None = "cpu",
) -> TransformedEnv:
    """Build ``len(seeds)`` independent peg-in-hole envs as one TorchRL env of batch
    ``np.shape(seeds)``: :class:`BatchedPegInHoleEnv` -> ``TransformedEnv`` (with
    :class:`DomainRandomization`, drawn per member, when ``randomization`` is given).

    Member ``i`` is ``make_env(config, randomization=randomization, seed=seeds[i])``: the same
    keys and specs with the batch dims in front, and the same trajectory under the same
    actions, across its own resets (see :mod:`aac_rl.envs.batched`). ``seeds`` may be nested,
    e.g. ``[[s_n_e for e in range(E)] for n in range(N)]`` for a batch ``[N, E]``.
    No pixels (render a member through ``make_env`` instead).

    Examples:
        >>> env = make_batched_env(PegInHoleConfig(), seeds=[0, 1, 2, 3])
        >>> env.batch_size
        torch.Size([4])
    """
    config = config or PegInHoleConfig()
    if randomization is not None:
        randomization.check_against(config)  # fail before anything is compiled
    env = TransformedEnv(BatchedPegInHoleEnv(config, seeds=seeds, device=device))
    if randomization is not None:
        env.append_transform(DomainRandomization(randomization))
    return env
