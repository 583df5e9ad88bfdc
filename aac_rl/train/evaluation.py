"""The evaluation protocol: deterministic episodes from fixed seeds.

Each evaluation replays the same ``episodes`` start conditions, so two checkpoints are compared
on paired episodes and the learning curve is not blurred by which hole offsets happened to be
drawn. Success rate is the primary metric; the return is reported too, because the paper's
curves show it.

Two ways to run it, with different (each fixed) start conditions:

* :func:`evaluate` — one run, one env: the env is re-seeded from ``seed`` before every round
  and the episodes run back to back from that one random stream.
* :func:`evaluate_batched` — N runs (a population; N = 1 is fine) at once: all E episodes of
  all N runs are the members of one batched env ``[N, E]``, stepped in lockstep until each
  episode's first ``done``. Episode ``e`` of run ``n`` has its own seed,
  ``episode_seeds(seeds[n], E)[e]``, so an episode does not depend on how the episodes before
  it went, and a run's evaluation does not depend on the other runs. For the same ``seed``
  the two functions therefore evaluate *different* episodes (same distribution, different
  draws): numbers from one are not paired with numbers from the other.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import asdict, dataclass

import numpy as np
import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import EnvBase, TransformedEnv
from torchrl.envs.utils import ExplorationType, set_exploration_type

from aac_rl.envs import OBSERVATION_NAMES, BatchedPegInHoleEnv
from aac_rl.envs.batched import check_seeds
from aac_rl.hrl.option_actor import OPTION_KEY, OPTION_LOGITS_KEY

OUTCOMES: tuple[str, ...] = ("success", "unsafe", "unstable", "time_out")
"""How an episode ends: the pegs inserted; a force or torque bound crossed (the task's safety
termination); the physics diverged; or the step budget ran out with none of these — a policy
that jams in the hole's mouth and one that lifts the pegs away both end here."""

SATURATION = 0.95
"""An action entry counts as saturated at this fraction of its bound or beyond."""


def episode_outcome(episode: TensorDictBase) -> str:
    """The :data:`OUTCOMES` entry of a rollout ``[T]`` that ends at its first ``done`` (or where
    the step budget ran out)."""
    final = episode[-1]["next"]
    if final["success"].item():
        return "success"
    if final["unstable"].item():
        return "unstable"
    if final["terminated"].item():
        return "unsafe"
    return "time_out"


@dataclass(frozen=True)
class EvalResult:
    episodes: int
    success_rate: float
    mean_return: float
    std_return: float
    mean_steps_to_success: float
    """Mean episode length over the successful episodes (NaN when none succeeded)."""
    mean_peak_force: float
    """Mean over episodes of the largest contact force (N) seen in the episode."""
    unstable_episodes: int
    unsafe_episodes: int
    """Episodes ended by a force or torque bound."""
    timeout_episodes: int
    """Episodes that used the whole step budget without inserting (see :data:`OUTCOMES`)."""

    def as_metrics(self, prefix: str = "eval") -> dict[str, float]:
        return {f"{prefix}/{name}": float(value) for name, value in asdict(self).items()}

    @classmethod
    def from_episodes(cls, episodes: Sequence[TensorDictBase]) -> EvalResult:
        """Summarise episodes, each a rollout ``[T]`` that ends at its first ``done`` (or
        where the step budget ran out)."""
        returns = torch.tensor([episode["next", "reward"].sum().item() for episode in episodes])
        outcomes = [episode_outcome(episode) for episode in episodes]
        success_lengths = [episode.shape[0] for episode, outcome in zip(episodes, outcomes)
                           if outcome == "success"]
        peak_forces = [episode["next", "max_force"].max().item() for episode in episodes]
        return cls(
            episodes=len(episodes),
            success_rate=outcomes.count("success") / len(episodes),
            mean_return=returns.mean().item(),
            std_return=returns.std(unbiased=False).item(),
            mean_steps_to_success=(
                sum(success_lengths) / len(success_lengths) if success_lengths else float("nan")
            ),
            mean_peak_force=sum(peak_forces) / len(episodes),
            unstable_episodes=outcomes.count("unstable"),
            unsafe_episodes=outcomes.count("unsafe"),
            timeout_episodes=outcomes.count("time_out"),
        )


