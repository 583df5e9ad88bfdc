"""Gymnasium adapter over the same composer task (for Stable-Baselines3 and friends).

``gymnasium.make("aac_rl/PegInHole-v0", n_pegs=2, friction=1.0)`` takes the fields of
:class:`~aac_rl.envs.PegInHoleConfig` as keyword arguments. The physics, reward and
termination are the composer task's; this module only translates the ``dm_env`` time step
into Gymnasium's ``(obs, reward, terminated, truncated, info)``. With ``robot="irb4600",
action_mode="joint_pd"`` the observation is the 12-D ``observation`` followed by ``joint_pos``
and ``joint_vel`` (24,), and the action has 12 entries (the action spec of the robot).
"""

from __future__ import annotations

from typing import Any

import gymnasium
import numpy as np
from dm_control import composer
from gymnasium import spaces

from aac_rl.envs.config import PegInHoleConfig
from aac_rl.envs.task import make_composer_env

GYM_ID = "aac_rl/PegInHole-v0"


class PegInHoleGymEnv(gymnasium.Env):
    """The peg-in-hole task as a ``gymnasium.Env``.

    ``info`` carries ``success``, ``unstable``, ``max_force`` (N) and ``dr_params`` (the
    episode's true dynamics) at every step.
    """

    metadata = {"render_modes": ["rgb_array"]}

    def __init__(self, render_mode: str | None = None, **config: Any) -> None:
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode={render_mode!r} is not one of (None, 'rgb_array')")
        self.config = PegInHoleConfig.from_dict(config)
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": round(1 / self.config.control_timestep_s)}
        self._env: composer.Environment | None = make_composer_env(self.config)
        self._keys = tuple(self._env.observation_spec())  # "observation" first, then extras
        size = sum(spec.shape[0] for spec in self._env.observation_spec().values())
        self.observation_space = spaces.Box(-np.inf, np.inf, shape=(size,), dtype=np.float32)
        action = self._env.action_spec()
        self.action_space = spaces.Box(-1.0, 1.0, shape=action.shape, dtype=np.float32)

    def _info(self) -> dict[str, Any]:
        info = self._env.task.info
        return {
            "success": bool(info["success"][0]),
            "unstable": bool(info["unstable"][0]),
            "max_force": float(info["max_force"][0]),
            "dr_params": info["dr_params"].copy(),
        }

    def _observation(self, timestep) -> np.ndarray:
        observation = timestep.observation
        if len(self._keys) == 1:
            return observation["observation"].copy()
        return np.concatenate([observation[key] for key in self._keys]).astype(np.float32)

    def reset(self, *, seed: int | None = None,
              options: dict[str, Any] | None = None) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        if seed is not None:
            self._env.random_state.seed(seed)
        timestep = self._env.reset()
        return self._observation(timestep), self._info()

    def step(self, action: np.ndarray) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        timestep = self._env.step(action)
        terminated = timestep.last() and timestep.discount == 0.0
        truncated = timestep.last() and not terminated
        return (self._observation(timestep), float(timestep.reward), terminated,
                truncated, self._info())

    def render(self) -> np.ndarray | None:
        if self.render_mode != "rgb_array":
            return None
        return self._env.physics.render(height=240, width=320, camera_id="front")

    def close(self) -> None:
        if self._env is not None:  # Gymnasium allows closing twice; composer does not
            self._env.close()
            self._env = None


def register_gym_env() -> None:
    """Register :data:`GYM_ID` (idempotent, so re-imports and reloads are harmless)."""
    if GYM_ID not in gymnasium.registry:
        gymnasium.register(id=GYM_ID, entry_point=PegInHoleGymEnv)
