"""TorchRL wrapper for dm_control *composer* environments.

``torchrl.envs.DMControlWrapper`` handles ``dm_control.rl.control.Environment`` only: its type
check rejects ``composer.Environment`` and its seeding writes ``task._random``, which composer
tasks do not have (composer keeps the generator on the environment, ``env.random_state``, and
passes it to every hook). This subclass fixes those two things and adds:

* per-step *info*: a task may expose ``info_specs`` (name -> ``dm_env.specs.Array``) and
  ``info`` (name -> array, current values); the entries join every reset/step output, with
  their specs in the observation spec;
* a direct time-step -> TensorDict conversion. ``GymLikeEnv``'s generic path (spec
  ``encode`` per entry, reward/done readers, validation) costs more than the physics of a
  single peg for one control step; a composer env's outputs are already typed arrays.
* ``render()``: an RGB frame through MuJoCo's offscreen (EGL) context.
"""

from __future__ import annotations

import math
from typing import Any

import dm_env
import numpy as np
import torch
from dm_control import composer
from dm_control.suite.wrappers import pixels
from tensordict import TensorDict, TensorDictBase
from torchrl.envs import DMControlWrapper
from torchrl.envs.libs.dm_control import _dmcontrol_to_torchrl_spec_transform


class ComposerWrapper(DMControlWrapper):
    """A ``DMControlWrapper`` that accepts ``dm_control.composer.Environment``.

    Examples:
        >>> from aac_rl.envs.task import make_composer_env
        >>> env = ComposerWrapper(make_composer_env())
        >>> env.set_seed(0)  # seeds the composer env's random_state in place, then resets
    """

    def _check_kwargs(self, kwargs: dict[str, Any]) -> None:
        if "env" not in kwargs:
            raise TypeError("Could not find environment key 'env' in kwargs.")
        env = kwargs["env"]
        inner = env._env if isinstance(env, pixels.Wrapper) else env
        if not isinstance(inner, composer.Environment):
            raise TypeError(
                f"env must be a dm_control composer.Environment (optionally in a "
                f"suite.wrappers.pixels.Wrapper), got {type(env).__name__}"
            )
        if kwargs.get("frame_skip", 1) != 1:
            raise ValueError("frame_skip is not supported: set the task's control timestep")

    @property
    def composer_env(self) -> composer.Environment:
        """The wrapped composer environment (below the pixels wrapper, if any)."""
        return self._env._env if isinstance(self._env, pixels.Wrapper) else self._env

    @property
    def task(self) -> composer.Task:
        return self.composer_env.task

    def _make_specs(self, env: Any) -> None:
        super()._make_specs(env)
        self._info = getattr(self.task, "info", {})
        for name, spec in getattr(self.task, "info_specs", {}).items():
            self.observation_spec[name] = _dmcontrol_to_torchrl_spec_transform(
                spec, device=self.device)
        self._shapes = {key: spec.shape for key, spec in self.observation_spec.items()}
        self._reward_dtype = torch.empty((), dtype=self.reward_spec.dtype).numpy().dtype

    def _set_seed(self, seed: int | None) -> None:
        if seed is None:
            return
        # Seed in place: the task's hooks hold a reference to this very generator. No reset
        # here (DMControlWrapper resets): the next reset draws the seeded stream's first
        # episode, as Gymnasium's ``reset(seed=...)`` does.
        self.composer_env.random_state.seed(seed)

    def _to_tensordict(self, timestep: dm_env.TimeStep, terminated: bool,
                       truncated: bool) -> TensorDictBase:
        shapes = self._shapes
        # Copies: composer and the task reuse their buffers in place.
        out = {key: torch.from_numpy(np.array(value).reshape(shapes[key]))
               for key, value in timestep.observation.items()}
        for key, value in self._info.items():
            out[key] = torch.from_numpy(value.copy())
        # (from_numpy of a fresh array is several times cheaper than torch.tensor)
        out["terminated"] = torch.from_numpy(np.array([terminated]))
        out["truncated"] = torch.from_numpy(np.array([truncated]))
        out["done"] = torch.from_numpy(np.array([terminated or truncated]))
        if timestep.reward is not None:
            out["reward"] = torch.from_numpy(np.array([timestep.reward], dtype=self._reward_dtype))
        td = TensorDict._new_unsafe(out, batch_size=self.batch_size)
        return td if self.device is None or self.device.type == "cpu" else td.to(self.device)

    def _step(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = tensordict.get(self.action_key).detach().cpu().numpy()
        timestep = self._env.step(action)
        last = timestep.last()
        # As DMControlWrapper reads it: a last step with discount 1 is a truncation.
        terminated = last and not math.isclose(timestep.discount, 1.0)
        return self._to_tensordict(timestep, terminated, last and not terminated)

    def _reset(self, tensordict: TensorDictBase | None = None, **kwargs: Any) -> TensorDictBase:
        return self._to_tensordict(self._env.reset(), False, False)

    def render(self, height: int = 240, width: int = 320,
               camera_id: int | str = "front") -> np.ndarray:
        """An RGB frame (height, width, 3) uint8 of the current state (EGL offscreen)."""
        return self.composer_env.physics.render(height=height, width=width,
                                                camera_id=camera_id)