@dataclass(frozen=True)
class EpisodeRecord:
    """One evaluation episode in detail: *how* a policy fails, which a success rate hides.

    A policy at 0% may jam the pegs in the hole's mouth or lift them out of reach; both end
    as a time-out, and only the end pose tells them apart. Its critic may also believe in a
    return it never gets: ``critic_estimate`` beside ``discounted_return`` shows an
    overestimating critic, the failure AAC's averaged target is meant to damp.
    """

    seed: int
    outcome: str
    """One of :data:`OUTCOMES`."""
    steps: int
    episode_return: float
    discounted_return: float
    """Σ_t γ^t r_t from the first step, with the agent's discount γ."""
    critic_estimate: float
    """The agent's critic's Q(s₀, a₀) of the first observation and action (the mean over
    twin critics): what it expects ``discounted_return`` to be. For a time-out the two
    differ even for an exact critic, which bootstraps through the truncation and so counts
    what would follow the step budget: by γ^T |V(s_T)| at most (0.13 |V| at T = 200, γ =
    0.99)."""
    peak_force: float
    """Largest contact force (N) of the episode."""
    final_observation: dict[str, float]
    """The observation after the last step in the task's units (mm, deg, N, Nm: the agent's
    observation scaling undone), by :data:`~aac_rl.envs.OBSERVATION_NAMES`: the peg tips'
    centroid relative to the nominal hole top, the holder's angles, the F/T reading."""
    action_saturation: float
    """Share of the action entries at :data:`SATURATION` of their bound or beyond."""
    option_steps: list[int] | None
    """adInfoHRL: steps each option acted; ``None`` for a flat policy."""

    @classmethod
    def from_episode(
        cls,
        episode: TensorDictBase,
        *,
        seed: int,
        observation_scale: Sequence[float],
        action_bound: torch.Tensor,
        gamma: float,
        critic_estimate: float,
    ) -> EpisodeRecord:
        """Args:
            episode: a rollout ``[T]`` of the agent's env, ending at its first ``done``.
            seed: the episode's seed.
            observation_scale: the agent's observation divisors (empty: none).
            action_bound: the action spec's upper bound (a symmetric box).
            gamma: the agent's discount.
            critic_estimate: the agent's ``critic_estimate`` of the episode's first step.
        """
        final = episode[-1]["next", "observation"]
        if observation_scale:
            final = final * torch.as_tensor(observation_scale, dtype=final.dtype)
        actions = episode["action"]
        rewards = episode["next", "reward"].reshape(-1)
        discounts = gamma ** torch.arange(rewards.numel(), dtype=rewards.dtype)
        option_steps = None
        if OPTION_KEY in episode.keys():
            options = episode[OPTION_KEY].reshape(-1)
            num_options = episode[OPTION_LOGITS_KEY].shape[-1]
            option_steps = torch.bincount(options, minlength=num_options).tolist()
        return cls(
            seed=seed,
            outcome=episode_outcome(episode),
            steps=episode.shape[0],
            episode_return=rewards.sum().item(),
            discounted_return=(discounts * rewards).sum().item(),
            critic_estimate=critic_estimate,
            peak_force=episode["next", "max_force"].max().item(),
            final_observation=dict(zip(OBSERVATION_NAMES, final.tolist())),
            action_saturation=(actions.abs() >= SATURATION * action_bound).float().mean().item(),
            option_steps=option_steps,
        )


