"""The conventional PD force controller of the peg-in-hole task (one definition, two users).

``delta = comply * ft - center * pose + offset`` per axis, computed from the 12-D observation
``[pos_mm(3), rot_deg(3), force_n(3), torque_nm(3)]``; ``delta`` is a change of the pose
target in mm and deg:

* z: an integral force controller, pushing down until the contact force reads
  ``force_target_n`` (free space: ``force_gain * force_target`` mm per step);
* x, y and rotations: admittance, moving along the lateral contact force and torque (the
  chamfer pushes the peg towards the hole's true centre, which is not observed), plus a weak
  pull towards the nominal pose so that the search stays centred.

Written with elementwise arithmetic only, so the same law runs on NumPy arrays inside the task
(the residual action modes, where the agent rescales it or adds to it) and on torch tensors
inside the scripted baseline policy (:class:`~aac_rl.envs.scripted.ScriptedInsertion`).
"""

from __future__ import annotations

from typing import NamedTuple, TypeVar

import numpy as np

from aac_rl.envs.config import RESIDUAL_MODES, PegInHoleConfig

ArrayT = TypeVar("ArrayT")


class ForceControlGains(NamedTuple):
    comply: np.ndarray
    """(6,) per-axis gain on ``[force, torque]`` (mm/N, deg/Nm)."""
    center: np.ndarray
    """(6,) per-axis fraction of ``[pos, rot]`` error removed per step."""
    offset: np.ndarray
    """(6,) constant term: the force target's share of the z step."""


def force_control_gains(config: PegInHoleConfig) -> ForceControlGains:
    c_xy, c_rot, k_z, g = (config.comply_xy_mm_per_n, config.comply_rot_deg_per_nm,
                           config.force_gain_mm_per_n, config.center_gain)
    return ForceControlGains(
        comply=np.array([c_xy, c_xy, k_z, c_rot, c_rot, c_rot]),
        center=np.array([g, g, 0.0, g, g, g]),
        offset=np.array([0.0, 0.0, -k_z * config.force_target_n, 0.0, 0.0, 0.0]),
    )


def force_control_delta(observation: ArrayT, comply: ArrayT, center: ArrayT,
                        offset: ArrayT) -> ArrayT:
    """Pose-target change (mm, deg) of the PD force controller for ``observation`` (..., 12)."""
    return observation[..., 6:12] * comply - observation[..., 0:6] * center + offset


class PoseActionMap:
    """The action modes that move a pose target, as one map ``(action, observation) -> delta``.

    ``delta_pose`` (and ``impedance``, the arm's name for it): ``delta = action * scale``;
    ``residual_force``: ``delta = pd(observation) * (1 + action)``; ``residual_additive``:
    ``delta = pd(observation) + action * scale``; the residual deltas are clipped to the
    scales. ``delta`` is in mm (x, y, z) and deg (rotations); ``action`` is finite, in [-1, 1].
    """

    def __init__(self, config: PegInHoleConfig) -> None:
        self._mode = config.action_mode
        self._residual = config.action_mode in RESIDUAL_MODES
        self._gains = force_control_gains(config)
        self._scale = np.array([config.action_pos_scale_mm] * 3
                               + [config.action_rot_scale_deg] * 3)

    def __call__(self, action: np.ndarray, observation: np.ndarray) -> np.ndarray:
        if not self._residual:
            return action * self._scale
        pd = force_control_delta(observation.astype(np.float64), *self._gains)
        if self._mode == "residual_force":
            delta = pd * (1.0 + action)
        else:  # residual_additive
            delta = pd + action * self._scale
        return np.clip(delta, -self._scale, self._scale, out=delta)
