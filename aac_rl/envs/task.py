"""The peg-in-hole composer ``Task`` (in the style of dm_control's ``manipulation/lift.py``).

The task is robot-agnostic: it composes the fixture arena with a robot entity from
:mod:`aac_rl.envs.robots` (chosen by ``config.robot``), which owns its action spec, its servo
target and its controller. Per control step the task validates the action and hands it to the
robot (``before_step``), steps the physics while accumulating the F/T sensor and the peak
contact force over the substeps (``before_substep`` / ``after_substep``), and then computes,
once, everything the step returns (``after_step``): the 12-D observation, success, safety,
reward and termination. The observables only hand out those cached arrays, which keeps the
per-step Python lean.

Per-episode dynamics (friction, clearance, hole noise, F/T noise) are applied in
``initialize_episode`` by writing the compiled model (``geom_friction``, ``geom_size`` +
``mj_setConst``, ``mocap_pos``) — no recompilation. They come from the config unless
:attr:`PegInHoleTask.dynamics_overrides` says otherwise; the domain-randomisation transform
fills it before every reset.
"""

from __future__ import annotations

import collections
import math
from typing import Any

import mujoco
import numpy as np
from dm_control import composer
from dm_control.composer.observation import observable
from dm_env import specs

from aac_rl.envs.config import PegInHoleConfig
from aac_rl.envs.model import MM, FixtureArena
from aac_rl.envs.robots import make_robot

DR_PARAM_NAMES: tuple[str, ...] = (
    "friction", "clearance_mm", "hole_offset_x_mm", "hole_offset_y_mm", "ft_noise_n",
)
"""Order of the entries of ``dr_params``: the true dynamics of the current episode."""

OBSERVATION_NAMES: tuple[str, ...] = (
    "x_mm", "y_mm", "z_mm", "rx_deg", "ry_deg", "rz_deg",
    "fx_n", "fy_n", "fz_n", "tx_nm", "ty_nm", "tz_nm",
)
"""Order of the entries of ``observation``: peg-tip centroid relative to the *nominal* hole
top (the hole offset is not observed), the holder's orientation (the Cartesian end
effector's hinge angles; for the arm the same x-y-z angles of its holder frame), and the F/T
reading (the load the contacts put on the pegs, in the sensor frame: Fz > 0 when pushing
down)."""

DYNAMICS_KEYS: tuple[str, ...] = ("friction", "clearance_mm", "hole_noise_mm", "ft_noise_n")