@torch.no_grad()
def evaluate(
    env: EnvBase, policy: TensorDictModuleBase, *, episodes: int, seed: int, max_steps: int
) -> EvalResult:
    """Run ``episodes`` deterministic episodes of ``policy`` on ``env``, one after another
    from the stream of ``env.set_seed(seed)``."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes} is invalid; allowed: >= 1")
    env.set_seed(seed)
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        rollouts = [env.rollout(max_steps, policy, break_when_any_done=True)
                    for _ in range(episodes)]
    return EvalResult.from_episodes(rollouts)


def episode_seeds(seeds: int | Sequence[int], episodes: int) -> np.ndarray:
    """The per-episode seeds of :func:`evaluate_batched`: ``[episodes]`` for one run's
    ``seed``, ``[N, episodes]`` for N runs' ``seeds``.

    Row ``n`` is ``numpy.random.SeedSequence(seeds[n]).generate_state(episodes)``: 32-bit
    seeds, distinct within a run and unrelated between runs even for consecutive run seeds
    (``seed + e`` would give run 0's episode 1 to run 1 as its episode 0).
    """
    if episodes < 1:
        raise ValueError(f"episodes={episodes} is invalid; allowed: >= 1")
    runs = check_seeds(seeds if np.ndim(seeds) else [seeds], name="seeds")
    if runs.ndim != 1:
        raise ValueError(f"seeds must be one seed per run (1-D), got shape {runs.shape}")
    grid = np.stack([np.random.SeedSequence(int(seed)).generate_state(episodes).astype(np.int64)
                     for seed in runs])
    return grid if np.ndim(seeds) else grid[0]


def evaluate_batched(
    env: EnvBase, policy: TensorDictModuleBase, *, seeds: Sequence[int], max_steps: int
) -> list[EvalResult]:
    """Evaluate N runs at once: ``len(seeds)`` runs x E deterministic episodes, one
    :class:`EvalResult` per run (the episodes of :func:`rollout_batched`)."""
    runs = rollout_batched(env, policy, seeds=seeds, max_steps=max_steps)
    return [EvalResult.from_episodes(episodes) for episodes in runs]


@torch.no_grad()
def rollout_batched(
    env: EnvBase, policy: TensorDictModuleBase, *, seeds: Sequence[int], max_steps: int
) -> list[list[TensorDictBase]]:
    """The evaluation episodes of N runs at once: ``len(seeds)`` runs x E deterministic
    episodes, per run a list of E rollouts ``[T]``, each ending at its first ``done``.

    Args:
        env: a batched env of batch ``[N, E]`` (``make_batched_env(config, randomization=...,
            seeds=episode_seeds(seeds, E))``, plus whatever transforms the policy needs); it
            is re-seeded here, so it can be built once and reused for every evaluation.
        policy: acts on the whole batch: it reads ``observation`` ``[N, E, 12]`` and writes
            ``action`` ``[N, E, 6]`` (a population policy with parameters stacked along N
            maps run n's parameters onto row n).
        seeds: the evaluation seed of each run (row n of the env is run n); episode ``e`` of
            run ``n`` starts from ``episode_seeds(seeds, E)[n, e]``.
        max_steps: step budget per episode.

    Every episode runs until its first ``done`` (or ``max_steps``); a finished episode is no
    longer stepped (TorchRL's ``"_step"`` mask) while the others go on. Run ``n``'s result is
    the one of running its E episodes one by one, each in ``make_env(config, seed=...)`` with
    its episode seed (tested), up to float rounding of a policy whose batched forward rounds
    differently from the unbatched one.
    """
    base = env.base_env if isinstance(env, TransformedEnv) else env
    if not isinstance(base, BatchedPegInHoleEnv) or base.batch_dims != 2:
        raise TypeError(f"evaluate_batched needs a batched env of batch [runs, episodes] "
                        f"(make_batched_env with seeds of shape [N, E]), got "
                        f"{type(base).__name__} with batch {tuple(env.batch_size)}")
    runs, episodes = base.batch_size
    grid = episode_seeds(seeds, episodes)
    if grid.shape[0] != runs:
        raise ValueError(f"seeds has {grid.shape[0]} runs but the env has {runs} rows")
    if max_steps < 1:
        raise ValueError(f"max_steps={max_steps} is invalid; allowed: >= 1")
    base.set_member_seeds(grid)
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        rollout = env.rollout(max_steps, policy, break_when_any_done=False,
                              break_when_all_done=True)
    # Each episode ends at its first done; after it, rollout repeats the last step.
    done = rollout["next", "done"].squeeze(-1)
    lengths = torch.where(done.any(-1), done.int().argmax(-1) + 1, done.shape[-1])
    return [[rollout[n, e, : lengths[n, e]] for e in range(episodes)] for n in range(runs)]
