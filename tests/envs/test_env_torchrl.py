"""The TorchRL env: specs, keys, determinism, reward and termination logic, bad input."""

import dataclasses

import numpy as np
import pytest
import torch
from torchrl.envs.utils import check_env_specs

from aac_rl.envs import DR_PARAM_NAMES, PegInHoleConfig, ScriptedInsertion, make_env


def _constant(*action):
    """A policy that always takes ``action``."""
    return lambda td: td.set("action", torch.tensor(action))


_push_down = _constant(0.0, 0.0, -1.0, 0.0, 0.0, 0.0)


@pytest.mark.parametrize("n_pegs", [1, 2, 3])
def test_check_env_specs(n_pegs):
    check_env_specs(make_env(PegInHoleConfig(n_pegs=n_pegs), seed=0))


def test_device_less_env():
    env = make_env(seed=0, device=None)
    check_env_specs(env)
    assert env.device is None and env.rollout(2)["next", "observation"].device.type == "cpu"


def test_keys_shapes_dtypes():
    env = make_env(seed=0)
    td = env.rollout(3)
    assert env.action_spec.shape == (6,)
    assert torch.equal(env.action_spec.space.low, -torch.ones(6))
    assert torch.equal(env.action_spec.space.high, torch.ones(6))
    expected = {"observation": ((12,), torch.float32), "reward": ((1,), torch.float32),
                "done": ((1,), torch.bool), "terminated": ((1,), torch.bool),
                "truncated": ((1,), torch.bool), "success": ((1,), torch.bool),
                "unstable": ((1,), torch.bool), "max_force": ((1,), torch.float32),
                "dr_params": ((len(DR_PARAM_NAMES),), torch.float32)}
    for key, (shape, dtype) in expected.items():
        value = td["next", key]
        assert value.shape == (3, *shape) and value.dtype == dtype, key
    assert td["observation"].dtype == torch.float32 and "dr_params" in td.keys()


def test_same_seed_same_trajectory_and_different_seed_differs():
    config = PegInHoleConfig(ft_noise_n=0.2)

    def trajectory(seed):
        env = make_env(config, seed=seed)
        policy = ScriptedInsertion(config)
        return torch.cat([env.rollout(200, policy=policy)["next", "observation"]
                          for _ in range(2)])

    a, b, c = trajectory(3), trajectory(3), trajectory(4)
    assert torch.equal(a, b)
    assert a.shape != c.shape or not torch.equal(a, c)


def test_set_seed_reseeds_an_existing_env():
    env = make_env(seed=0)
    env.set_seed(11)
    first = env.rollout(5)["next", "dr_params"]
    env.rollout(5)
    env.set_seed(11)
    assert torch.equal(env.rollout(5)["next", "dr_params"], first)


def test_observation_is_relative_to_the_nominal_hole():
    config = PegInHoleConfig(init_rot_noise_deg=0.0)
    td = make_env(config, seed=0).reset()
    obs, dr = td["observation"], td["dr_params"]
    # The true hole offset is drawn (and reported to a privileged critic)...
    assert dr[2:4].abs().max() > 0.05 and dr[2:4].abs().max() <= config.hole_noise_mm
    # ...but the observed position is measured against the nominal hole.
    assert obs[:2].abs().max() < 1e-3
    assert obs[2] == pytest.approx(config.start_height_mm, abs=1e-3)
    # Hanging pegs: the sensor reads their weight and nothing else.
    assert obs[8] == pytest.approx(-config.peg_mass_kg * 9.81, abs=0.15)


def test_success_terminates_with_eq5_reward():
    config = PegInHoleConfig()
    td = make_env(config, seed=0).rollout(200, policy=ScriptedInsertion(config))
    n = td.shape[0]
    assert n < 200
    assert td["next", "success"][-1] and td["next", "terminated"][-1]
    assert not td["next", "truncated"][-1] and not td["next", "success"][:-1].any()
    assert td["next", "reward"][-1].item() == pytest.approx(1.0 - n / 200, abs=1e-6)
    assert torch.allclose(td["next", "reward"][:-1], torch.full((n - 1, 1), -0.1))
    # Peak force is a peak: at least the norm of the step-averaged force.
    force_norm = td["next", "observation"][:, 6:9].norm(dim=-1, keepdim=True)
    assert (td["next", "max_force"] >= force_norm - 1e-4).all()


def test_time_limit_truncates():
    config = PegInHoleConfig(episode_steps=7)
    td = make_env(config, seed=0).rollout(50, policy=_constant(0.0, 0.0, 1.0, 0.0, 0.0, 0.0))
    assert td.shape[0] == 7
    assert td["next", "truncated"][-1] and not td["next", "terminated"][-1]
    assert not td["next", "done"][:-1].any()


def _push_beside_the_hole(td):
    """Policy: move 16 mm sideways, then push down onto the fixture's top face."""
    action = torch.zeros(6)
    if td["observation"][0] < 16.0:
        action[0] = 1.0
    else:
        action[2] = -1.0
    return td.set("action", action)


