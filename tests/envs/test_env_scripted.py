"""The scripted baseline inserts on all nine paper settings (a few episodes each; the 95%
measurement over 40 episodes per setting is ``benchmarks/scripted_success.py``)."""

import pytest
import torch
from tensordict import TensorDict

from aac_rl.envs import PAPER_SETTINGS, PegInHoleConfig, ScriptedInsertion, make_env


@pytest.mark.parametrize("setting", sorted(PAPER_SETTINGS))
@pytest.mark.parametrize("n_pegs", [1, 2, 3])
def test_scripted_insertion_succeeds(n_pegs, setting):
    _assert_scripted_inserts(PegInHoleConfig.from_setting(setting, n_pegs=n_pegs), episodes=3)


def test_scripted_policy_is_batched_and_bounded():
    policy = ScriptedInsertion(PegInHoleConfig())
    obs = torch.randn(4, 7, 12) * 50
    action = policy(TensorDict({"observation": obs}, [4, 7]))["action"]
    assert action.shape == (4, 7, 6) and action.abs().max() <= 1.0
    # Free space, no load: straight down (z) with no lateral motion.
    free = torch.zeros(12)
    a = policy(TensorDict({"observation": free}, []))["action"]
    assert a[2] < -0.5 and a[[0, 1, 3, 4, 5]].abs().max() < 1e-6


@pytest.mark.parametrize(("n_pegs", "setting", "action_mode"), [
    (1, "f05_c05", "impedance"), (3, "f10_c1", "impedance"), (2, "f05_c1", "residual_force")])
def test_scripted_insertion_on_the_arm(n_pegs, setting, action_mode):
    """Force-guided insertion through the arm's impedance controller (the zero residual in the
    residual modes); the 40-episode measurement is benchmarks/scripted_success.py."""
    _assert_scripted_inserts(PegInHoleConfig.from_setting(
        setting, n_pegs=n_pegs, robot="irb4600", action_mode=action_mode), episodes=2)


@pytest.mark.slow
@pytest.mark.parametrize("setting", sorted(PAPER_SETTINGS))
@pytest.mark.parametrize("n_pegs", [1, 2, 3])
def test_scripted_insertion_on_the_arm_nine_settings(n_pegs, setting):
    config = PegInHoleConfig.from_setting(setting, n_pegs=n_pegs, robot="irb4600",
                                          action_mode="impedance")
    env = make_env(config, seed=0)
    policy = ScriptedInsertion(config)
    successes = [bool(env.rollout(config.episode_steps, policy=policy)["next", "success"][-1])
                 for _ in range(20)]
    assert sum(successes) >= 19, successes


def _assert_scripted_inserts(config: PegInHoleConfig, episodes: int) -> None:
    """The scripted policy inserts in every one of ``episodes`` episodes, below the force bound."""
    env = make_env(config, seed=config.n_pegs)
    policy = ScriptedInsertion(config)
    for _ in range(episodes):
        td = env.rollout(config.episode_steps, policy=policy)
        assert td["next", "success"][-1], (config, td["next", "observation"][-1])
        assert td["next", "max_force"].max() < config.force_limit_xy_n
