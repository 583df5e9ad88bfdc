"""Agents of N runs: stacked networks inside TorchRL's losses, runs independent, members
exportable as single runs."""

from __future__ import annotations

import pytest
import torch
from tensordict import TensorDict
from torchrl.envs import GymEnv
from torchrl.modules import ValueOperator

from aac_rl.agents import ActorCriticConfig, make_actor_critic_agent, make_networks
from aac_rl.agents.batched import BatchedLinear, member_state, stack_member_states, stack_mlps
from aac_rl.agents.builders import make_loss_module, make_target_updater

ALGOS = ("ddpg", "td3", "aac")
OBS, ACT, BATCH = 3, 1, 16


def tiny_config(algo: str, **overrides) -> ActorCriticConfig:
    return ActorCriticConfig(algo=algo, hidden_sizes=(32, 32), **overrides)


@pytest.fixture(scope="module")
def env():
    return GymEnv("Pendulum-v1")


def population_sample(runs: int, seed: int = 0) -> TensorDict:
    """A random ``[runs, BATCH]`` replay sample of Pendulum-sized transitions."""
    generator = torch.Generator().manual_seed(seed)
    def rand(*shape):
        return torch.randn(runs, BATCH, *shape, generator=generator)
    flags = torch.zeros(runs, BATCH, 1, dtype=torch.bool)
    return TensorDict(
        {
            "observation": rand(OBS),
            "action": rand(ACT).clamp(-2, 2),
            "next": {"observation": rand(OBS), "reward": rand(1), "done": flags,
                     "terminated": flags.clone()},
        },
        batch_size=[runs, BATCH],
    )


def test_a_batched_mlp_computes_each_members_mlp():
    torch.manual_seed(0)
    mlps = [torch.nn.Sequential(torch.nn.Linear(5, 7), torch.nn.ReLU(), torch.nn.Linear(7, 2))
            for _ in range(3)]
    batched = stack_mlps(mlps)
    assert isinstance(batched[0], BatchedLinear) and batched[0].weight.shape == (3, 5, 7)
    for shape in [(3, 5), (3, 4, 5), (3, 2, 4, 5)]:  # [N, obs], [N, B, obs], [N, E, B, obs]
        x = torch.randn(shape)
        out = batched(x)
        assert out.shape == (*shape[:-1], 2)
        for n, mlp in enumerate(mlps):
            torch.testing.assert_close(out[n], mlp(x[n]))
    with pytest.raises(ValueError, match="no leading run dimension of size 3"):
        batched(torch.randn(4, 5))


@pytest.mark.parametrize("algo", ALGOS)
def test_a_population_of_one_updates_as_torchrls_unbatched_networks(env, algo):
    """The same seed, sample and random draws give the same losses and weights as TorchRL's
    loss over plain ``nn.Linear`` networks (up to the rounding of batched products)."""
    config = tiny_config(algo, policy_delay=1)
    agent = make_actor_critic_agent(config, env, seeds=[7])
    torch.manual_seed(7)
    actor, critics = make_networks(config, env)
    plain = make_loss_module(config, actor, critics, env.action_spec_unbatched)
    updater = make_target_updater(config, plain)
    if algo == "ddpg":
        critic_loss, actor_loss = plain.loss_value, plain.loss_actor
        critic_params = plain.value_network_params
    else:
        critic_loss, actor_loss = plain.value_loss, plain.actor_loss
        critic_params = plain.qvalue_network_params
    critic_opt = torch.optim.Adam(critic_params.values(True, True), lr=config.critic_lr)
    actor_opt = torch.optim.Adam(plain.actor_network_params.values(True, True), lr=config.actor_lr)
    sample = population_sample(1)
    for step in range(3):
        torch.manual_seed(step)
        metrics = agent.update(sample)
        torch.manual_seed(step)
        loss, _ = critic_loss(sample[0])
        critic_opt.zero_grad()
        loss.backward()
        critic_opt.step()
        loss_a, _ = actor_loss(sample[0])
        actor_opt.zero_grad()
        loss_a.backward()
        actor_opt.step()
        updater.step()
        torch.testing.assert_close(metrics["loss_critic"][0], loss.detach())
        torch.testing.assert_close(metrics["loss_actor"][0], loss_a.detach())
    batched = agent.loss.actor_network_params.flatten_keys()
    for name, weight in plain.actor_network_params.flatten_keys().items():
        if name.endswith("weight"):
            torch.testing.assert_close(batched[name][0], weight.T)


