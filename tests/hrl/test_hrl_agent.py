"""The adInfoHRL agent end to end: a tiny collector run, its schedules, exact resume."""

import copy

import pytest
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer
from torchrl.envs import GymEnv, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from aac_rl.agents.base import Agent
from aac_rl.hrl import (
    OPTION_ACTION_KEY,
    OPTION_KEY,
    OPTION_LOGITS_KEY,
    AdInfoHRLConfig,
    make_adinfohrl_agent,
)

FRAMES_PER_BATCH = 10


def _config(num_options: int) -> AdInfoHRLConfig:
    return AdInfoHRLConfig(
        num_options=num_options,
        hidden_sizes=(32, 32),
        option_hidden_sizes=(32, 32),
        batch_size=16,
        init_random_frames=20,
        option_update_every=40,
        option_update_iters=5,
        option_batch_size=8,
    )


def _train(agent, total_frames: int, seed: int = 0) -> tuple[ReplayBuffer, list]:
    """The trainer's loop in miniature: collect, observe, store, update once per frame."""
    torch.manual_seed(seed)
    env = TransformedEnv(GymEnv("Pendulum-v1"))
    for transform in agent.env_transforms():
        env.append_transform(transform)
    env.set_seed(seed)
    collector = Collector(
        env,
        agent.exploration_policy,
        frames_per_batch=FRAMES_PER_BATCH,
        total_frames=total_frames,
        init_random_frames=agent.config.init_random_frames,
        auto_register_policy_transforms=False,
    )
    replay = ReplayBuffer(storage=LazyTensorStorage(1000), batch_size=agent.config.batch_size)
    option_metrics = []
    for batch in collector:
        if (metrics := agent.observe(batch)) is not None:
            option_metrics.append(metrics)
        replay.extend(batch)
        for _ in range(batch.numel()):
            agent.update(replay.sample())
    collector.shutdown()
    return replay, option_metrics


def _snapshot(agent) -> dict[str, torch.Tensor]:
    return {k: v.detach().clone() for k, v in agent.loss.state_dict().items()}


@pytest.mark.parametrize("num_options", [2, 4])
def test_tiny_training_run_updates_every_part_and_resumes_exactly(num_options):
    torch.manual_seed(0)
    agent = make_adinfohrl_agent(_config(num_options), GymEnv("Pendulum-v1"))
    assert isinstance(agent, Agent)
    before = _snapshot(agent)
    replay, option_metrics = _train(agent, total_frames=100)

    assert (agent.frames, agent.updates, agent.option_updates) == (100, 100, 2)
    assert len(agent.option_buffer) == 20  # cleared at 80 frames, refilled since
    after = _snapshot(agent)
    for prefix in (
        "actor_network_params",
        "target_actor_network_params",
        "qvalue_network_params",
        "target_qvalue_network_params",
        "option_network",
    ):
        changed = [
            not torch.equal(before[k], after[k])
            for k in before
            if k.startswith(prefix) and "action_low" not in k and "action_high" not in k
        ]
        assert changed and all(changed), prefix
    assert len(option_metrics) == agent.option_updates  # observe reports each option training
    assert all(torch.isfinite(m["loss_option"]) for m in option_metrics)
    sample = replay.sample()
    assert {OPTION_KEY, OPTION_LOGITS_KEY} <= set(sample.keys())

    # Exact resume: a fresh agent loaded from the state dict continues identically.
    state = copy.deepcopy(agent.state_dict())
    resumed = make_adinfohrl_agent(_config(num_options), GymEnv("Pendulum-v1"))
    resumed.load_state_dict(state)
    assert (resumed.frames, resumed.updates, resumed.option_updates) == (100, 100, 2)
    assert all(torch.equal(after[k], v) for k, v in _snapshot(resumed).items())
    assert len(resumed.option_buffer) == 20
    metrics = []
    for candidate in (agent, resumed):
        torch.manual_seed(123)
        candidate.update(sample)
        metrics.append(candidate.update(sample))
        candidate.observe(replay[: 2 * FRAMES_PER_BATCH])  # completes the option buffer
    assert metrics[0]["loss_actor"] == metrics[1]["loss_actor"]
    final, final_resumed = _snapshot(agent), _snapshot(resumed)
    assert all(torch.equal(final[k], final_resumed[k]) for k in final)


def test_update_steps_the_option_policies_every_policy_delay():
    agent = make_adinfohrl_agent(_config(2), GymEnv("Pendulum-v1"))
    sample = TensorDict(
        {
            "observation": torch.randn(16, 3),
            "action": torch.rand(16, 1) * 4 - 2,
            "next": {
                "observation": torch.randn(16, 3),
                "reward": torch.randn(16, 1),
                "done": torch.zeros(16, 1, dtype=torch.bool),
                "terminated": torch.zeros(16, 1, dtype=torch.bool),
            },
        },
        batch_size=[16],
    )
    has_actor_step = ["loss_actor" in agent.update(sample).keys() for _ in range(6)]
    assert has_actor_step == [False, True] * 3
    # A critic warm-up (update_actor=False): the option policies stay as they are.
    policies = {k: v.clone() for k, v in agent.loss.state_dict().items()
                if k.startswith("actor_network_params.")}
    assert not any("loss_actor" in agent.update(sample, update_actor=False).keys()
                   for _ in range(4))
    assert all(torch.equal(agent.loss.state_dict()[k], v) for k, v in policies.items())


