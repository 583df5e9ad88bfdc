"""What the peg-in-hole task needs of a robot (in the shape of dm_control's manipulation
``RobotArm``): an entity that carries the F/T sensor and the pegs, and owns its action spec,
its servo target and what happens per control step and per physics step.

The task (:class:`~aac_rl.envs.task.PegInHoleTask`) stays robot-agnostic: it draws the episode's
start pose, steps the physics, and computes observation, success, safety and reward from the
holder's sites and sensors.
"""

from __future__ import annotations

import abc
import math
from typing import Any

import numpy as np
from dm_control import composer, mjcf
from dm_env import specs

from aac_rl.envs.config import PegInHoleConfig
from aac_rl.envs.model import MM, PegHolder


def euler_xyz(rotation: np.ndarray, out: np.ndarray) -> np.ndarray:
    """Angles (rad) ``(rx, ry, rz)`` with ``rotation = Rx(rx) Ry(ry) Rz(rz)`` into ``out``.

    The Cartesian end effector's three hinges (x, then y, then z on one body) compose exactly
    so, which makes its hinge angles and this decomposition of any robot's holder frame the
    same observation.
    """
    r = rotation
    out[0] = np.arctan2(-r[1, 2], r[2, 2])
    out[1] = np.arcsin(np.clip(r[0, 2], -1.0, 1.0))
    out[2] = np.arctan2(-r[0, 1], r[0, 0])
    return out


def pose_target_limits(config: PegInHoleConfig) -> tuple[np.ndarray, np.ndarray]:
    """Bounds (m, rad) of a pose target ``(x, y, z, rx, ry, rz)``: the tips' centroid at zero
    rotation relative to the nominal hole top, and the holder's x-y-z angles."""
    xy = config.workspace_xy_mm * MM
    rot = math.radians(config.workspace_rot_deg)
    low = np.array([-xy, -xy, -(config.hole_depth_mm + 5.0) * MM, -rot, -rot, -rot])
    high = np.array([xy, xy, config.workspace_up_mm * MM, rot, rot, rot])
    return low, high


class Robot(composer.Entity, abc.ABC):
    """A robot holding the pegs below its F/T sensor.

    The methods have names of their own (not composer's hook names, which composer would call
    by itself in an order of its own): the task calls them from its hooks.
    Subclasses build their MJCF in ``_build`` (with :func:`~aac_rl.envs.model.add_peg_holder`)
    and set :attr:`holder`; their joints must be the model's first six degrees of freedom.
    """

    holder: PegHolder
    joints: list[mjcf.Element]
    config: PegInHoleConfig
    floor_height_m: float | None = None
    """Height of the floor the robot stands on (world z, m), if the fixture must stand on a
    pedestal above it; ``None``: the floor stays just below the fixture."""
    substep_control: bool = False
    """Whether :meth:`control_substep` must run before every physics step (a controller in
    Python, e.g. task-space impedance). ``False``: MuJoCo's actuators do all the work."""

    @property
    def mjcf_model(self) -> mjcf.RootElement:
        return self._mjcf_root

    @abc.abstractmethod
    def action_spec(self) -> specs.BoundedArray:
        """The normalised action, every entry in [-1, 1]."""

    def extra_observations(self) -> dict[str, np.ndarray]:
        """Observations besides the task's 12-D ``observation`` (float32 arrays, updated in
        place by :meth:`update_observations`)."""
        return {}

    def bind_physics(self, physics: Any) -> None:
        """Cache data views; subclasses extend it."""
        bind = physics.bind
        if not np.array_equal(bind(self.joints).qposadr, np.arange(6)):
            raise RuntimeError("the robot's joints must be the model's first six")
        d = physics.data.ptr
        self._model, self._data = physics.model.ptr, d
        self.qpos, self.qvel = d.qpos[:6], d.qvel[:6]

    @abc.abstractmethod
    def reset_pose(self, physics: Any, position: np.ndarray,
                           rotation: np.ndarray) -> None:
        """Put the robot at rest with its servo target on the start pose: the holder rotated
        by ``Rx Ry Rz`` of the angles ``rotation`` (rad) about the F/T site, which sits one peg
        length above ``position`` (m; the tips' centroid at zero rotation). The task calls
        ``mj_forward`` afterwards."""

    @abc.abstractmethod
    def apply_action(self, action: np.ndarray, observation: np.ndarray) -> None:
        """Turn a (finite, clipped) action into this control step's servo target;
        ``observation`` is the task's current 12-D observation (for the residual modes)."""

    def control_substep(self, substep: int) -> None:
        """Only for robots with :attr:`substep_control`: set ``ctrl`` for physics step
        ``substep`` (0-based) of the control step, on fresh kinematics (after ``mj_step1``)."""

    @abc.abstractmethod
    def orientation(self, out: np.ndarray) -> None:
        """Write the holder's orientation (deg, :func:`euler_xyz` against the world) to
        ``out`` (a float32 view of the observation)."""

    def update_observations(self) -> None:
        """Refresh :meth:`extra_observations` after a step."""
