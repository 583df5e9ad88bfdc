"""The paper's robot: an ABB IRB 4600-40/2.55 arm holding the pegs below a wrist F/T sensor
(``robot="irb4600"``).

Kinematics from the published description (ROS-Industrial ``abb_irb4600_support``; every joint
origin has rpy = 0, so each body's ``pos`` is the URDF's xyz, :data:`JOINTS`). That description
has no inertials and no torque limits: the masses (:data:`LINK_MASSES_KG`, about 440 kg in all
with the base, the product manual's foundation load), the inertias (those of the uniform solid
capsules that are also the collision shapes), the reflected rotor inertias
(:data:`ARMATURE`), the joint damping and the torque limits (:data:`TORQUE_LIMITS_NM`) are
**estimates**, chosen to be plausible for a 40 kg-payload arm, not measured values.

The flange (``tool0``, rpy (0, pi/2, 0) on link 6) carries the F/T sensor (a 40 mm cylinder),
a compliant wrist and the peg holder (:func:`~aac_rl.envs.model.add_peg_holder`); the MuJoCo
force/torque sensors sit on a site between flange and pegs and feed the task's sensing
pipeline unchanged. The compliant wrist is what the paper's Webots sensor is made of, a chain
of 3 linear and 3 rotational joints: here 3 slide + 3 hinge joints with passive springs
(``arm_wrist_stiffness``, by default the Cartesian end effector's 3000 N/m and 60 Nm/rad),
critically damped for the 1 kg wrist plate. Without it the pegs meet the fixture with the arm's
own task-space inertia (60-100 kg in translation at the start pose): the scripted insertion
then peaked at 200-1000 N and jammed three pegs in most episodes.

The arm is placed so that at :data:`HOME_Q` (elbow bent, wrist pitched to point the pegs
straight down, far from joint limits and singularities) the peg tips sit exactly on the hole
tops: the fixture lies in the middle of the arm's workspace, 1.7 m in front of its base.

Action modes (``config.action_mode``):

* ``joint_pd`` (paper eq. 8): per joint an ``intvelocity`` actuator (``kp = arm_kp``, its
  activation the desired angle q_d, ramped over the substeps by MuJoCo) plus a ``velocity``
  actuator (``kv = arm_kd``, ctrl the desired velocity), so the joint torque is
  ``Kp (q_d - q) + Kd (qdot_d - qdot)`` computed by MuJoCo, the damping integrated implicitly
  (``implicitfast``). Gravity is compensated by MuJoCo through the actuators
  (``gravcomp`` / ``actuatorgravcomp``). The action (12,) is the change of q_d
  (``arm_joint_step_deg`` at +-1) and q_d-dot (``arm_joint_velocity_deg_s`` at +-1); q_d stays
  inside the joint limits, which the joints also enforce.
* ``impedance`` (eq. 9), ``residual_force``, ``residual_additive``: task-space impedance
  (:class:`~aac_rl.envs.robots.impedance.TaskSpaceImpedance`) on motor actuators; the action
  moves its equilibrium pose exactly as it moves the Cartesian end effector's servo target.
"""

from __future__ import annotations

import math
from typing import Any

import mujoco
import numpy as np
from dm_control import mjcf
from dm_env import specs

from aac_rl.envs.config import (
    IRB4600_JOINT_LIMITS_RAD,
    IRB4600_MAX_SPEED_RAD_S,
    PegInHoleConfig,
)
from aac_rl.envs.controller import PoseActionMap
from aac_rl.envs.model import MM, add_peg_holder, peg_offsets_mm
from aac_rl.envs.robots.base import Robot, euler_xyz, pose_target_limits
from aac_rl.envs.robots.impedance import TaskSpaceImpedance

