"""The IRB 4600 arm: kinematics against the published table, eq. 8 and eq. 9 in the physics,
the wrist F/T sensor."""

import math

import numpy as np
import pytest
import torch

from aac_rl.envs import PegInHoleConfig, make_composer_env, make_env

# The kinematics table of the ABB IRB 4600-40/2.55 (ROS-Industrial abb_irb4600_support), typed
# in again here so that the test does not share a line with the model it checks.
TABLE = [  # offset from the parent joint (m), axis
    ((0.0, 0.0, 0.495), "z"),
    ((0.175, 0.0, 0.0), "y"),
    ((0.0, 0.0, 1.095), "y"),
    ((0.0, 0.0, 0.175), "x"),
    ((1.270, 0.0, 0.0), "y"),
    ((0.135, 0.0, 0.0), "x"),
]


def _rot(axis, angle):
    c, s = math.cos(angle), math.sin(angle)
    return {"x": np.array([[1, 0, 0], [0, c, -s], [0, s, c]]),
            "y": np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]]),
            "z": np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])}[axis]


def _homogeneous(rotation, translation=(0.0, 0.0, 0.0)):
    t = np.eye(4)
    t[:3, :3] = rotation
    t[:3, 3] = translation
    return t


def flange_fk(q):
    """tool0 in the base frame: prod_i Trans(offset_i) Rot(axis_i, q_i), then rpy (0, pi/2, 0)."""
    t = np.eye(4)
    for (offset, axis), angle in zip(TABLE, q):
        t = t @ _homogeneous(np.eye(3), offset) @ _homogeneous(_rot(axis, angle))
    return t @ _homogeneous(_rot("y", math.pi / 2))


def _arm(action_mode="joint_pd", **overrides):
    config = PegInHoleConfig(robot="irb4600", action_mode=action_mode, **overrides)
    env = make_composer_env(config, seed=0)
    env.reset()
    return config, env


def test_fk_reference_at_zero_is_the_published_flange_position():
    np.testing.assert_allclose(flange_fk(np.zeros(6))[:3, 3], (1.58, 0.0, 1.765), atol=1e-12)


@pytest.mark.parametrize("q", [
    (0.0, 0.0, 0.0, 0.0, 0.0, 0.0),
    (0.3, -0.4, 0.5, 1.0, -0.7, 2.0),
    (-1.2, 1.1, -1.5, -2.5, 1.3, -4.0),
    (2.5, 0.2, 0.9, 0.4, 1.9, 0.1),
])
def test_flange_pose_matches_the_kinematics_table(q):
    _, env = _arm()
    physics = env.physics
    base = physics.named.data.xpos["robot/base"].copy()
    physics.data.qpos[:6] = q
    physics.forward()
    expected = flange_fk(q)
    np.testing.assert_allclose(physics.named.data.xpos["robot/tool0"] - base, expected[:3, 3],
                               atol=1e-9)
    np.testing.assert_allclose(physics.named.data.xmat["robot/tool0"].reshape(3, 3),
                               expected[:3, :3], atol=1e-9)


def test_start_pose_holds_the_pegs_down_over_the_hole():
    config, env = _arm(init_rot_noise_deg=0.0, hole_noise_mm=0.0)
    obs = env.reset().observation["observation"]
    np.testing.assert_allclose(obs[:3], (0.0, 0.0, config.start_height_mm), atol=1e-6)
    np.testing.assert_allclose(obs[3:6], 0.0, atol=1e-6)
    tool_z = env.physics.named.data.xmat["robot/tool0"].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(tool_z, (0.0, 0.0, -1.0), atol=1e-9)  # flange faces down


def test_joint_pd_torque_is_eq_8_at_a_sampled_state():
    """Kp (q_d - q) + Kd (qdot_d - qdot), per joint, from the position + velocity actuators."""
    config, env = _arm(arm_kp=(9000.0, 7000.0, 5000.0, 300.0, 200.0, 100.0),
                       arm_kd=(900.0, 700.0, 500.0, 30.0, 20.0, 10.0))
    physics = env.physics
    rng = np.random.default_rng(0)
    d = physics.data
    q = d.qpos[:6] + rng.uniform(-0.05, 0.05, 6)
    qdot = rng.uniform(-0.2, 0.2, 6)
    q_d = q + rng.uniform(-0.01, 0.01, 6)
    qdot_d = rng.uniform(-0.2, 0.2, 6)
    d.qpos[:6], d.qvel[:6], d.act[:6], d.ctrl[6:12] = q, qdot, q_d, qdot_d
    physics.forward()
    torque = d.actuator_force[:6] + d.actuator_force[6:12]
    expected = np.array(config.arm_kp) * (q_d - q) + np.array(config.arm_kd) * (qdot_d - qdot)
    np.testing.assert_allclose(torque, expected, rtol=1e-9, atol=1e-9)
    # Gravity compensation goes through the actuators (actuatorgravcomp) on top of eq. 8.
    np.testing.assert_allclose(d.qfrc_actuator[:6], expected + d.qfrc_gravcomp[:6], rtol=1e-9)


