"""Typed, validated configuration of the peg-in-hole task and of its domain randomisation.

Every knob of the simulator lives in :class:`PegInHoleConfig`; nothing is built before it has
been validated, so a bad value fails with a message that names the field and its allowed range
instead of surfacing later as a MuJoCo compile error or an unstable simulation.
Units are in the field names (``_mm``, ``_deg``, ``_n`` for newton, ``_nm`` for newton-metre,
``_s`` for seconds) because the paper states its task in millimetres and degrees while MuJoCo
works in SI units.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any, Literal, NamedTuple

from aac_rl.validation import check_range, check_vector, from_mapping

ActionMode = Literal["delta_pose", "residual_force", "residual_additive", "joint_pd",
                     "impedance"]
ACTION_MODES: tuple[str, ...] = ("delta_pose", "residual_force", "residual_additive", "joint_pd",
                                 "impedance")
RESIDUAL_MODES: tuple[str, ...] = ("residual_force", "residual_additive")
"""Action modes in which the env runs the PD force controller and the action is a residual."""
Robot = Literal["cartesian", "irb4600"]
ROBOT_ACTION_MODES: Mapping[str, tuple[str, ...]] = MappingProxyType({
    "cartesian": ("delta_pose", "residual_force", "residual_additive"),
    "irb4600": ("joint_pd", "impedance", "residual_force", "residual_additive"),
})
"""The robots and the action modes each supports. On the arm the residual modes run on top of
the task-space impedance controller (``impedance`` is the arm's ``delta_pose``)."""
ROBOTS: tuple[str, ...] = tuple(ROBOT_ACTION_MODES)

IRB4600_JOINT_LIMITS_RAD: tuple[tuple[float, float], ...] = (
    (-math.pi, math.pi), (-1.571, 2.618), (-math.pi, 1.309),
    (-6.981, 6.981), (-2.182, 2.094), (-6.981, 6.981),
)
"""Joint ranges of the ABB IRB 4600-40/2.55 (ROS-Industrial ``abb_irb4600_support``)."""
IRB4600_MAX_SPEED_RAD_S: tuple[float, ...] = (3.054, 3.054, 3.054, 4.363, 4.363, 6.283)
"""Joint speed limits of the same arm."""

Range = tuple[float, float]
"""A closed interval ``(low, high)`` sampled uniformly once per episode."""


class PaperSetting(NamedTuple):
    """One of the paper's three contact settings (Figs. 3-8)."""

    friction: float
    clearance_mm: float


PAPER_SETTINGS: Mapping[str, PaperSetting] = MappingProxyType(
    {
        # f<friction x 10>_c<clearance in mm, "05" = 0.5 mm>
        "f05_c1": PaperSetting(friction=0.5, clearance_mm=1.0),
        "f05_c05": PaperSetting(friction=0.5, clearance_mm=0.5),
        "f10_c1": PaperSetting(friction=1.0, clearance_mm=1.0),
    }
)
"""The paper's settings by name: ``f05_c1`` (friction 0.5, clearance 1 mm, the training
setting of the transfer experiments), ``f05_c05`` (friction 0.5, clearance 0.5 mm) and
``f10_c1`` (friction 1.0, clearance 1 mm)."""


@dataclasses.dataclass(frozen=True)
class PegInHoleConfig:
    """The whole peg-in-hole task: geometry, contact, timing, safety, reward, sensing, action.

    Defaults are the paper's task (Hou et al.): 30 mm holes, 1 mm clearance, friction 0.5,
    +-1 mm hole position noise, 200-step episodes, 40 mm goal depth, reward eq. (5); the
    contact parameters and force bounds are the ones measured to work for this MuJoCo model
    (see ``docs/envs.md``).
    """

    # --- geometry -------------------------------------------------------------------------
    n_pegs: int = 1
    """Number of identical peg/hole pairs: 1 (single), 2 (dual, in a line) or 3 (triple,
    on an equilateral triangle)."""
    hole_diameter_mm: float = 30.0
    """Bore diameter of every hole."""
    clearance_mm: float = 1.0
    """Hole diameter minus peg diameter. The paper uses 0.5-1.5 mm; below 0.5 mm the
    timestep must be at most 1 ms or the peg tunnels through the wall."""
    hole_depth_mm: float = 45.0
    """Bore depth; must exceed ``goal_depth_mm`` so success does not need bottoming out."""
    peg_length_mm: float = 50.0
    peg_mass_kg: float = 0.1
    chamfer_mm: float = 2.0
    """Radial width of the chamfer at the hole entrance (0 = sharp edge)."""
    chamfer_angle_deg: float = 60.0
    """Chamfer angle from the horizontal; straight insertion needs friction below its tangent
    (a 45 deg chamfer self-locks at friction 1)."""
    wall_mm: float = 8.0
    """Radial thickness of the fixture around each chamfer."""
    n_sectors: int = 16
    """Convex sector meshes per hole (MuJoCo collides convex hulls only, so the bore is a ring
    of convex pieces)."""
    peg_spacing_mm: float = 70.0
    """Distance between neighbouring pegs (and holes)."""
    hole_noise_mm: float = 1.0
    """Half-width of the uniform per-episode offset of the fixture in x and y. The offset is
    not observed: the position in the observation is measured against the nominal hole."""
    start_height_mm: float = 5.0
    """Gap between the peg tips and the hole top at the start of an episode."""
    init_rot_noise_deg: float = 0.5
    """Half-width of the uniform initial rotation about each axis."""

    # --- contact ----------------------------------------------------------------------------
    friction: float = 0.5
    """Coulomb (sliding) friction coefficient between pegs and fixture."""

    # --- timing -----------------------------------------------------------------------------
    timestep_s: float = 0.002
    """Physics timestep."""
    n_substeps: int = 10
    """Physics steps per control step: the control rate is ``1 / (timestep_s * n_substeps)``
    (50 Hz by default)."""
    episode_steps: int = 200
    """Control steps before the episode is truncated."""
    goal_depth_mm: float = 40.0
    """Insertion depth (hole top to peg tip) every peg must reach for success."""

    # --- robot ------------------------------------------------------------------------------
    stiffness_n_per_m: float = 3000.0
    """Translational stiffness of the end effector's position servos."""
    rot_stiffness_nm_per_rad: float = 60.0
    """Rotational stiffness of the end effector's position servos."""
    workspace_xy_mm: float = 20.0
    """The control target is clipped to +- this distance from the nominal hole in x and y."""
    workspace_up_mm: float = 50.0
    """The control target is clipped to at most this height above the hole top."""
    workspace_rot_deg: float = 10.0
    """The control target's rotation is clipped to +- this angle about each axis."""

    # --- arm (robot="irb4600"; ignored by the Cartesian end effector) --------------------------
    robot: Robot = "cartesian"
    """``cartesian``: the compliant floating end effector (joint servos along x, y, z and three
    rotations). ``irb4600``: the paper's ABB IRB 4600-40/2.55 arm with a wrist F/T sensor; its
    action modes are ``joint_pd`` (paper eq. 8), ``impedance`` (eq. 9) and the residual modes
    on top of the impedance controller (:data:`ROBOT_ACTION_MODES`)."""
    arm_kp: tuple[float, ...] = (8000.0, 8000.0, 5000.0, 400.0, 400.0, 200.0)
    """``joint_pd``: proportional gain per joint (Nm/rad), joints 1-6."""
    arm_kd: tuple[float, ...] = (800.0, 800.0, 400.0, 20.0, 20.0, 10.0)
    """``joint_pd``: derivative gain per joint (Nm s/rad), joints 1-6."""
    arm_joint_step_deg: tuple[float, ...] = (0.05, 0.05, 0.05, 0.2, 0.2, 0.2)
    """``joint_pd``: change of the desired joint angle per control step at action +-1."""
    arm_joint_velocity_deg_s: tuple[float, ...] = (2.5, 2.5, 2.5, 10.0, 10.0, 10.0)
    """``joint_pd``: desired joint velocity at action +-1 (at most the joint's speed limit)."""
    arm_stiffness: tuple[float, ...] = (3000.0, 3000.0, 3000.0, 60.0, 60.0, 60.0)
    """``impedance``: task-space stiffness K_d of the F/T frame, (N/m) x 3 then (Nm/rad) x 3."""
    arm_damping: tuple[float, ...] | None = None
    """``impedance``: task-space damping B_d, (N s/m) x 3 then (Nm s/rad) x 3; ``None``:
    critically damped, ``2 sqrt(K_d Lambda)`` with the arm's task-space inertia Lambda at the
    start pose (diagonal)."""
    arm_stiffness_action: bool = False
    """``impedance``: the action has 6 more entries that scale K_d per axis (variable
    compliance): ``K = K_d * exp(a * log(arm_stiffness_scale_max))``."""
    arm_stiffness_scale_max: float = 4.0
    """``impedance`` with ``arm_stiffness_action``: the largest factor the stiffness can be
    multiplied (or divided) by."""
    arm_wrist_stiffness: tuple[float, ...] = (3000.0, 3000.0, 3000.0, 60.0, 60.0, 60.0)
    """Springs of the compliant wrist between flange and pegs (the paper's Webots F/T sensor is
    a chain of 3 linear and 3 rotational joints), (N/m) x 3 then (Nm/rad) x 3; critically
    damped. At most what the timestep integrates stably (the wrist's 1 kg and 5e-3 kg m^2)."""
    arm_nullspace_kp: float = 50.0
    """``impedance``: joint stiffness (Nm/rad) pulling towards the start posture inside the
    task's null space (which a 6-DOF arm only has near singularities)."""

    # --- safety -----------------------------------------------------------------------------
    force_limit_xy_n: float = 50.0
    """The episode fails when |Fx| or |Fy| (step average, noise free) reaches this."""
    force_limit_z_n: float = 100.0
    """The episode fails when |Fz| reaches this."""
    torque_limit_nm: float = 3.0
    """The episode fails when any |torque| component reaches this."""

    # --- reward (paper eq. 5) -----------------------------------------------------------------
    step_reward: float = -0.1
    """Reward of every step that neither succeeds nor fails (paper: -0.1; authors' code -0.01)."""
    success_reward: float = 1.0
    """Success gives ``success_reward * (1 - N / episode_steps)`` after N steps."""
    unsafe_reward: float = -1.0
    """Failure gives ``unsafe_reward * (1 - D_t / goal_depth)`` at insertion depth D_t."""

    # --- force/torque sensing -------------------------------------------------------------------
    ft_noise_n: float = 0.0
    """Standard deviation of the Gaussian noise added to each force reading."""
    ft_noise_torque_arm_m: float = 0.05
    """Torque noise std is ``ft_noise_n * ft_noise_torque_arm_m`` (a force error at the peg
    tip, one peg length below the sensor), so one number sets the sensor's noise level."""
    ft_force_bias_n: tuple[float, float, float] = (0.0, 0.0, 0.0)
    """Constant offset added to the force reading (an untared sensor)."""
    ft_torque_bias_nm: tuple[float, float, float] = (0.0, 0.0, 0.0)
    ft_filter_window: int = 1
    """Moving average over this many control steps of the (noisy) F/T reading; 1 = off.
    The authors' code uses 10."""

    # --- action -----------------------------------------------------------------------------
    action_mode: ActionMode = "delta_pose"
    """``delta_pose``: the action is the change of the pose target. ``residual_force``: the
    action rescales, per axis, the output of the built-in PD force controller:
    ``delta = pd(observation) * (1 + action)`` (the authors' code for residual RL).
    ``residual_additive``: the action adds to it, ``delta = pd(observation) + action * scale``
    (paper eq. 7, ``u = pi_C(s) + pi_theta(s)``): unlike a rescaling, it can move the pegs where
    the controller would not, e.g. sideways when the hole is beyond the chamfer's reach. Both
    residual modes clip ``delta`` to the action scales; a zero action is the controller."""
    action_pos_scale_mm: float = 2.0
    """Translation of the target per control step at action +-1."""
    action_rot_scale_deg: float = 1.0
    """Rotation of the target per control step at action +-1."""
    force_target_n: float = 15.0
    """Contact force along z the PD force controller pushes with (authors' code: 15 N)."""
    force_gain_mm_per_n: float = 0.1
    """PD force controller: downward step per newton of force error."""
    comply_xy_mm_per_n: float = 0.2
    """PD force controller: lateral step along the lateral contact force, per newton."""
    comply_rot_deg_per_nm: float = 2.0
    """PD force controller: rotation step along the contact torque, per newton-metre."""
    center_gain: float = 0.05
    """PD force controller: fraction of the lateral / angular error to the nominal pose
    removed per step (keeps the search centred on the nominal hole)."""

    def __post_init__(self) -> None:
        inf = math.inf
        if not isinstance(self.n_pegs, int) or self.n_pegs not in (1, 2, 3):
            raise ValueError(f"n_pegs={self.n_pegs!r} is outside its allowed range {{1, 2, 3}}")
        if self.robot not in ROBOTS:
            raise ValueError(f"robot={self.robot!r} is not one of the allowed values {ROBOTS}")
        if self.action_mode not in ACTION_MODES:
            raise ValueError(
                f"action_mode={self.action_mode!r} is not one of the allowed values {ACTION_MODES}"
            )
        if self.action_mode not in ROBOT_ACTION_MODES[self.robot]:
            raise ValueError(
                f"action_mode={self.action_mode!r} is not valid for robot={self.robot!r}; "
                f"allowed: {ROBOT_ACTION_MODES[self.robot]}"
            )
        for name in ("n_sectors", "n_substeps", "episode_steps", "ft_filter_window"):
            if not isinstance(getattr(self, name), int):
                raise ValueError(f"{name}={getattr(self, name)!r} must be an integer")
        check_range("hole_diameter_mm", self.hole_diameter_mm, 1.0, 200.0)
        check_range(
            "clearance_mm",
            self.clearance_mm,
            0.0,
            self.hole_diameter_mm,
            low_open=True,
            high_open=True,
            hint=" (0 < clearance < hole_diameter_mm)",
        )
        if self.clearance_mm < 0.5:
            check_range(
                "timestep_s",
                self.timestep_s,
                0.0,
                0.001,
                low_open=True,
                hint=f" for clearance_mm={self.clearance_mm} < 0.5 (a coarser step tunnels)",
            )
        check_range("hole_depth_mm", self.hole_depth_mm, 1.0, 500.0)
        check_range(
            "goal_depth_mm",
            self.goal_depth_mm,
            0.0,
            self.hole_depth_mm,
            low_open=True,
            high_open=True,
            hint=" (0 < goal_depth_mm < hole_depth_mm)",
        )
        check_range(
            "peg_length_mm",
            self.peg_length_mm,
            self.goal_depth_mm,
            1000.0,
            low_open=True,
            hint=" (must exceed goal_depth_mm)",
        )
        check_range("peg_mass_kg", self.peg_mass_kg, 0.0, 100.0, low_open=True)
        check_range("chamfer_mm", self.chamfer_mm, 0.0, self.hole_diameter_mm / 2)
        check_range(
            "chamfer_angle_deg", self.chamfer_angle_deg, 0.0, 90.0, low_open=True, high_open=True
        )
        chamfer_depth = self.chamfer_mm * math.tan(math.radians(self.chamfer_angle_deg))
        if chamfer_depth >= self.hole_depth_mm:
            raise ValueError(
                f"chamfer_mm={self.chamfer_mm} at chamfer_angle_deg={self.chamfer_angle_deg} is "
                f"{chamfer_depth:.1f} mm deep; it must be shallower than hole_depth_mm="
                f"{self.hole_depth_mm}"
            )
        check_range("wall_mm", self.wall_mm, 0.0, 500.0, low_open=True)
        check_range("n_sectors", self.n_sectors, 8, 64)
        outer_diameter = self.hole_diameter_mm + 2 * (self.chamfer_mm + self.wall_mm)
        if self.n_pegs > 1:
            check_range(
                "peg_spacing_mm",
                self.peg_spacing_mm,
                outer_diameter,
                inf,
                hint=" (holes may not overlap: at least hole_diameter_mm + "
                "2 * (chamfer_mm + wall_mm))",
            )
        check_range(
            "hole_noise_mm", self.hole_noise_mm, 0.0, self.hole_diameter_mm / 2, high_open=True
        )
        check_range("start_height_mm", self.start_height_mm, 0.0, self.workspace_up_mm)
        check_range("init_rot_noise_deg", self.init_rot_noise_deg, 0.0, self.workspace_rot_deg)
        check_range("friction", self.friction, 0.0, inf)
        check_range("timestep_s", self.timestep_s, 0.0, 0.01, low_open=True)
        check_range("n_substeps", self.n_substeps, 1, 1000)
        check_range("episode_steps", self.episode_steps, 1, 1_000_000)
        check_range("stiffness_n_per_m", self.stiffness_n_per_m, 0.0, 1e6, low_open=True)
        check_range(
            "rot_stiffness_nm_per_rad", self.rot_stiffness_nm_per_rad, 0.0, 1e5, low_open=True
        )
        check_range("workspace_xy_mm", self.workspace_xy_mm, self.hole_noise_mm, 500.0)
        check_range("workspace_up_mm", self.workspace_up_mm, 0.0, 500.0, low_open=True)
        check_range("workspace_rot_deg", self.workspace_rot_deg, 0.0, 45.0, low_open=True)
        for name in ("force_limit_xy_n", "force_limit_z_n", "torque_limit_nm"):
            check_range(name, getattr(self, name), 0.0, inf, low_open=True)
        for name in ("step_reward", "success_reward", "unsafe_reward"):
            check_range(name, getattr(self, name), -1e6, 1e6)
        check_range("ft_noise_n", self.ft_noise_n, 0.0, 1e3)
        check_range("ft_noise_torque_arm_m", self.ft_noise_torque_arm_m, 0.0, 10.0)
        for name in ("ft_force_bias_n", "ft_torque_bias_nm"):
            bias = getattr(self, name)
            if len(bias) != 3:
                raise ValueError(f"{name}={bias!r} must have 3 components (x, y, z)")
            for i, b in enumerate(bias):
                check_range(f"{name}[{i}]", float(b), -1e3, 1e3)
        check_range("ft_filter_window", self.ft_filter_window, 1, 1000)
        check_range("action_pos_scale_mm", self.action_pos_scale_mm, 0.0, 50.0, low_open=True)
        check_range("action_rot_scale_deg", self.action_rot_scale_deg, 0.0, 10.0, low_open=True)
        check_range(
            "force_target_n",
            self.force_target_n,
            0.0,
            self.force_limit_z_n,
            high_open=True,
            hint=" (0 <= force_target_n < force_limit_z_n)",
        )
        for name in ("force_gain_mm_per_n", "comply_xy_mm_per_n", "comply_rot_deg_per_nm"):
            check_range(name, getattr(self, name), 0.0, 100.0)
        check_range("center_gain", self.center_gain, 0.0, 1.0)
        self._check_arm()

    def _check_arm(self) -> None:
        """The arm's fields: their types and ranges for both robots (a preset stays valid when
        the robot is switched); the timestep-dependent bounds only for the arm."""
        check_vector("arm_kp", self.arm_kp, 6, 0.0, 1e6, low_open=True)
        check_vector("arm_kd", self.arm_kd, 6, 0.0, 1e5, low_open=True)
        # Diagonal K_d and B_d: positive definite exactly when every entry is > 0.
        check_vector("arm_stiffness", self.arm_stiffness, 6, 0.0, 1e6, low_open=True,
                     hint=" (K_d must be positive definite)")
        check_vector("arm_joint_step_deg", self.arm_joint_step_deg, 6, 0.0, 5.0, low_open=True)
        check_vector("arm_joint_velocity_deg_s", self.arm_joint_velocity_deg_s, 6, 0.0, 360.0,
                     low_open=True)
        for i, speed in enumerate(IRB4600_MAX_SPEED_RAD_S):
            check_range(f"arm_joint_velocity_deg_s[{i}]", self.arm_joint_velocity_deg_s[i],
                        0.0, round(math.degrees(speed), 1), low_open=True,
                        hint=" (at most the joint's speed limit)")
        if self.arm_damping is not None:
            check_vector("arm_damping", self.arm_damping, 6, 0.0, 1e5, low_open=True,
                         hint=" (B_d must be positive definite)")
        if not isinstance(self.arm_stiffness_action, bool):
            raise ValueError(f"arm_stiffness_action={self.arm_stiffness_action!r} must be a bool")
        check_range("arm_stiffness_scale_max", self.arm_stiffness_scale_max, 1.0, 100.0)
        check_range("arm_nullspace_kp", self.arm_nullspace_kp, 0.0, 1e5)
        check_vector("arm_wrist_stiffness", self.arm_wrist_stiffness, 6, 0.0, math.inf,
                     low_open=True)
        if self.robot != "irb4600":
            return
        # Explicit spring on the 1 kg / 5e-3 kg m^2 wrist: keep omega * timestep <= 0.5.
        stable = 0.25 / self.timestep_s**2
        for i, k in enumerate(self.arm_wrist_stiffness):
            high = stable * (1.0 if i < 3 else 5e-3)
            check_range(f"arm_wrist_stiffness[{i}]", k, 0.0, high, low_open=True,
                        hint=f" (stable at timestep_s={self.timestep_s})")

    @property
    def control_timestep_s(self) -> float:
        """Duration of one control step."""
        return self.timestep_s * self.n_substeps

    @property
    def peg_diameter_mm(self) -> float:
        return self.hole_diameter_mm - self.clearance_mm

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any]) -> PegInHoleConfig:
        """Build from a (Hydra / YAML) mapping; unknown keys raise ``ValueError``."""
        return from_mapping(cls, mapping)

    @classmethod
    def from_setting(cls, name: str, **overrides: Any) -> PegInHoleConfig:
        """The config of a named :data:`PAPER_SETTINGS` entry, plus ``overrides``."""
        if name not in PAPER_SETTINGS:
            raise ValueError(f"unknown paper setting {name!r}; valid: {sorted(PAPER_SETTINGS)}")
        return cls(**{**PAPER_SETTINGS[name]._asdict(), **overrides})