@pytest.mark.parametrize("algo", ALGOS)
def test_perturbing_one_members_data_changes_no_other_member(env, algo):
    config = tiny_config(algo, policy_delay=1)
    agents = [make_actor_critic_agent(config, env, seeds=[0, 1, 2]) for _ in range(2)]
    sample = population_sample(3)
    perturbed = sample.clone()
    perturbed["next", "reward"][1] += 10.0
    perturbed["observation"][1] *= -1.0
    for step in range(3):
        for agent, data in zip(agents, (sample, perturbed)):
            torch.manual_seed(step)
            agent.update(data)
    states = [agent.loss.state_dict() for agent in agents]
    for (name, a), b in zip(states[0].items(), states[1].values()):
        if not name.endswith(("weight", "bias")):
            continue
        run = a.ndim - 3
        for member in (0, 2):
            assert torch.equal(a.select(run, member), b.select(run, member)), (name, member)
        if name.startswith(("actor_network_params", "qvalue", "value_network_params")):
            assert not torch.equal(a.select(run, 1), b.select(run, 1)), name


@pytest.mark.parametrize("algo", ALGOS)
def test_a_population_sums_its_runs_losses(env, algo):
    """Each run's gradient is its own loss's: a run trained in a population of two takes the
    same step as when trained alone on its own data (sum over runs, not mean)."""
    config = tiny_config(algo, policy_delay=1)
    pair = make_actor_critic_agent(config, env, seeds=[4, 5])
    alone = make_actor_critic_agent(config, env, seeds=[4])
    sample = population_sample(2)
    pair.update(sample)
    torch.manual_seed(0)
    alone.update(sample[:1])
    # the draws of the smoothing noise differ between N=2 and N=1: compare DDPG exactly only
    pair_state, alone_state = member_state(pair.loss.state_dict(), 0), alone.loss.state_dict()
    name = "actor_network_params.module.0.module.0.weight"
    if algo == "ddpg":
        torch.testing.assert_close(pair_state[name], alone_state[name])
    before = make_actor_critic_agent(config, env, seeds=[4]).loss.state_dict()[name]
    step_pair = (pair_state[name] - before).abs().mean()
    step_alone = (alone_state[name] - before).abs().mean()
    assert step_pair == pytest.approx(float(step_alone), rel=0.2)  # not halved by a mean


@pytest.mark.parametrize("algo", ALGOS)
def test_each_runs_critic_estimate_is_its_own_critics(env, algo):
    pair = make_actor_critic_agent(tiny_config(algo), env, seeds=[4, 5])
    sample = population_sample(2)
    estimate = pair.critic_estimate(sample)
    assert estimate.shape == (2, BATCH)
    for member, seed in enumerate((4, 5)):
        alone = make_actor_critic_agent(tiny_config(algo), env, seeds=[seed])
        torch.testing.assert_close(estimate[member], alone.critic_estimate(sample[member]))


@pytest.mark.parametrize("algo", ALGOS)
def test_a_member_exports_and_reloads_as_a_population_of_one(env, algo):
    config = tiny_config(algo, num_snapshots=2)
    pair = make_actor_critic_agent(config, env, seeds=[0, 1])
    pair.update(population_sample(2))
    pair.update(population_sample(2, seed=1))
    members = [pair.member_state_dict(n) for n in range(2)]
    one = make_actor_critic_agent(config, env, seeds=[9])
    one.load_state_dict(members[1])
    observation = TensorDict(observation=torch.randn(5, OBS), batch_size=[5])
    with torch.no_grad():
        expected = pair.member_policy(1)(observation.clone())["action"]
        torch.testing.assert_close(one.policy(observation.clone())["action"], expected)
    torch.testing.assert_close(stack_member_states(members), pair.state_dict())