def test_unsafe_force_terminates_with_depth_scaled_penalty():
    config = PegInHoleConfig(force_limit_z_n=8.0, force_target_n=5.0, hole_noise_mm=0.0)
    td = make_env(config, seed=0).rollout(50, policy=_push_beside_the_hole)
    last = td[-1]["next"]
    assert td.shape[0] < 50 and last["terminated"] and not last["success"]
    assert last["observation"][8] >= 8.0  # the step-average Fz reached the bound
    assert not td["next", "terminated"][:-1].any()
    # Failed on the top face: D_t is only the contact's sub-millimetre penetration.
    depth = max(-float(last["observation"][2]), 0.0)
    assert depth < 1.0
    assert last["reward"].item() == pytest.approx(-1.0 + depth / 40.0, abs=1e-4)


def test_unsafe_reward_scales_with_the_depth_reached():
    # Inside the bore a low torque bound trips on the first wall contact: -1 + D_t / D_e.
    config = PegInHoleConfig(torque_limit_nm=0.01, hole_noise_mm=1.0)
    env = make_env(config, seed=1)
    for _ in range(10):
        td = env.rollout(200, policy=_push_down)
        last = td[-1]["next"]
        if last["terminated"] and not last["success"] and last["observation"][2] < -1.0:
            break
    else:
        pytest.fail("no episode failed inside the bore")
    depth = -float(last["observation"][2])
    assert last["reward"].item() == pytest.approx(-1.0 + min(depth, 40.0) / 40.0, abs=0.02)


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_non_finite_action_raises_a_clear_error(bad):
    env = make_env(seed=0)
    td = env.reset()
    td["action"] = torch.tensor([0.0, bad, 0.0, 0.0, 0.0, 0.0])
    with pytest.raises(ValueError, match="action must be 6 finite numbers"):
        env.step(td)


def test_physics_instability_ends_the_episode_with_a_flag():
    env = make_env(seed=0)
    td = env.reset()
    env.base_env.composer_env.physics.data.qvel[0] = np.nan
    td = env.step(td.set("action", torch.zeros(6)))["next"]
    assert td["unstable"] and td["terminated"] and td["done"]
    assert torch.isfinite(td["observation"]).all() and td["reward"].item() == 0.0
    # The next episode is clean.
    td = env.rollout(3)
    assert not td["next", "unstable"].any()


def test_actions_outside_the_box_are_clipped():
    config = PegInHoleConfig(hole_noise_mm=0.0, init_rot_noise_deg=0.0)
    z = [make_env(config, seed=0).rollout(10, policy=_constant(0.0, 0.0, s, 0.0, 0.0, 0.0))
         ["next", "observation"][-1, 2] for s in (1.0, 5.0)]
    assert z[0] == pytest.approx(float(z[1]), abs=1e-6)


def test_residual_force_mode():
    config = PegInHoleConfig(action_mode="residual_force", n_pegs=2)
    env = make_env(config, seed=0)
    # The zero residual is the PD force controller, which inserts.
    td = env.rollout(200, policy=ScriptedInsertion(config))
    assert td["next", "success"][-1]
    # A residual of -1 scales the controller's output to zero: the pegs stay where they are.
    td = env.rollout(20, policy=_constant(*[-1.0] * 6))
    assert td["next", "observation"][-1, 2] == pytest.approx(config.start_height_mm, abs=0.05)


def test_residual_additive_mode():
    config = PegInHoleConfig(action_mode="residual_additive", hole_noise_mm=0.0,
                             init_rot_noise_deg=0.0)
    env = make_env(config, seed=0)
    # The zero residual is the same PD force controller as in residual_force mode.
    td = env.rollout(200, policy=ScriptedInsertion(config))
    forced = make_env(dataclasses.replace(config, action_mode="residual_force"), seed=0)
    assert td["next", "success"][-1]
    assert torch.equal(td["next", "observation"],
                       forced.rollout(200, policy=ScriptedInsertion(config))["next", "observation"])
    # In free space the controller only descends; a residual of +0.5 in x adds 1 mm per step
    # sideways (the servo lags a step behind its target), which a rescaling of the
    # controller's zero x step never does. Here the peg is pushed ~3 mm off the hole.
    sideways = _constant(0.5, 0.0, 0.0, 0.0, 0.0, 0.0)
    x = env.rollout(5, policy=sideways)["next", "observation"][:, 0]
    assert (x.diff() > 0.4).all() and x[-1] > 2.5
    assert (forced.rollout(5, policy=sideways)["next", "observation"][:, 0] == 0).all()


def test_from_pixels_and_render():
    env = make_env(dataclasses.replace(PegInHoleConfig(), episode_steps=3), seed=0,
                   from_pixels=True)
    td = env.rollout(2)
    assert td["next", "pixels"].shape == (2, 240, 320, 3)
    assert td["next", "pixels"].dtype == torch.uint8
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.std() > 5  # an actual image, not blank
