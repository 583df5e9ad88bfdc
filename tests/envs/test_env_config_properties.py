"""Property: any configuration, for either robot, is built or refused naming its field.

Hypothesis draws a robot and an action mode (valid ones and not), and one field set to a value
around or beyond its valid range (negative, zero, tiny, huge, NaN, inf, wrong length, wrong
type). Every draw must either raise ``ValueError`` naming the offending field before anything is
compiled, or give a config from which an env builds and steps (checked for a few draws: the
rest stop at validation, which is what keeps this fast) — never a MuJoCo compile error, a
crash or a hang.
"""

import math

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from aac_rl.envs import PegInHoleConfig, make_composer_env
from aac_rl.envs.config import ROBOT_ACTION_MODES

SPECIAL = [math.nan, math.inf, -math.inf, -1.0, 0.0, 1e-9, 1e9]


def _scalars(*typical):
    return st.sampled_from(SPECIAL + list(typical)) | st.floats(-1e4, 1e4)


def _vectors(*typical):
    """6-vectors (mostly), some with one entry out of range, some of the wrong length."""
    good = st.sampled_from(typical)
    broken = st.tuples(good, st.integers(0, 5), st.sampled_from(SPECIAL)).map(
        lambda t: tuple(v if i != t[1] else t[2] for i, v in enumerate(t[0])))
    wrong_length = st.lists(st.floats(0.1, 100.0), min_size=0, max_size=8).map(tuple)
    return good | broken | wrong_length


FIELDS = {
    # the arm's fields
    "arm_kp": _vectors((8000.0,) * 3 + (400.0,) * 3, (1.0,) * 6, (2e6,) * 6),
    "arm_kd": _vectors((800.0,) * 3 + (20.0,) * 3, (1e-3,) * 6),
    "arm_joint_step_deg": _vectors((0.05,) * 6, (5.0,) * 6, (6.0,) * 6),
    "arm_joint_velocity_deg_s": _vectors((2.5,) * 6, (175.0,) * 6, (170.0,) * 6),
    "arm_stiffness": _vectors((3000.0,) * 3 + (60.0,) * 3, (1e5,) * 6),
    "arm_damping": st.none() | _vectors((500.0,) * 3 + (5.0,) * 3),
    "arm_wrist_stiffness": _vectors((3000.0,) * 3 + (60.0,) * 3, (6e4,) * 3 + (300.0,) * 3,
                                    (1e5,) * 3 + (400.0,) * 3),
    "arm_stiffness_action": st.sampled_from([True, False, 1, "yes"]),
    "arm_stiffness_scale_max": _scalars(1.0, 4.0, 0.5, 100.0, 101.0),
    "arm_nullspace_kp": _scalars(0.0, 50.0, 2e5),
    # the task's fields the arm depends on
    "timestep_s": _scalars(0.002, 0.001, 0.005, 0.02),
    "n_substeps": st.sampled_from([0, 1, 10, 2.5, -3]),
    "n_pegs": st.sampled_from([0, 1, 2, 3, 4, 2.0]),
    "clearance_mm": _scalars(0.5, 1.0, 29.0, 31.0),
    "friction": _scalars(0.5, 1.0),
    "start_height_mm": _scalars(5.0, 40.0, 60.0),
    "workspace_rot_deg": _scalars(10.0, 45.0, 50.0),
    "action_pos_scale_mm": _scalars(2.0, 50.0, 60.0),
}


@st.composite
def configs(draw):
    robot = draw(st.sampled_from(["cartesian", "irb4600", "irb4600", "ur5"]))
    modes = ROBOT_ACTION_MODES.get(robot, ("delta_pose",))
    action_mode = draw(st.sampled_from(list(modes) * 3 + ["joint_pd", "delta_pose", "torque"]))
    field = draw(st.sampled_from(sorted(FIELDS)))
    value = draw(FIELDS[field])
    return {"robot": robot, "action_mode": action_mode, field: value}, field


def _fields_that_may_be_named(kwargs, field):
    """The drawn field, and robot / action_mode where those are invalid too."""
    robot, mode = kwargs["robot"], kwargs["action_mode"]
    names = {field}
    if robot not in ROBOT_ACTION_MODES:
        names.add("robot")
    elif mode not in ROBOT_ACTION_MODES[robot]:
        names.add("action_mode")
    return names


_built = {"count": 0}


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(configs(), st.integers(0, 19))
def test_every_config_is_built_or_refused_naming_its_field(draw, build_ticket):
    kwargs, field = draw
    try:
        config = PegInHoleConfig(**kwargs)
    except ValueError as error:
        # The first field in error order names itself; dependent bounds name the field that
        # leaves the range its partner allows (e.g. start_height_mm above workspace_up_mm).
        message = str(error)
        partners = {"timestep_s": ("clearance_mm", "arm_wrist_stiffness"),
                    "clearance_mm": ("timestep_s",),
                    "workspace_rot_deg": ("init_rot_noise_deg",)}
        names = _fields_that_may_be_named(kwargs, field) | set(partners.get(field, ()))
        assert any(f"{name}=" in message or f"{name}[" in message for name in names), message
        return
    # Valid: it must build and step (for a few draws; building costs ~0.2 s).
    if build_ticket == 0 and _built["count"] < 8:
        _built["count"] += 1
        env = make_composer_env(config, seed=0)
        env.reset()
        shape = env.action_spec().shape
        for _ in range(3):
            timestep = env.step(np.random.default_rng(0).uniform(-1, 1, shape))
        assert np.isfinite(timestep.observation["observation"]).all()
        env.close()
