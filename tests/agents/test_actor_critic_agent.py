"""DDPG / TD3 / AAC agents built from one config: pieces, policy delay, exact resume, training."""

from __future__ import annotations

import io

import pytest
import torch
from tensordict import TensorDictBase
from torchrl.collectors import Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, Unbounded
from torchrl.envs import EnvBase, GymEnv, TensorDictPrimer, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type
from torchrl.objectives import DDPGLoss, SoftUpdate, TD3Loss

from aac_rl.agents import ActorCriticConfig, Agent, PopulationAgent, make_actor_critic_agent
from aac_rl.objectives import AACLoss, CriticSnapshotUpdater

ALGOS = ("ddpg", "td3", "aac")


def tiny_config(algo: str, **overrides) -> ActorCriticConfig:
    return ActorCriticConfig(algo=algo, hidden_sizes=(32, 32), **overrides)


@pytest.fixture
def env() -> EnvBase:
    env = GymEnv("Pendulum-v1")
    env.set_seed(0)
    return env


def replay_sample(env: EnvBase, agent, frames: int = 32) -> TensorDictBase:
    with torch.no_grad():
        return env.rollout(frames, agent.exploration_policy, break_when_any_done=False)


@pytest.mark.parametrize(
    ("algo", "loss_type", "updater_type", "num_critics"),
    [
        ("ddpg", DDPGLoss, SoftUpdate, 1),
        ("td3", TD3Loss, SoftUpdate, 2),
        ("aac", AACLoss, CriticSnapshotUpdater, 2),
    ],
)
def test_one_config_builds_the_algorithms_pieces(
    env, algo, loss_type, updater_type, num_critics
):
    agent = make_actor_critic_agent(tiny_config(algo), env)
    assert isinstance(agent, Agent) and isinstance(agent, PopulationAgent)
    assert type(agent.loss) is loss_type and type(agent.target_updater) is updater_type
    # one weight and one bias per layer (3 layers), stacked over the critics, in the optimiser
    optimised = agent.critic_optimizer.param_groups[0]["params"]
    assert len(optimised) == 6
    stacked = () if num_critics == 1 else (num_critics,)
    assert all(p.shape[: len(stacked)] == stacked for p in optimised)
    assert agent.target_updater.eps == pytest.approx(1 - agent.config.tau)
    assert agent.loss.value_estimator.gamma == pytest.approx(agent.config.gamma)
    if algo != "ddpg":
        assert (agent.loss.policy_noise, agent.loss.noise_clip) == (0.2, 0.2)


def test_aac_options_reach_the_loss_and_updater(env):
    config = ActorCriticConfig.aac_authors_code(
        hidden_sizes=(32, 32),
        num_snapshots=4,
        snapshot_interval=3,
        snapshot_reduction="min_of_mean",
    )
    agent = make_actor_critic_agent(config, env)
    assert agent.loss.snapshot_qvalue_network_params.batch_size == torch.Size([4, 2])
    assert (agent.loss.snapshot_source, agent.loss.snapshot_reduction) == ("target", "min_of_mean")
    assert agent.target_updater.snapshot_interval == 3
    assert not agent.loss.deactivate_vmap
    looped = make_actor_critic_agent(tiny_config("aac", deactivate_vmap=True), env)
    assert looped.loss.deactivate_vmap


def test_exploration_adds_bounded_noise_only_when_exploring(env):
    agent = make_actor_critic_agent(tiny_config("td3", exploration_noise=0.5), env)
    observation = env.reset()
    with torch.no_grad(), set_exploration_type(ExplorationType.DETERMINISTIC):
        deterministic = agent.policy(observation.clone())["action"]
        assert torch.equal(agent.exploration_policy(observation.clone())["action"], deterministic)
    with torch.no_grad(), set_exploration_type(ExplorationType.RANDOM):
        explored = torch.stack(
            [agent.exploration_policy(observation.clone())["action"] for _ in range(200)]
        )
    spec = env.action_spec_unbatched
    assert (explored >= spec.space.low).all() and (explored <= spec.space.high).all()
    inside = explored[(explored.abs() < 1.9).squeeze(-1)]  # away from the clipping at +-2
    assert not torch.equal(explored[0], deterministic)
    assert (inside - deterministic).std() == pytest.approx(0.5, rel=0.25)


@pytest.mark.parametrize("algo", ALGOS)
def test_privileged_critic_reads_extra_inputs_the_actor_never_sees(algo):
    env = TransformedEnv(
        GymEnv("Pendulum-v1"), TensorDictPrimer(dr_params=Unbounded(shape=(2,)), default_value=0.5)
    )
    agent = make_actor_critic_agent(tiny_config(algo, critic_inputs=("dr_params",)), env)
    critic = agent.loss.value_network if algo == "ddpg" else agent.loss.qvalue_network
    assert "dr_params" in critic.in_keys and "dr_params" not in agent.policy.in_keys
    with torch.no_grad():
        agent.policy(env.reset().exclude("dr_params"))  # deployable without dr_params

    sample = replay_sample(env, agent)
    shifted = sample.clone()
    shifted["dr_params"] += 1.0
    shifted["next", "dr_params"] += 1.0
    torch.manual_seed(0)
    _, info = agent._critic_loss(sample)
    torch.manual_seed(0)
    _, shifted_info = agent._critic_loss(shifted)
    # both the prediction and the bootstrapped target read dr_params
    assert not torch.allclose(info["pred_value"], shifted_info["pred_value"])
    assert not torch.allclose(info["target_value"], shifted_info["target_value"])
    actor_loss, _ = agent._actor_loss(sample)
    shifted_actor_loss, _ = agent._actor_loss(shifted)
    assert not torch.allclose(actor_loss, shifted_actor_loss)
    for _ in range(2):  # a delayed actor step included
        agent.update(sample)


