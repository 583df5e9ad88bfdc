"""The Gymnasium adapter over the same composer task."""

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import aac_rl.envs  # noqa: F401  (registers the env)
from aac_rl.envs import GYM_ID, PegInHoleConfig, ScriptedInsertion, make_env
from aac_rl.envs.gym_env import PegInHoleGymEnv


def test_registered_with_config_kwargs():
    env = gymnasium.make(GYM_ID, n_pegs=2, friction=1.0)
    assert env.unwrapped.config == PegInHoleConfig(n_pegs=2, friction=1.0)
    assert env.observation_space.shape == (12,) and env.observation_space.dtype == np.float32
    assert env.action_space.shape == (6,)
    assert (env.action_space.low == -1).all() and (env.action_space.high == 1).all()
    with pytest.raises(ValueError, match="unknown PegInHoleConfig key"):
        gymnasium.make(GYM_ID, pegs=2)


@pytest.mark.filterwarnings("ignore:.*Box observation space m:UserWarning")  # F/T is unbounded
def test_passes_gymnasium_checker():
    check_env(PegInHoleGymEnv(), skip_render_check=True)


def test_same_physics_as_the_torchrl_env():
    """Same seed, same actions: the Gymnasium and TorchRL envs produce the same episode."""
    config = PegInHoleConfig(n_pegs=2)
    rollout = make_env(config, seed=4).rollout(200, policy=ScriptedInsertion(config))
    env = gymnasium.make(GYM_ID, n_pegs=2)
    obs, info = env.reset(seed=4)
    np.testing.assert_array_equal(obs, rollout["observation"][0].numpy())
    for t, action in enumerate(rollout["action"].numpy()):
        obs, reward, terminated, truncated, info = env.step(action)
        np.testing.assert_array_equal(obs, rollout["next", "observation"][t].numpy())
        assert reward == pytest.approx(rollout["next", "reward"][t].item())
    assert terminated and not truncated and info["success"]
    assert set(info) == {"success", "unstable", "max_force", "dr_params"}


def test_render_rgb_array():
    env = gymnasium.make(GYM_ID, render_mode="rgb_array")
    env.reset(seed=0)
    frame = env.render()
    assert frame.shape == (240, 320, 3) and frame.dtype == np.uint8
    env.close()