def test_members_at_different_stages_cannot_be_stacked(env):
    config = tiny_config("td3")
    agent = make_actor_critic_agent(config, env, seeds=[0])
    for _ in range(2):  # both optimisers have stepped
        agent.update(population_sample(1))
    once = agent.state_dict()
    agent.update(population_sample(1))
    with pytest.raises(ValueError, match="num_updates: members disagree"):
        stack_member_states([once, agent.state_dict()])


def test_stacked_critics_are_one_value_operator_per_critic(env):
    agent = make_actor_critic_agent(tiny_config("aac", num_snapshots=3), env, seeds=[0, 1, 2, 3])
    assert isinstance(agent.loss.qvalue_network, ValueOperator)
    ring = agent.loss.snapshot_qvalue_network_params
    assert ring.batch_size == (3, 2)
    assert ring["module", "0", "weight"].shape[:3] == (3, 2, 4)  # [K, critics, runs, ...]
    metrics = agent.update(population_sample(4))
    assert metrics.batch_size == (4,)


@pytest.mark.parametrize(("algo", "extra"), [("ddpg", {}), ("td3", {}), ("aac", {}),
                                             ("aac", {"snapshot_source": "target"})])
def test_a_transfer_starts_each_run_from_its_sources_networks_with_fresh_targets(
    env, algo, extra
):
    config = tiny_config(algo, num_snapshots=2, **extra) if algo == "aac" else tiny_config(algo)
    sources = make_actor_critic_agent(config, env, seeds=[0, 1])
    for step in range(4):  # targets, snapshots and optimisers move away from the networks
        sources.update(population_sample(2, seed=step))
    networks = [sources.networks_of(sources.member_state_dict(n)) for n in range(2)]
    critic = "value_network_params" if algo == "ddpg" else "qvalue_network_params"
    assert {k.split(".")[0] for k in networks[0]["loss"]} == {"actor_network_params", critic}

    runs = make_actor_critic_agent(config, env, seeds=[5, 6])
    runs.load_member_networks(networks[::-1])  # run 0 from source 1, run 1 from source 0
    started = runs.state_dict()
    for member, source in ((0, 1), (1, 0)):
        loss = member_state(started, member)["loss"]
        trained = networks[source]["loss"]
        for key, value in trained.items():
            torch.testing.assert_close(loss[key], value, rtol=0, atol=0)
            for copy in (f"target_{key}", f"snapshot_{key}"):
                if copy in loss:  # a copy of the trained network, not of the source's copy
                    torch.testing.assert_close(loss[copy], value.expand_as(loss[copy]))
    copies = [k for k in started["loss"] if k.startswith(("target_", "snapshot_"))]
    assert copies and not started["critic_optimizer"]["state"] and started["num_updates"] == 0
    runs.update(population_sample(2))  # and it trains from there


def test_networks_of_another_algorithm_or_size_do_not_load(env):
    td3 = make_actor_critic_agent(tiny_config("td3"), env, seeds=[0])
    with pytest.raises(KeyError, match="missing .*value_network_params.*unexpected .*qvalue"):
        make_actor_critic_agent(tiny_config("ddpg"), env, seeds=[0]).load_member_networks(
            [td3.networks_of(td3.state_dict())])
    wider = ActorCriticConfig(algo="td3", hidden_sizes=(64, 32))
    with pytest.raises(ValueError, match="actor_network_params.*trained shape"):
        make_actor_critic_agent(wider, env, seeds=[0]).load_networks(td3.networks_of(
            td3.state_dict()))