JOINTS: tuple[tuple[tuple[float, float, float], tuple[int, int, int]], ...] = (
    ((0.0, 0.0, 0.495), (0, 0, 1)),
    ((0.175, 0.0, 0.0), (0, 1, 0)),
    ((0.0, 0.0, 1.095), (0, 1, 0)),
    ((0.0, 0.0, 0.175), (1, 0, 0)),
    ((1.270, 0.0, 0.0), (0, 1, 0)),
    ((0.135, 0.0, 0.0), (1, 0, 0)),
)
"""Per joint: offset of its body from the parent's (m) and its axis (the kinematics table)."""
LINK_MASSES_KG = (130.0, 70.0, 90.0, 30.0, 10.0, 2.0)
"""Links 1-6 (estimates; the fixed base, about 110 kg, is not simulated)."""
LINK_CAPSULES: tuple[tuple[tuple[float, ...], float], ...] = (
    ((0.0, 0.0, -0.15, 0.175, 0.0, 0.0), 0.18),
    ((0.0, 0.0, 0.0, 0.0, 0.0, 1.095), 0.11),
    ((-0.30, 0.0, 0.175, 0.25, 0.0, 0.175), 0.12),
    ((0.25, 0.0, 0.0, 1.15, 0.0, 0.0), 0.07),
    ((0.0, -0.06, 0.0, 0.0, 0.06, 0.0), 0.07),
    ((-0.02, 0.0, 0.0, 0.0, 0.0, 0.0), 0.05),
)
"""Per link: capsule ``fromto`` (m, in the link's frame) and radius — collision shape and,
with the link's mass, its (estimated) inertia."""
ARMATURE = (2.0, 2.0, 1.0, 0.5, 0.5, 0.5)
"""Reflected rotor inertia per joint (kg m^2, estimates)."""
JOINT_DAMPING = (20.0, 20.0, 10.0, 0.5, 0.5, 0.2)
"""Viscous joint friction (N m s/rad, estimates)."""
TORQUE_LIMITS_NM = (8000.0, 8000.0, 4000.0, 800.0, 800.0, 400.0)
"""Largest actuator torque per joint, gravity compensation included (estimates)."""
HOME_Q = (0.0, 0.5, 0.3, 0.0, math.pi / 2 - 0.8, 0.0)
"""The posture that holds the pegs straight down on the hole tops (q2 + q3 + q5 = pi/2)."""
SENSOR_LENGTH_M = 0.04
"""Flange to the wrist's rest pose (the F/T site when the wrist springs are relaxed)."""
SENSOR_MASS_KG = 0.5
WRIST_MASS_KG = 1.0
WRIST_INERTIA = (5e-3, 5e-3, 5e-3)  # as the Cartesian end effector's flange
WRIST_JOINTS = (("wrist_x", "slide", (1, 0, 0)), ("wrist_y", "slide", (0, 1, 0)),
                ("wrist_z", "slide", (0, 0, 1)), ("wrist_rx", "hinge", (1, 0, 0)),
                ("wrist_ry", "hinge", (0, 1, 0)), ("wrist_rz", "hinge", (0, 0, 1)))


def _rotation(axis: tuple[int, int, int], angle: float) -> np.ndarray:
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    k = np.array([[0, -z, y], [z, 0, -x], [-y, x, 0]], dtype=float)
    return np.eye(3) + s * k + (1 - c) * k @ k


def _transform(rotation: np.ndarray, translation: tuple[float, ...]) -> np.ndarray:
    t = np.eye(4)
    t[:3, :3], t[:3, 3] = rotation, translation
    return t


def holder_pose(q: tuple[float, ...] | np.ndarray) -> np.ndarray:
    """Homogeneous transform (4, 4) of the holder frame (the F/T site) in the arm's base frame
    at joint angles ``q``: the kinematics table, then tool0, then the sensor."""
    pose = np.eye(4)
    for (offset, axis), angle in zip(JOINTS, q):
        pose = pose @ _transform(_rotation(axis, angle), offset)
    pose = pose @ _transform(_rotation((0, 1, 0), math.pi / 2), (0, 0, 0))  # tool0
    return pose @ _transform(_rotation((0, 1, 0), math.pi), (0, 0, SENSOR_LENGTH_M))


def base_position(config: PegInHoleConfig) -> np.ndarray:
    """Where the arm's base stands (world frame, m): the peg tips on the hole tops at
    :data:`HOME_Q`."""
    tips = holder_pose(HOME_Q) @ np.array([0.0, 0.0, -config.peg_length_mm * MM, 1.0])
    return -tips[:3]


