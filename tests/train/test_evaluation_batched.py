"""Batched evaluation: N runs x E episodes in one batched env equal the same episodes run one
by one; per-episode seeds; the agents' policies and transforms on a batch [N, E]; bad input."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs.utils import ExplorationType, set_exploration_type

from aac_rl.agents import ActorCriticConfig, make_actor_critic_agent
from aac_rl.envs import (
    PegInHoleConfig,
    RandomizationConfig,
    ScriptedInsertion,
    make_batched_env,
    make_env,
)
from aac_rl.hrl import AdInfoHRLConfig, make_adinfohrl_agent
from aac_rl.train.evaluation import (
    OUTCOMES,
    EpisodeRecord,
    EvalResult,
    episode_outcome,
    episode_seeds,
    evaluate_batched,
)

CONFIG = PegInHoleConfig(episode_steps=50, ft_noise_n=0.1)
RANDOMIZATION = RandomizationConfig(friction=(0.3, 0.8), hole_noise_mm=(0.0, 4.0))
"""Hole offsets up to 4 mm: the (slowed) scripted policy inserts at different steps, or
times out, depending on the episode."""


class SlowedInsertion(TensorDictModuleBase):
    """A population policy: run n takes ``gains[n]`` x the scripted action. Elementwise, so a
    row of the batch computes exactly what the run's own policy computes on one episode."""

    def __init__(self, gains: list[float]) -> None:
        super().__init__()
        self.scripted = ScriptedInsertion(CONFIG)
        self.in_keys, self.out_keys = ["observation"], ["action"]
        self.register_buffer("gains", torch.tensor(gains))

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        action = self.scripted(tensordict).get("action")
        gains = self.gains.view(-1, *([1] * (action.ndim - 1)))  # [N, 1, ...]
        return tensordict.set("action", action * gains)


def _one_by_one(seed: int, episodes: int, gain: float, max_steps: int) -> EvalResult:
    """A run's episodes, each in its own make_env seeded with its episode seed."""
    policy = SlowedInsertion([gain])
    rollouts = []
    for episode_seed in episode_seeds(seed, episodes):
        env = make_env(CONFIG, randomization=RANDOMIZATION, seed=int(episode_seed))
        rollouts.append(env.rollout(max_steps, policy, break_when_any_done=True))
    return EvalResult.from_episodes(rollouts)


@pytest.mark.parametrize("seeds, gains", [([7], [0.8]), ([7, 8, 9], [1.0, 0.7, 0.3])],
                         ids=["N=1", "N=3"])
def test_batched_evaluation_equals_the_episodes_run_one_by_one(seeds, gains):
    episodes, max_steps = 4, CONFIG.episode_steps
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION,
                           seeds=episode_seeds(seeds, episodes))
    results = evaluate_batched(env, SlowedInsertion(gains), seeds=seeds, max_steps=max_steps)
    assert len(results) == len(seeds)
    for result, seed, gain in zip(results, seeds, gains):
        expected = _one_by_one(seed, episodes, gain, max_steps)
        np.testing.assert_equal(dataclasses.asdict(result), dataclasses.asdict(expected))
    # Reusing the env (re-seeded inside) evaluates the same episodes again.
    again = evaluate_batched(env, SlowedInsertion(gains), seeds=seeds, max_steps=max_steps)
    np.testing.assert_equal([dataclasses.asdict(r) for r in again],
                            [dataclasses.asdict(r) for r in results])


def test_the_comparison_sees_mixed_outcomes():
    """The equality above is not vacuous: episodes end at different steps within a run
    (a run's rows are padded past their end), and differently across runs."""
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION,
                           seeds=episode_seeds([7, 8, 9], 4))
    rollout = env.rollout(CONFIG.episode_steps, SlowedInsertion([1.0, 0.7, 0.3]),
                          break_when_any_done=False, break_when_all_done=True)
    lengths = rollout["next", "done"].squeeze(-1).int().argmax(-1) + 1
    assert all(len(set(row.tolist())) > 1 for row in lengths[:2])
    results = evaluate_batched(env, SlowedInsertion([1.0, 0.7, 0.3]), seeds=[7, 8, 9],
                               max_steps=CONFIG.episode_steps)
    rates = [result.success_rate for result in results]
    assert rates[0] == 1.0 and 0.0 < rates[1] < 1.0 and rates[2] == 0.0, rates