def test_an_extra_critic_input_missing_from_the_env_is_named():
    with pytest.raises(ValueError, match="no observation entry 'friction'"):
        make_actor_critic_agent(
            tiny_config("td3", critic_inputs=("friction",)), GymEnv("Pendulum-v1")
        )


@pytest.mark.parametrize("algo", ALGOS)
def test_actor_and_targets_move_only_every_policy_delay_updates(env, algo):
    agent = make_actor_critic_agent(tiny_config(algo, policy_delay=3), env)
    sample = replay_sample(env, agent)

    def actor_weights() -> dict[str, torch.Tensor]:
        return {
            name: value.clone()
            for name, value in agent.loss.state_dict().items()
            if "actor_network_params" in name and name.endswith("weight")
        }

    for step in range(1, 7):
        before = actor_weights()  # the actor's and its target's
        metrics = agent.update(sample)
        delayed = step % 3 == 0
        assert ("loss_actor" in metrics.keys()) == delayed
        assert all(value.shape == (1,) for value in metrics.values())  # one run
        for name, value in actor_weights().items():
            assert (not torch.equal(value, before[name])) == delayed, (name, step)
    assert agent.num_updates == 6


@pytest.mark.parametrize("algo", ALGOS)
def test_a_critic_warmup_update_moves_the_critics_and_targets_not_the_actor(env, algo):
    agent = make_actor_critic_agent(tiny_config(algo, policy_delay=1), env)
    sample = replay_sample(env, agent)
    before = {name: value.clone() for name, value in agent.loss.state_dict().items()}
    metrics = agent.update(sample, update_actor=False)
    assert "loss_actor" not in metrics.keys() and "loss_critic" in metrics.keys()
    moved = {name.split(".")[0] for name, value in agent.loss.state_dict().items()
             if name.endswith("weight") and not torch.equal(value, before[name])}
    # DDPG / TD3 soft-update their target critics; AAC's first snapshot copies the critics.
    critic = "value_network_params" if algo == "ddpg" else "qvalue_network_params"
    follows = "snapshot_" if algo == "aac" else "target_"
    assert moved == {critic, follows + critic}


@pytest.mark.parametrize("algo", ALGOS)
def test_the_critic_estimate_is_what_the_critic_loss_predicts(env, algo):
    """``critic_estimate`` evaluates the online critics (not the targets: one update moved
    them apart) as the critic loss does, averaged over TD3's twins."""
    agent = make_actor_critic_agent(tiny_config(algo, policy_delay=1), env)
    sample = replay_sample(env, agent)
    agent.update(sample)
    critic_loss = agent.loss.loss_value if algo == "ddpg" else agent.loss.value_loss
    predicted = critic_loss(sample)[1]["pred_value"]
    expected = predicted if algo == "ddpg" else predicted.mean(0)
    estimate = agent.critic_estimate(sample)
    assert estimate.shape == sample.shape
    torch.testing.assert_close(estimate, expected.detach())


@pytest.mark.parametrize(
    "config",
    [
        tiny_config("ddpg"),
        tiny_config("td3"),
        ActorCriticConfig.aac_authors_code(hidden_sizes=(32, 32), num_snapshots=2),
    ],
    ids=ALGOS,
)
def test_a_resumed_agent_continues_exactly(env, config):
    torch.manual_seed(0)
    agent = make_actor_critic_agent(config, env)
    sample = replay_sample(env, agent)
    for _ in range(5):  # odd: the resume falls between two delayed actor updates
        agent.update(sample)
    checkpoint = io.BytesIO()
    torch.save(agent.state_dict(), checkpoint)

    torch.manual_seed(1)  # different initial weights
    resumed = make_actor_critic_agent(config, env)
    checkpoint.seek(0)
    resumed.load_state_dict(torch.load(checkpoint, weights_only=False))

    for step in range(5):
        torch.manual_seed(step)
        expected = agent.update(sample)
        torch.manual_seed(step)
        got = resumed.update(sample)
        torch.testing.assert_close(got, expected, rtol=0, atol=0)
    torch.testing.assert_close(resumed.loss.state_dict(), agent.loss.state_dict(), rtol=0, atol=0)
    assert resumed.state_dict()["target_updater"] == agent.state_dict()["target_updater"]


@pytest.mark.parametrize("algo", ALGOS)
def test_a_few_hundred_frames_with_a_collector_train_the_agent(env, algo):
    torch.manual_seed(0)
    config = tiny_config(algo, batch_size=32)
    agent = make_actor_critic_agent(config, env)
    collector = Collector(
        env,
        agent.exploration_policy,
        frames_per_batch=50,
        total_frames=300,
        init_random_frames=100,
        auto_register_policy_transforms=False,
    )
    buffer = ReplayBuffer(storage=LazyTensorStorage(1_000), batch_size=config.batch_size)
    initial = {name: value.clone() for name, value in agent.loss.state_dict().items()}
    for batch in collector:
        agent.observe(batch)
        buffer.extend(batch.reshape(-1))
        if len(buffer) >= 100:
            for _ in range(10):
                metrics = agent.update(buffer.sample())
                assert all(torch.isfinite(value) for value in metrics.values())
    collector.shutdown()

    assert agent.num_updates == 50
    trained = agent.loss.state_dict()
    weights = [name for name in trained if name.endswith("weight")]
    assert weights and all(not torch.equal(trained[name], initial[name]) for name in weights)
