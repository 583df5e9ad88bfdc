"""The composite option actor: batched heads, gating, argmax vs sampling, holding, resets."""

import pytest
import torch
from tensordict import TensorDict
from torchrl.collectors import Collector
from torchrl.envs import GymEnv, StepCounter, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from aac_rl.hrl import (
    OPTION_ACTION_KEY,
    OPTION_KEY,
    OPTION_LOGITS_KEY,
    OPTION_STEPS_LEFT_KEY,
    OptionActor,
)

NUM_OPTIONS = 3


@pytest.fixture
def agent(tiny_agent):
    return tiny_agent(NUM_OPTIONS)


def _state(batch: int, steps_left: int = 0) -> TensorDict:
    return TensorDict(
        {
            "observation": torch.randn(batch, 3),
            OPTION_KEY: torch.zeros(batch, dtype=torch.int64),
            OPTION_LOGITS_KEY: torch.zeros(batch, NUM_OPTIONS),
            OPTION_STEPS_LEFT_KEY: torch.full((batch,), steps_left, dtype=torch.int64),
        },
        batch_size=[batch],
    )


def _fix_gating(actor: OptionActor, monkeypatch, logits: torch.Tensor) -> None:
    monkeypatch.setattr(actor, "gating_logits", lambda observation: logits)


def test_all_heads_in_one_call_match_each_head_alone(agent):
    """The vmapped heads and gating equal a Python loop over the individual networks."""
    loss = agent.loss
    observation = torch.randn(7, 3)
    batched = agent.policy.head_actions(observation)
    logits = agent.policy.gating_logits(observation)
    critic = loss.qvalue_network
    head, inputs = loss.actor_network, TensorDict(observation=observation, batch_size=[7])
    for option in range(NUM_OPTIONS):
        with loss.actor_network_params[option].to_module(head):
            action = head(inputs.clone())["action"]
        torch.testing.assert_close(batched[option], action)
        with loss.target_actor_network_params[option].to_module(head):
            target = head(inputs.clone())["action"]
        with loss.target_qvalue_network_params[0].to_module(critic):
            q1 = critic(TensorDict(observation=observation, action=target, batch_size=[7]))
        torch.testing.assert_close(logits[:, option], q1["state_action_value"].squeeze(-1))
    assert not torch.allclose(batched[0], batched[1]), "heads must be initialised independently"


def test_deterministic_policy_takes_the_argmax_option_and_its_heads_action(agent, monkeypatch):
    logits = torch.randn(64, NUM_OPTIONS)
    for actor in (agent.policy, agent.exploration_policy[0]):
        _fix_gating(actor, monkeypatch, logits)
    state = _state(64)
    out = agent.policy(state.clone())
    assert torch.equal(out[OPTION_KEY], logits.argmax(-1))
    heads = agent.policy.head_actions(state["observation"])
    expected = heads[out[OPTION_KEY], torch.arange(64)]
    torch.testing.assert_close(out["action"], expected)
    torch.testing.assert_close(out[OPTION_LOGITS_KEY], logits)
    # The exploration policy is deterministic too under TorchRL's deterministic exploration type.
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        explored = agent.exploration_policy(state.clone())
    assert torch.equal(explored[OPTION_KEY], logits.argmax(-1))
    torch.testing.assert_close(explored["action"], expected)


def test_exploration_samples_the_gating_softmax_and_adds_noise(agent, monkeypatch):
    batch = 4000
    logits = torch.log(torch.tensor([0.2, 0.5, 0.3])).expand(batch, NUM_OPTIONS)
    _fix_gating(agent.exploration_policy[0], monkeypatch, logits)
    torch.manual_seed(1)
    out = agent.exploration_policy(_state(batch))
    frequency = torch.bincount(out[OPTION_KEY], minlength=NUM_OPTIONS).float() / batch
    # 4000 draws: the standard error of each frequency is below 0.008.
    torch.testing.assert_close(frequency, torch.tensor([0.2, 0.5, 0.3]), atol=0.03, rtol=0)
    noise = out["action"] - out[OPTION_ACTION_KEY]
    inside = out["action"].abs() < 2.0  # Pendulum's bound: clamped samples are not Gaussian
    assert out["action"].abs().max() <= 2.0
    assert 0.17 < noise[inside].std() < 0.23  # exploration_noise 0.2


def test_option_is_held_for_the_configured_steps_then_reselected(agent, monkeypatch):
    hold = agent.config.option_hold_steps
    state = _state(16)
    chosen, steps_left = [], []
    for _ in range(3 * hold):
        logits = torch.randn(16, NUM_OPTIONS)
        _fix_gating(agent.policy, monkeypatch, logits)
        state = agent.policy(state)
        chosen.append((state[OPTION_KEY].clone(), logits.argmax(-1)))
        steps_left.append(int(state[OPTION_STEPS_LEFT_KEY][0]))
    assert steps_left == [hold - 1 - k for k in range(hold)] * 3
    for step, (option, _) in enumerate(chosen):
        selection_step = step - step % hold
        assert torch.equal(option, chosen[selection_step][1]), step
    # The logits change every step, so holding is what keeps the option constant.
    assert not all(torch.equal(c[1], chosen[0][1]) for c in chosen)


def test_a_new_episode_reselects_the_option(agent):
    env = TransformedEnv(GymEnv("Pendulum-v1"), StepCounter(max_steps=4))
    for transform in agent.env_transforms():
        env.append_transform(transform)
    rollout = env.rollout(12, agent.exploration_policy, break_when_any_done=False)
    step_count = rollout["step_count"].squeeze(-1).tolist()
    assert step_count == [0, 1, 2, 3] * 3
    # 4-step episodes with hold 3: select, hold, hold, select | select (reset), ...
    assert rollout[OPTION_STEPS_LEFT_KEY].tolist() == [2, 1, 0, 2] * 3
    assert rollout["next", OPTION_KEY].tolist()[:3] == rollout[OPTION_KEY].tolist()[:3]


def test_actor_without_the_option_state_says_how_to_get_it(agent):
    with pytest.raises(KeyError, match="env_transforms"):
        agent.policy(TensorDict(observation=torch.randn(2, 3), batch_size=[2]))


def test_a_collector_finds_the_option_primer_by_itself(agent):
    collector = Collector(
        GymEnv("Pendulum-v1"),
        agent.exploration_policy,
        frames_per_batch=6,
        total_frames=6,
        auto_register_policy_transforms=True,
    )
    batch = next(iter(collector))
    collector.shutdown()
    assert batch[OPTION_STEPS_LEFT_KEY].tolist() == [2, 1, 0, 2, 1, 0]