def test_a_short_step_budget_cuts_every_episode_as_the_single_rollout_does():
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION, seeds=episode_seeds([3, 4], 2))
    results = evaluate_batched(env, SlowedInsertion([1.0, 1.0]), seeds=[3, 4], max_steps=5)
    for result, seed in zip(results, (3, 4)):
        expected = _one_by_one(seed, 2, 1.0, max_steps=5)
        np.testing.assert_equal(dataclasses.asdict(result), dataclasses.asdict(expected))
        assert result.success_rate == 0.0


def _ending(*, success=False, unstable=False, terminated=False, steps=3) -> TensorDict:
    """A rollout [steps] whose last step has the given flags (the task's: an unstable or
    successful step is also terminated)."""
    flags = {"success": success, "unstable": unstable, "terminated": terminated}
    nxt = {k: torch.zeros(steps, 1, dtype=torch.bool) for k in flags}
    for key, value in flags.items():
        nxt[key][-1] = value
    return TensorDict({"next": nxt}, batch_size=[steps])


def test_an_episode_ends_in_exactly_one_outcome():
    endings = {
        "success": _ending(success=True, terminated=True),
        "unstable": _ending(unstable=True, terminated=True),
        "unsafe": _ending(terminated=True),
        "time_out": _ending(),
    }
    assert set(endings) == set(OUTCOMES)
    for outcome, episode in endings.items():
        assert episode_outcome(episode) == outcome
    # Only the last step counts: a flag raised earlier (a reset's leftovers) does not.
    early = _ending()
    early["next", "terminated"][0] = True
    assert episode_outcome(early) == "time_out"


def test_an_episode_record_reads_the_rollout_in_the_tasks_units():
    episode = _ending(success=True, terminated=True, steps=4)
    episode["action"] = torch.tensor([[1.0, 0.0], [-0.96, 0.5], [0.94, -1.0], [0.0, 0.0]])
    episode["next", "reward"] = torch.tensor([[-0.01], [-0.01], [-0.01], [0.98]])
    episode["next", "max_force"] = torch.tensor([[1.0], [7.5], [3.0], [2.0]])
    scaled = torch.arange(12, dtype=torch.float32) / 10
    episode["next", "observation"] = scaled.expand(4, 12).clone()
    episode["option"] = torch.tensor([2, 2, 0, 2])
    episode["option_logits"] = torch.zeros(4, 3)
    scale = [2.0] * 12
    record = EpisodeRecord.from_episode(episode, seed=5, observation_scale=scale,
                                        action_bound=torch.ones(2), gamma=0.5,
                                        critic_estimate=0.25)
    assert (record.outcome, record.steps, record.seed) == ("success", 4, 5)
    assert record.episode_return == pytest.approx(0.95)
    assert record.discounted_return == pytest.approx(-0.01 - 0.005 - 0.0025 + 0.98 / 8)
    assert record.critic_estimate == 0.25
    assert record.peak_force == 7.5
    assert record.final_observation["z_mm"] == pytest.approx(0.4)  # 0.2 x the scale 2
    assert record.action_saturation == 3 / 8  # 1.0, -0.96 and -1.0; not 0.94
    assert record.option_steps == [1, 0, 3]
    flat = EpisodeRecord.from_episode(episode.exclude("option", "option_logits"), seed=5,
                                      observation_scale=(), action_bound=torch.ones(2),
                                      gamma=0.5, critic_estimate=0.25)
    assert flat.option_steps is None and flat.final_observation["z_mm"] == pytest.approx(0.2)


