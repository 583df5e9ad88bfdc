"""Observation scaling and the actor's output-layer initialisation, for every agent.

Both options are shared by the actor-critic agents and adInfoHRL, so each test runs on both.
"""

from __future__ import annotations

import pytest
import torch
from torchrl.envs import GymEnv, ObservationNorm, TransformedEnv

from aac_rl.agents import ActorCriticConfig, make_actor_critic_agent
from aac_rl.hrl import AdInfoHRLConfig, make_adinfohrl_agent

SCALE = (2.0, 4.0, 8.0)  # Pendulum-v1 observes (cos, sin, angular velocity)


def td3_agent(env, **options):
    return make_actor_critic_agent(
        ActorCriticConfig(algo="td3", hidden_sizes=(32, 32), **options), env
    )


def hrl_agent(env, **options):
    config = AdInfoHRLConfig(
        num_options=2, hidden_sizes=(32, 32), option_hidden_sizes=(32, 32), **options
    )
    return make_adinfohrl_agent(config, env)


AGENTS = pytest.mark.parametrize("make_agent", [td3_agent, hrl_agent], ids=["td3", "adinfohrl"])


@pytest.fixture
def env():
    return GymEnv("Pendulum-v1")


def agent_env(agent, seed: int = 0) -> TransformedEnv:
    env = TransformedEnv(GymEnv("Pendulum-v1"))
    for transform in agent.env_transforms():
        env.append_transform(transform)
    env.set_seed(seed)
    return env


@AGENTS
def test_the_agents_envs_divide_the_observation_by_the_scale(env, make_agent):
    agent = make_agent(env, observation_scale=SCALE)
    assert sum(isinstance(t, ObservationNorm) for t in agent.env_transforms()) == 1
    raw = GymEnv("Pendulum-v1")
    raw.set_seed(0)
    scaled = agent_env(agent)
    expected = raw.reset()["observation"] / torch.tensor(SCALE)
    torch.testing.assert_close(scaled.reset()["observation"], expected)


@AGENTS
def test_no_scale_adds_no_transform(env, make_agent):
    transforms = make_agent(env).env_transforms()
    assert not any(isinstance(t, ObservationNorm) for t in transforms)


@AGENTS
def test_a_scale_that_does_not_fit_the_env_fails_before_building(env, make_agent):
    with pytest.raises(ValueError, match=r"observation_scale has 2 entries.*has 3"):
        make_agent(env, observation_scale=(1.0, 2.0))


@AGENTS
def test_a_small_last_layer_init_makes_the_untrained_policy_act_near_zero(env, make_agent):
    def largest_action(agent) -> float:
        torch.manual_seed(0)
        rollout = agent_env(agent).rollout(50, agent.policy, break_when_any_done=False)
        return rollout["action"].abs().max().item()

    torch.manual_seed(0)
    default = largest_action(make_agent(env))
    torch.manual_seed(0)
    small = largest_action(make_agent(env, actor_last_layer_init=3e-3))
    # Pendulum's torque bound is 2: PyTorch's default init acts at a good fraction of it
    assert default > 0.1
    assert small < 0.02


@AGENTS
def test_a_zero_last_layer_acts_exactly_zero_and_still_learns(env, make_agent):
    agent = make_agent(env, actor_last_layer_init=0.0)
    scaled_env = agent_env(agent)
    rollout = scaled_env.rollout(20, agent.policy, break_when_any_done=False)
    assert torch.equal(rollout["action"], torch.zeros_like(rollout["action"]))
    with torch.no_grad():
        sample = scaled_env.rollout(64, agent.exploration_policy, break_when_any_done=False)
    for _ in range(4):  # two actor steps at policy_delay 2
        agent.update(sample)
    rollout = scaled_env.rollout(20, agent.policy, break_when_any_done=False)
    assert rollout["action"].abs().max() > 0


@pytest.mark.parametrize("config_type", [ActorCriticConfig, AdInfoHRLConfig])
@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("observation_scale", (1.0, 0.0)),
        ("observation_scale", (1.0, float("inf"))),
        ("observation_scale", ("1",)),
        ("actor_last_layer_init", -1e-3),
        ("actor_last_layer_init", 2.0),
    ],
)
def test_bad_values_name_the_field(config_type, field, value):
    kwargs = {"algo": "td3"} if config_type is ActorCriticConfig else {}
    with pytest.raises(ValueError) as error:
        config_type(**kwargs, **{field: value})
    assert str(error.value).startswith(field)