def test_behaviour_density_is_gating_times_exploration_and_one_when_random():
    agent = make_adinfohrl_agent(_config(2), GymEnv("Pendulum-v1"))
    batch = TensorDict(
        {
            OPTION_KEY: torch.tensor([0, 1]),
            OPTION_LOGITS_KEY: torch.tensor([[0.0, 0.0], [1.0, 3.0]]),
            OPTION_ACTION_KEY: torch.tensor([[0.5], [-1.0]]),
            "action": torch.tensor([[0.5], [-0.8]]),
        },
        batch_size=[2],
    )
    sigma = agent.config.exploration_noise
    gaussian = torch.distributions.Normal(0.0, sigma)
    expected = torch.stack(
        [
            torch.log(torch.tensor(0.5)) + gaussian.log_prob(torch.tensor(0.0)),
            torch.log(torch.sigmoid(torch.tensor(2.0))) + gaussian.log_prob(torch.tensor(0.2)),
        ]
    )
    torch.testing.assert_close(agent.behaviour_log_prob(batch, random=False), expected)
    torch.testing.assert_close(agent.behaviour_log_prob(batch, random=True), torch.zeros(2))


def test_loading_a_checkpoint_with_another_option_count_fails_clearly():
    agent = make_adinfohrl_agent(_config(2), GymEnv("Pendulum-v1"))
    other = make_adinfohrl_agent(_config(4), GymEnv("Pendulum-v1"))
    with pytest.raises(ValueError, match="num_options"):
        other.load_state_dict(agent.state_dict())


@pytest.mark.slow
def test_learns_pendulum_swing_up():
    """~80 s of CPU: 8000 Pendulum-v1 frames lift the deterministic return from ~-1500 to > -400."""
    torch.manual_seed(0)
    config = AdInfoHRLConfig(
        num_options=2,
        hidden_sizes=(64, 64),
        option_hidden_sizes=(64, 64),
        init_random_frames=1000,
        option_update_every=1000,
        option_update_iters=200,
    )
    agent = make_adinfohrl_agent(config, GymEnv("Pendulum-v1"))
    _train(agent, total_frames=8000)
    env = TransformedEnv(GymEnv("Pendulum-v1"), agent.env_transforms()[0])
    env.set_seed(1)
    with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
        returns = [env.rollout(200, agent.policy)["next", "reward"].sum().item() for _ in range(5)]
    assert sum(returns) / len(returns) > -400, returns


def _trained_networks(agent):
    """``agent``'s networks once trained: its online parameters moved away from its targets
    and from a fresh agent's."""
    with torch.no_grad():
        for param in agent.loss.parameters():
            param.add_(torch.randn_like(param))
    return agent.networks_of(agent.state_dict())


def test_a_transfer_loads_the_networks_and_the_targets_the_gating_acts_through(tiny_agent):
    networks, fresh = _trained_networks(tiny_agent(2)), tiny_agent(2)
    assert {k.split(".")[0] for k in networks["loss"]} == {
        "actor_network_params", "qvalue_network_params", "option_network",
        "target_actor_network_params", "target_qvalue_network_params"}
    fresh.load_networks(networks)
    loaded = fresh.state_dict()
    for key, value in networks["loss"].items():  # the targets as trained, not as copies
        torch.testing.assert_close(loaded["loss"][key], value, rtol=0, atol=0)
    target = next(k for k in networks["loss"] if k.startswith("target_actor_network_params."))
    assert not torch.equal(networks["loss"][target],
                           networks["loss"][target.removeprefix("target_")])
    assert loaded["updates"] == 0 and not loaded["option_optimizer"]["state"]
    with pytest.raises(ValueError, match="trained shape"):
        tiny_agent(4).load_networks(networks)


def test_networks_saved_without_the_targets_start_them_as_copies(tiny_agent):
    """Runs saved before the targets were kept: their targets start as copies, as built."""
    networks, fresh = _trained_networks(tiny_agent(2)), tiny_agent(2)
    online = {"loss": {k: v for k, v in networks["loss"].items() if not k.startswith("target_")}}
    fresh.load_networks(online)
    loaded = fresh.state_dict()["loss"]
    for key, value in online["loss"].items():
        torch.testing.assert_close(loaded[key], value, rtol=0, atol=0)
        if f"target_{key}" in loaded:
            torch.testing.assert_close(loaded[f"target_{key}"], value, rtol=0, atol=0)


def test_the_critic_estimate_is_the_online_twin_critics_mean(tiny_agent):
    agent = tiny_agent(2)
    _trained_networks(agent)  # online critics moved away from their targets
    generator = torch.Generator().manual_seed(0)
    observation = torch.randn(5, 3, generator=generator)
    action = torch.rand(5, 1, generator=generator) * 4 - 2
    transitions = TensorDict(observation=observation, action=action, batch_size=[5])
    estimate = agent.critic_estimate(transitions)
    critic, twins = agent.loss.qvalue_network, agent.loss.qvalue_network_params.unbind(0)
    assert len(twins) == 2
    values = []
    for params in twins:
        with params.to_module(critic):
            values.append(critic(transitions.copy())[critic.out_keys[0]].squeeze(-1))
    torch.testing.assert_close(estimate, torch.stack(values).mean(0))