def test_joint_pd_action_moves_the_target_within_the_joint_limits():
    config = PegInHoleConfig(robot="irb4600", action_mode="joint_pd", start_height_mm=40.0,
                             arm_joint_step_deg=(5.0,) * 6, episode_steps=400)
    env = make_env(config, seed=0)
    td = env.reset()
    assert env.action_spec.shape == (12,)
    assert td["joint_pos"].shape == (6,) and td["joint_vel"].shape == (6,)
    action = torch.zeros(12)
    action[5] = 1.0  # joint 6 towards its limit, 5 deg per step
    for _ in range(150):
        td = env.step(td.set("action", action))["next"]
    q_d = env.base_env.task.robot.joint_target
    assert q_d[5] <= 6.981 and q_d[5] > 6.9
    assert td["joint_pos"][5] <= 6.981 + 1e-3
    np.testing.assert_allclose(td["joint_pos"][:5], env.reset()["joint_pos"][:5], atol=0.05)


def _settle(env, steps):
    action = np.zeros(env.action_spec().shape)
    for _ in range(steps):
        ts = env.step(action)
    return ts


def test_impedance_static_force_displaces_the_flange_by_k_inverse_f():
    """The impedance-controlled frame (the wrist's rest pose on the flange) gives way by
    K_d^-1 F; the pegs' frame further by the compliant wrist's springs."""
    config, env = _arm("impedance", start_height_mm=40.0, init_rot_noise_deg=0.0,
                       arm_stiffness=(5000.0, 8000.0, 4000.0, 60.0, 60.0, 60.0))
    physics = env.physics
    _settle(env, 10)
    wrist = physics.named.data.site_xpos["robot/wrist"].copy()
    ft = physics.named.data.site_xpos["robot/ft"].copy()
    force = np.array([20.0, -10.0, 30.0])
    body = physics.model.name2id("robot/ft", "body")
    lever = ft - physics.data.xipos[body]  # apply the force at the site, not the CoM
    physics.data.xfrc_applied[body] = np.concatenate([force, np.cross(lever, force)])
    _settle(env, 150)
    flange_moved = physics.named.data.site_xpos["robot/wrist"] - wrist
    np.testing.assert_allclose(flange_moved, force / np.array(config.arm_stiffness[:3]),
                               rtol=0.03)
    wrist_moved = physics.named.data.site_xpos["robot/ft"] - ft - flange_moved
    np.testing.assert_allclose(wrist_moved, force / np.array(config.arm_wrist_stiffness[:3]),
                               rtol=0.03)


@pytest.mark.parametrize("action_mode", ["joint_pd", "impedance"])
def test_ft_sensor_reads_the_held_pegs_weight_and_an_applied_force(action_mode):
    config, env = _arm(action_mode, n_pegs=2, start_height_mm=40.0, init_rot_noise_deg=0.0)
    physics = env.physics
    obs = _settle(env, 20).observation["observation"]
    weight = 2 * config.peg_mass_kg * 9.81
    np.testing.assert_allclose(obs[6:9], (0.0, 0.0, -weight), atol=0.02)
    body = physics.model.name2id("robot/ft", "body")
    force = np.array([3.0, -2.0, 5.0])
    physics.data.xfrc_applied[body, :3] = force
    obs = _settle(env, 60).observation["observation"]
    np.testing.assert_allclose(obs[6:9], force + (0.0, 0.0, -weight), atol=0.1)


def test_arm_physics_instability_ends_the_episode_flagged_unstable():
    config = PegInHoleConfig(robot="irb4600", action_mode="impedance", start_height_mm=40.0)
    env = make_env(config, seed=0)
    td = env.reset()
    physics = env.base_env.composer_env.physics
    physics.data.qvel[:6] = 1e12  # a diverged state: MuJoCo warns and resets it
    td = env.step(td.set("action", torch.zeros(6)))["next"]
    assert td["unstable"].item() and td["terminated"].item() and td["reward"].item() == 0.0
    assert torch.isfinite(td["observation"]).all()


def test_nan_action_is_refused_on_the_arm():
    config = PegInHoleConfig(robot="irb4600", action_mode="joint_pd")
    env = make_env(config, seed=0)
    td = env.reset()
    with pytest.raises(ValueError, match="finite"):
        env.step(td.set("action", torch.full((12,), float("nan"))))


def test_stiffness_action_scales_k_within_bounds():
    config, env = _arm("impedance", arm_stiffness_action=True, arm_stiffness_scale_max=4.0)
    assert env.action_spec().shape == (12,)
    action = np.zeros(12)
    action[6:] = (1.0, -1.0, 0.5, 0.0, 2.0, -3.0)  # clipped to [-1, 1]
    env.step(action)
    impedance = env.task.robot.impedance
    np.testing.assert_allclose(impedance.stiffness / impedance.stiffness0,
                               (4.0, 0.25, 2.0, 1.0, 4.0, 0.25))


@pytest.mark.parametrize("n_pegs", [1, 3])
def test_arm_starts_where_the_cartesian_robot_starts(n_pegs):
    """Same seed, same start pose: position and x-y-z angles of the observation agree, so the
    12-D observation means the same for both robots."""
    config = PegInHoleConfig(n_pegs=n_pegs, init_rot_noise_deg=3.0)
    cartesian = make_env(config, seed=5).reset()["observation"]
    arm = make_env(PegInHoleConfig(n_pegs=n_pegs, init_rot_noise_deg=3.0, robot="irb4600",
                                   action_mode="impedance"), seed=5).reset()["observation"]
    assert cartesian[3:6].abs().max() > 0.5  # a rotation was drawn
    torch.testing.assert_close(arm[:6], cartesian[:6], atol=1e-4, rtol=0)