class PegInHoleTask(composer.Task):
    """Insert 1-3 pegs into a chamfered fixture with an F/T-sensing robot."""

    def __init__(self, config: PegInHoleConfig) -> None:
        self.config = config
        self._arena = FixtureArena(config)
        self._robot = make_robot(config)
        self._arena.attach(self._robot)
        if self._robot.floor_height_m is not None:
            self._arena.stand_on_floor(self._robot.floor_height_m)
        self.set_timesteps(control_timestep=config.control_timestep_s,
                           physics_timestep=config.timestep_s)
        self.dynamics_overrides: dict[str, float] = {}
        """Per-episode values of :data:`DYNAMICS_KEYS` for the next reset (the rest come from
        the config); written by :class:`~aac_rl.envs.randomization.DomainRandomization`."""

        self._ft_bias = np.array(config.ft_force_bias_n + config.ft_torque_bias_nm)
        self._action_shape = self._robot.action_spec().shape

        # Per-episode / per-step state, written in place.
        self._start = np.zeros(3)
        self._ft_samples = np.zeros((config.n_substeps, 6))
        """The raw F/T reading of every physics step of the current control step."""
        self._ft_window = np.zeros((config.ft_filter_window, 6))
        self._steps = 0
        self._observation = np.zeros(12, np.float32)
        self._success = np.zeros(1, bool)
        self._unstable = np.zeros(1, bool)
        self._max_force = np.zeros(1, np.float32)
        self._dr_params = np.zeros(len(DR_PARAM_NAMES), np.float32)
        self._ft_noise_std = np.zeros(6)
        self._terminated = False
        self._truncated = False
        self._reward = 0.0
        self._clearance_in_model = config.clearance_mm

        # The agent's observation is the one composer observable; the episode's outcome and
        # privileged dynamics are per-step *info* (see ``info``), which keeps them out of a
        # policy's input by construction and spares composer's per-observable bookkeeping.
        obs = observable.Generic(lambda physics: self._observation)
        obs.enabled = True
        self._task_observables = collections.OrderedDict(observation=obs)
        self._extra_observations = self._robot.extra_observations()
        for name, array in self._extra_observations.items():
            extra = observable.Generic(lambda physics, array=array: array)
            extra.enabled = True
            self._task_observables[name] = extra
        self.info: collections.OrderedDict[str, np.ndarray] = collections.OrderedDict(
            success=self._success, unstable=self._unstable, max_force=self._max_force,
            dr_params=self._dr_params)
        """Per-step outputs besides the observation, updated in place every step: ``success``
        and ``unstable`` (bool (1,)), ``max_force`` (peak contact force of the step, N) and
        ``dr_params`` (the episode's true dynamics, :data:`DR_PARAM_NAMES`)."""
        self.info_specs = collections.OrderedDict(
            (name, specs.Array(shape=array.shape, dtype=array.dtype, name=name))
            for name, array in self.info.items())

    # ----------------------------------------------------------------------------- structure
    @property
    def physics_steps_per_control_step(self) -> int:
        # One composer substep per control step: the task steps the physics itself (see
        # before_substep). control_timestep stays n_substeps * timestep.
        return 1

    @property
    def root_entity(self) -> FixtureArena:
        return self._arena

    @property
    def task_observables(self) -> collections.OrderedDict:
        return self._task_observables

    @property
    def robot(self):
        """The robot entity (:class:`~aac_rl.envs.robots.base.Robot`)."""
        return self._robot

    def action_spec(self, physics: Any) -> specs.BoundedArray:
        return self._robot.action_spec()

    def get_reward_spec(self) -> specs.Array:
        return specs.Array(shape=(), dtype=np.float32, name="reward")

    def after_compile(self, physics: Any, random_state: np.random.RandomState) -> None:
        """Cache integer addresses and array views: named indexing costs microseconds."""
        bind = physics.bind
        self._model = physics.model.ptr
        self._data = physics.data.ptr
        d = self._data
        # Views (not copies) need contiguous addresses; the robot is the model's only
        # articulated entity, so its joints come first.
        self._robot.bind_physics(physics)
        self._qpos = self._robot.qpos
        holder = self._robot.holder
        force_adr = int(bind(holder.force_sensor).adr)
        torque_adr = int(bind(holder.torque_sensor).adr)
        if torque_adr != force_adr + 3:
            raise RuntimeError("the force and torque sensors must be adjacent")
        self._ft_raw = d.sensordata[force_adr:force_adr + 6]
        self._warning_counts = d.warning.number  # a live view, like dm_control's own check
        self._tip_centroid = d.site_xpos[int(bind(holder.tip_centroid).element_id)]
        self._tip_ids = np.asarray(bind(holder.tips).element_id)
        self._peg_ids = np.asarray(bind(holder.pegs).element_id)
        self._friction_ids = np.concatenate(
            [self._peg_ids, np.asarray(bind(self._arena.contact_geoms).element_id)])
        fixture_id = physics.model.name2id(self._arena.fixture.full_identifier, "body")
        self._mocap_id = int(physics.model.body_mocapid[fixture_id])
        self._clearance_in_model = self.config.clearance_mm

    # ------------------------------------------------------------------------------ episode
    def dynamics(self) -> dict[str, float]:
        """The per-episode dynamics the next reset will use."""
        c = self.config
        base = dict(friction=c.friction, clearance_mm=c.clearance_mm,
                    hole_noise_mm=c.hole_noise_mm, ft_noise_n=c.ft_noise_n)
        return {**base, **self.dynamics_overrides}

    def initialize_episode(self, physics: Any, random_state: np.random.RandomState) -> None:
        c = self.config
        dyn = self.dynamics()
        m, d = self._model, self._data
        m.geom_friction[self._friction_ids, 0] = dyn["friction"]
        if dyn["clearance_mm"] != self._clearance_in_model:
            # A larger peg keeps stale bounding volumes (and misses contacts) unless the
            # model's derived constants are recomputed.
            m.geom_size[self._peg_ids, 0] = (c.hole_diameter_mm - dyn["clearance_mm"]) / 2 * MM
            mujoco.mj_setConst(m, d)
            self._clearance_in_model = dyn["clearance_mm"]
        noise = dyn["hole_noise_mm"]
        offset_mm = random_state.uniform(-noise, noise, size=2)
        d.mocap_pos[self._mocap_id, :2] = offset_mm * MM
        d.mocap_pos[self._mocap_id, 2] = 0.0

        rot = np.radians(random_state.uniform(-c.init_rot_noise_deg, c.init_rot_noise_deg, 3))
        self._start[2] = c.start_height_mm * MM
        self._robot.reset_pose(physics, self._start, rot)
        mujoco.mj_forward(m, d)

        std = dyn["ft_noise_n"]
        self._ft_noise_std[:3] = std
        self._ft_noise_std[3:] = std * c.ft_noise_torque_arm_m
        self._dr_params[:] = (dyn["friction"], dyn["clearance_mm"], *offset_mm, std)
        self._steps = 0
        self._warnings = int(self._warning_counts.sum())
        self._terminated = self._truncated = False
        self._reward = 0.0
        self._unstable[0] = False
        self._max_force[0] = 0.0
        ft = self._sense(-self._ft_raw, random_state)
        self._ft_window[:] = ft
        self._update_observation(ft)
        self._success[0] = False

    # --------------------------------------------------------------------------------- step
    def before_step(self, physics: Any, action: np.ndarray,
                    random_state: np.random.RandomState) -> None:
        action = np.asarray(action, dtype=np.float64)
        if action.shape != self._action_shape or not math.isfinite(action.sum()):
            raise ValueError(f"action must be {self._action_shape[0]} finite numbers in "
                             f"[-1, 1], got {action!r}")
        action = np.clip(action, -1.0, 1.0)
        self._robot.apply_action(action, self._observation)

    def before_substep(self, physics: Any, action: np.ndarray,
                       random_state: np.random.RandomState) -> None:
        """Run the first ``n_substeps - 1`` physics steps; composer runs the last one.

        Composer's substep loop costs ~12 us of Python per physics step, twice the physics
        of a single peg, so the task reports one composer substep per control step (see
        :attr:`physics_steps_per_control_step`) and steps MuJoCo itself. Every physics step
        adds its F/T reading (taken by ``mj_step`` before integrating) to the step average.
        """
        m, d, ft, samples = self._model, self._data, self._ft_raw, self._ft_samples
        n = self.config.n_substeps
        if not self._robot.substep_control:
            for k in range(n - 1):
                mujoco.mj_step(m, d)
                samples[k] = ft
            # Composer's (legacy) physics.step() starts with mj_step2: bring the kinematics
            # up to date with the state the loop above integrated to.
            mujoco.mj_step1(m, d)
            return
        # A controller in Python: each physics step split at the point where positions and
        # velocities are propagated (mj_step1) and the forces are not yet integrated.
        control = self._robot.control_substep
        for k in range(n - 1):
            mujoco.mj_step1(m, d)
            control(k)
            mujoco.mj_step2(m, d)
            samples[k] = ft
        mujoco.mj_step1(m, d)
        control(n - 1)

    def after_substep(self, physics: Any, random_state: np.random.RandomState) -> None:
        self._ft_samples[-1] = self._ft_raw

    def after_step(self, physics: Any, random_state: np.random.RandomState) -> None:
        # Scalar Python arithmetic where possible: each small NumPy call costs ~1 us.
        c = self.config
        self._steps += 1
        # The sensor reports what the pegs exert on the flange; negate for the contact load.
        samples = self._ft_samples
        ft_true = samples.mean(axis=0)
        ft_true *= -1.0
        forces = samples[:, :3]
        peak = math.sqrt(float(np.einsum("ij,ij->i", forces, forces).max()))
        unstable = (int(self._warning_counts.sum()) > self._warnings
                    or not math.isfinite(float(ft_true.sum() + self._qpos.sum())))
        if unstable:
            ft_true[:] = 0.0
        ft = self._sense(ft_true, random_state)
        if c.ft_filter_window > 1:
            self._ft_window[self._steps % c.ft_filter_window] = ft
            ft = self._ft_window.mean(axis=0)
        self._update_observation(ft)
        if unstable:  # never hand a learner NaN: MuJoCo has reset the state, zero the rest
            np.nan_to_num(self._observation, copy=False, nan=0.0, posinf=0.0, neginf=0.0)
            for array in self._extra_observations.values():
                np.nan_to_num(array, copy=False, nan=0.0, posinf=0.0, neginf=0.0)
            peak = 0.0
        self._max_force[0] = peak

        fx, fy, fz, tx, ty, tz = ft_true.tolist()
        depth_mm = float(self._data.site_xpos[self._tip_ids, 2].max()) / -MM  # shallowest peg
        success = depth_mm >= c.goal_depth_mm and not unstable
        unsafe = (abs(fx) >= c.force_limit_xy_n or abs(fy) >= c.force_limit_xy_n
                  or abs(fz) >= c.force_limit_z_n
                  or max(abs(tx), abs(ty), abs(tz)) >= c.torque_limit_nm)
        if unstable:
            self._reward = 0.0  # as composer reports a divergence it catches itself
        elif success:
            self._reward = c.success_reward * (1.0 - self._steps / c.episode_steps)
        elif unsafe:
            reached = min(max(depth_mm, 0.0), c.goal_depth_mm) / c.goal_depth_mm
            self._reward = c.unsafe_reward * (1.0 - reached)
        else:
            self._reward = c.step_reward
        self._success[0] = success
        self._unstable[0] = unstable
        self._terminated = success or unsafe or unstable
        self._truncated = not self._terminated and self._steps >= c.episode_steps

    def _sense(self, ft_true: np.ndarray, random_state: np.random.RandomState) -> np.ndarray:
        """The F/T reading: true load + bias + Gaussian noise (drawn only when enabled, so
        noise-free runs do not consume random numbers)."""
        ft = ft_true + self._ft_bias
        if self._ft_noise_std[0] > 0.0:
            ft += self._ft_noise_std * random_state.standard_normal(6)
        return ft

    def _update_observation(self, ft: np.ndarray) -> None:
        obs = self._observation
        obs[0:3] = self._tip_centroid / MM
        self._robot.orientation(obs[3:6])
        obs[6:12] = ft
        self._robot.update_observations()

    # ------------------------------------------------------------------------------ outcome
    def get_reward(self, physics: Any) -> float:
        return self._reward

    def should_terminate_episode(self, physics: Any) -> bool:
        return self._terminated or self._truncated

    def get_discount(self, physics: Any) -> float:
        # Composer's default discount is 1 even on termination, which TorchRL (and any
        # bootstrapping learner) would read as a time-limit truncation.
        return 0.0 if self._terminated else 1.0


def make_composer_env(config: PegInHoleConfig | None = None,
                      seed: int | np.random.RandomState | None = None) -> composer.Environment:
    """The peg-in-hole task as a ``composer.Environment`` (the one thing every adapter wraps).

    The MJCF is compiled once (per-episode dynamics are written into the compiled model);
    physics errors end the episode instead of raising; the task truncates the episode itself
    after ``episode_steps`` so the time limit is exact.
    """
    return composer.Environment(
        PegInHoleTask(config or PegInHoleConfig()),
        random_state=seed,
        strip_singleton_obs_buffer_dim=True,
        recompile_mjcf_every_episode=False,
        raise_exception_on_physics_error=False,
        legacy_step=True,  # kinematics up to date after a step (before_substep relies on it)
    )