def test_the_outcome_counts_add_up_to_the_episodes():
    env = make_batched_env(CONFIG, randomization=RANDOMIZATION,
                           seeds=episode_seeds([7, 8, 9], 4))
    results = evaluate_batched(env, SlowedInsertion([1.0, 0.7, 0.3]), seeds=[7, 8, 9],
                               max_steps=CONFIG.episode_steps)
    for result in results:
        failures = result.unsafe_episodes + result.unstable_episodes + result.timeout_episodes
        assert result.success_rate * result.episodes + failures == result.episodes
    # The slowest run never inserts within the budget: every episode is a time-out.
    assert results[2].timeout_episodes == 4


def test_episode_seeds():
    grid = episode_seeds([0, 1, 2], 5)
    assert grid.shape == (3, 5) and np.array_equal(grid[1], episode_seeds(1, 5))
    assert len(np.unique(grid)) == 15  # no episode shared within or between runs
    assert np.array_equal(episode_seeds(1, 3), episode_seeds(1, 5)[:3])
    with pytest.raises(ValueError, match="episodes=0"):
        episode_seeds(0, 0)
    with pytest.raises(ValueError, match="seeds must lie in"):
        episode_seeds([-1], 2)


@pytest.mark.parametrize("kind", ["td3", "adinfohrl"])
def test_agents_policies_and_transforms_run_on_a_batch(kind):
    """The agents' deterministic policies, with their env transforms (observation scaling,
    adInfoHRL's option-state primer), evaluate on [N, E] as on one env per episode. TD3's
    MLP gives bitwise the same actions on a batch (checked here); adInfoHRL's vmapped option
    heads round differently (~1e-7 relative), so its episodes agree to float rounding only."""
    torch.manual_seed(0)
    spec_env = make_env(CONFIG, seed=0)
    if kind == "td3":
        agent = make_actor_critic_agent(
            ActorCriticConfig(algo="td3", hidden_sizes=(16, 16)), spec_env)
    else:
        agent = make_adinfohrl_agent(
            AdInfoHRLConfig(num_options=2, hidden_sizes=(16, 16), option_hidden_sizes=(16, 16)),
            spec_env)

    def with_agent_transforms(env):
        for transform in agent.env_transforms():
            env.append_transform(transform)
        return env

    seeds, episodes, max_steps = [1, 2], 2, 8
    env = with_agent_transforms(make_batched_env(CONFIG, seeds=episode_seeds(seeds, episodes)))
    results = evaluate_batched(env, agent.policy, seeds=seeds, max_steps=max_steps)
    for result, seed in zip(results, seeds):
        rollouts = []
        for episode_seed in episode_seeds(seed, episodes):
            single = with_agent_transforms(make_env(CONFIG, seed=int(episode_seed)))
            with set_exploration_type(ExplorationType.DETERMINISTIC), torch.no_grad():
                rollouts.append(single.rollout(max_steps, agent.policy,
                                               break_when_any_done=True))
        expected = EvalResult.from_episodes(rollouts)
        if kind == "td3":
            np.testing.assert_equal(dataclasses.asdict(result), dataclasses.asdict(expected))
        else:  # float32 rounding, amplified by at most 8 steps of contact physics
            assert result.success_rate == expected.success_rate
            for field in ("mean_return", "mean_peak_force"):
                assert getattr(result, field) == pytest.approx(getattr(expected, field),
                                                               rel=1e-5), field


def test_bad_input():
    policy = SlowedInsertion([1.0])
    with pytest.raises(TypeError, match=r"batch \[runs, episodes\]"):
        evaluate_batched(make_env(CONFIG, seed=0), policy, seeds=[0], max_steps=5)
    with pytest.raises(TypeError, match=r"batch \[runs, episodes\]"):
        evaluate_batched(make_batched_env(CONFIG, seeds=[0, 1]), policy, seeds=[0], max_steps=5)
    env = make_batched_env(CONFIG, seeds=episode_seeds([0, 1], 2))
    with pytest.raises(ValueError, match="3 runs but the env has 2"):
        evaluate_batched(env, policy, seeds=[0, 1, 2], max_steps=5)
    with pytest.raises(ValueError, match="max_steps=0"):
        evaluate_batched(env, policy, seeds=[0, 1], max_steps=0)
