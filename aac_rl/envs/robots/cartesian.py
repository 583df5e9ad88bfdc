"""The Cartesian end effector: a flange on 3 slide + 3 hinge joints (``robot="cartesian"``).

Integrated-velocity position servos (stiff, critically damped, gravity compensated) drive the
joints; below the flange, rigidly, sit the F/T sensor and the pegs. The servo target is the
*activation* of the ``intvelocity`` actuators, so a control step's change of target is ramped
linearly over the substeps by MuJoCo itself: a step change would show up as a force spike in the
F/T signal. With the joints at zero the peg tips sit exactly on the hole entrances.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from dm_control import mjcf
from dm_env import specs

from aac_rl.envs.config import PegInHoleConfig
from aac_rl.envs.controller import PoseActionMap
from aac_rl.envs.model import MM, add_peg_holder
from aac_rl.envs.robots.base import Robot, pose_target_limits

FLANGE_MASS_KG = 1.0
FLANGE_INERTIA = (5e-3, 5e-3, 5e-3)  # keeps the rotational servo well below the Nyquist rate
JOINT_NAMES = ("x", "y", "z", "rx", "ry", "rz")


class CartesianEndEffector(Robot):
    """6-DOF compliant end effector, F/T sensor and the rigidly mounted pegs."""

    def _build(self, config: PegInHoleConfig) -> None:  # type: ignore[override]
        self.config = config
        self._mjcf_root = mjcf.RootElement(model="robot")
        length = config.peg_length_mm * MM
        flange = self._mjcf_root.worldbody.add("body", name="flange", pos=(0, 0, length),
                                               gravcomp=1)
        flange.add("inertial", pos=(0, 0, 0), mass=FLANGE_MASS_KG, diaginertia=FLANGE_INERTIA)
        flange.add("geom", name="flange", type="cylinder", size=(0.03, 0.004),
                   pos=(0, 0, 0.012), rgba=(0.25, 0.3, 0.4, 1), contype=0, conaffinity=0,
                   mass=0)
        axes = ((1, 0, 0), (0, 1, 0), (0, 0, 1))
        self.joints = [flange.add("joint", name=n, type="slide", axis=a)
                       for n, a in zip(JOINT_NAMES[:3], axes)]
        self.joints += [flange.add("joint", name=n, type="hinge", axis=a)
                        for n, a in zip(JOINT_NAMES[3:], axes)]
        # Gravity compensated like the flange, so the servos hold the pegs without a droop.
        self.holder = add_peg_holder(self._mjcf_root, flange, config, gravcomp=1)

        lim = pose_target_limits(config)  # the joints are the pose
        gains = [config.stiffness_n_per_m] * 3 + [config.rot_stiffness_nm_per_rad] * 3
        self.actuators = [
            self._mjcf_root.actuator.add("intvelocity", name=j.name, joint=j, kp=kp,
                                         dampratio=1.0, actrange=(lo, hi))
            for j, kp, lo, hi in zip(self.joints, gains, lim[0], lim[1])
        ]
        self._pose_action = PoseActionMap(config)
        self._to_si = np.array([MM] * 3 + [math.pi / 180.0] * 3)
        self._target_low, self._target_high = lim
        self._target = np.zeros(6)
        self._inv_control_dt = 1.0 / config.control_timestep_s

    def action_spec(self) -> specs.BoundedArray:
        return specs.BoundedArray(shape=(6,), dtype=np.float32, minimum=-1.0, maximum=1.0,
                                  name="action")

    def bind_physics(self, physics: Any) -> None:
        super().bind_physics(physics)
        if not np.array_equal(physics.bind(self.actuators).actadr, np.arange(6)):
            raise RuntimeError("the end effector's servos must be the model's first six")
        self._act = self._data.act[:6]
        self._ctrl = self._data.ctrl[:6]

    def reset_pose(self, physics: Any, position: np.ndarray,
                           rotation: np.ndarray) -> None:
        # The joints are the holder pose: the slides' zero puts the tips on the hole tops.
        self._target[:3] = position
        self._target[3:] = rotation
        self.qpos[:] = self._target
        self.qvel[:] = 0.0
        self._act[:] = self._target
        self._ctrl[:] = 0.0

    def apply_action(self, action: np.ndarray, observation: np.ndarray) -> None:
        self._target += self._pose_action(action, observation) * self._to_si
        np.clip(self._target, self._target_low, self._target_high, out=self._target)
        # The intvelocity servos integrate ctrl into their target: this ramps the target
        # linearly over the substeps and lands on it exactly at the end of the step.
        np.subtract(self._target, self._act, out=self._ctrl)
        self._ctrl *= self._inv_control_dt

    def orientation(self, out: np.ndarray) -> None:
        np.degrees(self.qpos[3:6], out=out, casting="same_kind")