ValueOrRange = float | Range | None


def _check_value_or_range(name: str, value: ValueOrRange, low: float, high: float) -> None:
    if value is None:
        return
    if isinstance(value, (int, float)):
        check_range(name, float(value), low, high)
        return
    if len(value) != 2:
        raise ValueError(f"{name}={value!r} must be a number, a (low, high) pair or None")
    lo, hi = (float(v) for v in value)
    check_range(f"{name}[0]", lo, low, high)
    check_range(f"{name}[1]", hi, low, high)
    if lo > hi:
        raise ValueError(f"{name}={value!r}: low must not exceed high")


@dataclasses.dataclass(frozen=True)
class RandomizationConfig:
    """Per-episode dynamics: each field an exact value, a ``(low, high)`` range sampled
    uniformly at every reset, or ``None`` to keep the task configuration's value.

    Exact values are what transfer tests need (train at one setting, evaluate at another
    without rebuilding the env); ranges give domain randomisation (paper Sec. 3.4).
    Bounds that depend on the task (clearance below the hole diameter) are checked against
    the :class:`PegInHoleConfig` when the transform is attached.
    """

    friction: ValueOrRange = None
    clearance_mm: ValueOrRange = None
    hole_noise_mm: ValueOrRange = None
    """Half-width of the hole offset distribution, itself per-episode."""
    ft_noise_n: ValueOrRange = None

    def __post_init__(self) -> None:
        inf = math.inf
        _check_value_or_range("friction", self.friction, 0.0, inf)
        _check_value_or_range("clearance_mm", self.clearance_mm, 0.0, inf)
        if self.clearance_mm is not None and _low(self.clearance_mm) <= 0:
            raise ValueError(f"clearance_mm={self.clearance_mm!r} must be > 0")
        _check_value_or_range("hole_noise_mm", self.hole_noise_mm, 0.0, inf)
        _check_value_or_range("ft_noise_n", self.ft_noise_n, 0.0, 1e3)

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any]) -> RandomizationConfig:
        """Build from a (Hydra / YAML) mapping; unknown keys raise ``ValueError``."""
        return from_mapping(cls, mapping)

    def check_against(self, config: PegInHoleConfig) -> None:
        """Raise ``ValueError`` if a value or range leaves what ``config`` can simulate."""
        if self.clearance_mm is not None:
            c_low, c_high = _low(self.clearance_mm), _high(self.clearance_mm)
            check_range(
                "randomization.clearance_mm",
                c_high,
                0.0,
                config.hole_diameter_mm,
                high_open=True,
                hint=" (below the hole diameter)",
            )
            if c_low < 0.5 and config.timestep_s > 0.001:
                raise ValueError(
                    f"randomization.clearance_mm={self.clearance_mm!r} goes below 0.5 mm, "
                    f"which needs timestep_s <= 0.001 (got {config.timestep_s})"
                )
        if self.hole_noise_mm is not None:
            check_range(
                "randomization.hole_noise_mm",
                _high(self.hole_noise_mm),
                0.0,
                config.workspace_xy_mm,
                hint=" (within workspace_xy_mm)",
            )


def _low(value: float | Range) -> float:
    return float(value) if isinstance(value, (int, float)) else float(value[0])


def _high(value: float | Range) -> float:
    return float(value) if isinstance(value, (int, float)) else float(value[1])