class IRB4600(Robot):
    """The ABB IRB 4600-40/2.55 with a wrist F/T sensor and a holder for 1-3 pegs."""

    def _build(self, config: PegInHoleConfig) -> None:  # type: ignore[override]
        self.config = config
        self.joint_pd = config.action_mode == "joint_pd"
        self.substep_control = not self.joint_pd  # impedance: a control law in Python
        self._mjcf_root = root = mjcf.RootElement(model="robot")
        base_pos = base_position(config)
        self.floor_height_m = float(base_pos[2])
        base = root.worldbody.add("body", name="base", pos=base_pos)
        base.add("geom", name="base", type="cylinder", size=(0.25, 0.15), pos=(0, 0, 0.15),
                 rgba=(0.2, 0.2, 0.22, 1), contype=0, conaffinity=0)
        root.worldbody.add("camera", name="cell", pos=base_pos + (0.85, -5.6, 1.9),
                           xyaxes=(1, 0, 0, 0, 0.25, 1), fovy=45)
        link6 = self._add_links(base)
        self._add_wrist_and_holder(link6, config)
        self.actuators = self._add_actuators(config)

        self._joint_step = np.radians(config.arm_joint_step_deg)
        self._joint_velocity = np.radians(config.arm_joint_velocity_deg_s)
        # q_d stays a hair inside the limits, where the joint-limit constraint is inactive.
        margin = 1e-3
        limits = np.array(IRB4600_JOINT_LIMITS_RAD)
        self._q_low, self._q_high = limits[:, 0] + margin, limits[:, 1] - margin
        self._q_target = np.zeros(6)
        self._impedance: TaskSpaceImpedance | None = None
        self._inv_control_dt = 1.0 / config.control_timestep_s
        self._pose_action = PoseActionMap(config)
        self._to_si = np.array([MM] * 3 + [math.pi / 180.0] * 3)
        self._pose_low, self._pose_high = pose_target_limits(config)
        self._pose_target = np.zeros(6)
        self._site_target = np.zeros(6)
        self._site_offset = np.array([0.0, 0.0, config.peg_length_mm * MM, 0.0, 0.0, 0.0])
        self._observations = {"joint_pos": np.zeros(6, np.float32),
                              "joint_vel": np.zeros(6, np.float32)} if self.joint_pd else {}

    def _add_links(self, base: mjcf.Element) -> mjcf.Element:
        """The six links and joints of the kinematics table; returns link 6. Every body is
        gravity compensated by MuJoCo (in joint_pd through the actuators)."""
        parent = base
        self.joints = []
        for i, ((offset, axis), mass, (fromto, radius)) in enumerate(
                zip(JOINTS, LINK_MASSES_KG, LINK_CAPSULES)):
            link = parent.add("body", name=f"link{i + 1}", pos=offset, gravcomp=1)
            self.joints.append(link.add(
                "joint", name=f"joint{i + 1}", type="hinge", axis=axis,
                range=IRB4600_JOINT_LIMITS_RAD[i], limited=True, armature=ARMATURE[i],
                damping=JOINT_DAMPING[i],
                actuatorfrcrange=(-TORQUE_LIMITS_NM[i], TORQUE_LIMITS_NM[i]),
                actuatorfrclimited=True, actuatorgravcomp=self.joint_pd))
            # contype/conaffinity 2: the links collide with each other (MuJoCo skips parent
            # and child), not with the fixture or the pegs.
            link.add("geom", name=f"link{i + 1}", type="capsule", fromto=fromto, size=(radius,),
                     mass=mass, contype=2, conaffinity=2, rgba=(0.93, 0.47, 0.10, 1))
            parent = link
        return parent

    def _add_wrist_and_holder(self, link6: mjcf.Element, config: PegInHoleConfig) -> None:
        """tool0, the F/T sensor body, the compliant wrist and the peg holder below it."""
        tool0 = link6.add("body", name="tool0", quat=_quat(_rotation((0, 1, 0), math.pi / 2)),
                          gravcomp=1)
        tool0.add("geom", name="sensor", type="cylinder", size=(0.04, SENSOR_LENGTH_M / 2),
                  pos=(0, 0, SENSOR_LENGTH_M / 2), mass=SENSOR_MASS_KG,
                  rgba=(0.3, 0.3, 0.35, 1), contype=0, conaffinity=0)
        # The holder's frame: world-aligned at HOME_Q (pegs along -z, i.e. along tool0's z).
        # The wrist site is its rest pose on the flange: the frame the impedance controls.
        holder_quat = _quat(_rotation((0, 1, 0), math.pi))
        self.wrist_site = tool0.add("site", name="wrist", pos=(0, 0, SENSOR_LENGTH_M),
                                    quat=holder_quat, size=(0.004,))
        wrist = tool0.add("body", name="wrist", pos=(0, 0, SENSOR_LENGTH_M), quat=holder_quat,
                          gravcomp=1)
        wrist.add("inertial", pos=(0, 0, 0), mass=WRIST_MASS_KG, diaginertia=WRIST_INERTIA)
        moving = WRIST_MASS_KG + config.n_pegs * config.peg_mass_kg
        inertia = [moving] * 3 + [WRIST_INERTIA[0]] * 3
        self.wrist_joints = [
            wrist.add("joint", name=name, type=kind, axis=axis, stiffness=k,
                      damping=2.0 * math.sqrt(k * m))  # critically damped
            for (name, kind, axis), k, m in zip(WRIST_JOINTS, config.arm_wrist_stiffness,
                                                inertia)]
        self.holder = add_peg_holder(self._mjcf_root, wrist, config, gravcomp=1)
        span = float(np.abs(peg_offsets_mm(config)).max()) * MM
        self.holder.body.add("geom", name="plate", type="cylinder",
                             size=(span + config.peg_diameter_mm / 2 * MM + 0.01, 0.005),
                             pos=(0, 0, 0.005), mass=0, rgba=(0.5, 0.5, 0.55, 1),
                             contype=0, conaffinity=0)

    def _add_actuators(self, config: PegInHoleConfig) -> list[mjcf.Element]:
        """joint_pd: position (intvelocity) then velocity servos; otherwise torque motors."""
        actuator = self._mjcf_root.actuator
        if not self.joint_pd:
            return [actuator.add("motor", name=f"tau{i + 1}", joint=j, ctrlrange=(-lim, lim))
                    for i, (j, lim) in enumerate(zip(self.joints, TORQUE_LIMITS_NM))]
        servos = [actuator.add("intvelocity", name=f"q{i + 1}", joint=j, kp=kp,
                               actrange=IRB4600_JOINT_LIMITS_RAD[i])
                  for i, (j, kp) in enumerate(zip(self.joints, config.arm_kp))]
        return servos + [actuator.add("velocity", name=f"qdot{i + 1}", joint=j, kv=kd,
                                      ctrlrange=(-speed, speed))
                         for i, (j, kd, speed) in enumerate(
                             zip(self.joints, config.arm_kd, IRB4600_MAX_SPEED_RAD_S))]

    @property
    def joint_target(self) -> np.ndarray:
        """``joint_pd``: the desired joint angles q_d (rad)."""
        return self._q_target

    @property
    def impedance(self) -> TaskSpaceImpedance | None:
        """The impedance controller (``None`` in ``joint_pd``)."""
        return self._impedance

    # ------------------------------------------------------------------------------ specs
    def action_spec(self) -> specs.BoundedArray:
        size = 12 if self.joint_pd or self.config.arm_stiffness_action else 6
        return specs.BoundedArray(shape=(size,), dtype=np.float32, minimum=-1.0, maximum=1.0,
                                  name="action")

    def extra_observations(self) -> dict[str, np.ndarray]:
        """``joint_pd`` only: ``joint_pos`` (rad) and ``joint_vel`` (rad/s), joints 1-6."""
        return self._observations

    # -------------------------------------------------------------------------- physics
    def bind_physics(self, physics: Any) -> None:
        super().bind_physics(physics)
        d = self._data
        self._ft_site_id = int(physics.bind(self.holder.ft_site).element_id)
        self._wrist_site_id = int(physics.bind(self.wrist_site).element_id)
        self._site_mat = d.site_xmat[self._ft_site_id].reshape(3, 3)
        if self.joint_pd:
            if not np.array_equal(physics.bind(self.actuators[:6]).actadr, np.arange(6)):
                raise RuntimeError("the arm's position servos must be the model's first six")
            self._act = d.act[:6]
            self._ctrl_position, self._ctrl_velocity = d.ctrl[:6], d.ctrl[6:12]
            self._impedance = None
        else:
            self._impedance = TaskSpaceImpedance(self._model, d, self._wrist_site_id,
                                                 self.config, rest_q=np.array(HOME_Q))

    def reset_pose(self, physics: Any, position: np.ndarray, rotation: np.ndarray) -> None:
        m, d = self._model, self._data
        self._pose_target[:3] = position
        self._pose_target[3:] = rotation
        np.add(self._pose_target, self._site_offset, out=self._site_target)
        d.qpos[:12] = 0.0
        d.qpos[:6] = HOME_Q
        d.qvel[:12] = 0.0
        _inverse_kinematics(m, d, self._wrist_site_id, self._site_target[:3],
                            _euler_matrix(rotation))
        if self.joint_pd:
            self._q_target[:] = self.qpos
            self._act[:] = self.qpos
            self._ctrl_position[:] = 0.0
            self._ctrl_velocity[:] = 0.0
        else:
            self._impedance.reset(self._site_target)
        self.update_observations()

    def apply_action(self, action: np.ndarray, observation: np.ndarray) -> None:
        if self.joint_pd:
            self._q_target += action[:6] * self._joint_step
            np.clip(self._q_target, self._q_low, self._q_high, out=self._q_target)
            np.subtract(self._q_target, self._act, out=self._ctrl_position)
            self._ctrl_position *= self._inv_control_dt
            np.multiply(action[6:], self._joint_velocity, out=self._ctrl_velocity)
            return
        self._pose_target += self._pose_action(action[:6], observation) * self._to_si
        np.clip(self._pose_target, self._pose_low, self._pose_high, out=self._pose_target)
        np.add(self._pose_target, self._site_offset, out=self._site_target)
        stiffness_action = action[6:] if self.config.arm_stiffness_action else None
        self._impedance.set_target(self._site_target, stiffness_action)

    def control_substep(self, substep: int) -> None:
        self._impedance.control(substep)

    def orientation(self, out: np.ndarray) -> None:
        out[:] = np.degrees(euler_xyz(self._site_mat, np.empty(3)))

    def update_observations(self) -> None:
        if self.joint_pd:
            self._observations["joint_pos"][:] = self.qpos
            self._observations["joint_vel"][:] = self.qvel


def _quat(rotation: np.ndarray) -> np.ndarray:
    quat = np.empty(4)
    mujoco.mju_mat2Quat(quat, rotation.ravel())
    return quat


def _euler_matrix(angles: np.ndarray) -> np.ndarray:
    """``Rx(rx) Ry(ry) Rz(rz)``."""
    return (_rotation((1, 0, 0), angles[0]) @ _rotation((0, 1, 0), angles[1])
            @ _rotation((0, 0, 1), angles[2]))


def _inverse_kinematics(m: mujoco.MjModel, d: mujoco.MjData, site_id: int, position: np.ndarray,
                        rotation: np.ndarray, iterations: int = 50, tolerance: float = 1e-10
                        ) -> None:
    """Gauss-Newton on the site pose from the current ``qpos`` (the start pose is a few mm and
    degrees from :data:`HOME_Q`, so a handful of iterations converge to ~1e-12 m)."""
    jac = np.zeros((6, m.nv))
    for _ in range(iterations):
        mujoco.mj_kinematics(m, d)
        mujoco.mj_comPos(m, d)
        current = d.site_xmat[site_id].reshape(3, 3)
        delta = rotation @ current.T
        error = np.concatenate([
            position - d.site_xpos[site_id],
            0.5 * np.array([delta[2, 1] - delta[1, 2], delta[0, 2] - delta[2, 0],
                            delta[1, 0] - delta[0, 1]]),
        ])
        if float(error @ error) < tolerance**2:
            return
        mujoco.mj_jacSite(m, d, jac[:3], jac[3:], site_id)
        d.qpos[:6] += np.linalg.solve(jac[:, :6], error)
    raise RuntimeError("the arm's inverse kinematics did not converge on the start pose")
