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

from aac_rl.envs import BatchedPegInHoleEnv
from aac_rl.envs.batched import check_seeds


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

    def as_metrics(self, prefix: str = "eval") -> dict[str, float]:
        return {f"{prefix}/{name}": float(value) for name, value in asdict(self).items()}

    @classmethod
    def from_episodes(cls, episodes: Sequence[TensorDictBase]) -> EvalResult:
        """Summarise episodes, each a rollout ``[T]`` that ends at its first ``done`` (or
        where the step budget ran out)."""
        returns = torch.tensor([episode["next", "reward"].sum().item() for episode in episodes])
        finals = [episode[-1]["next"] for episode in episodes]
        successes = [bool(final["success"].item()) for final in finals]
        success_lengths = [episode.shape[0] for episode, ok in zip(episodes, successes) if ok]
        peak_forces = [episode["next", "max_force"].max().item() for episode in episodes]
        return cls(
            episodes=len(episodes),
            success_rate=sum(successes) / len(episodes),
            mean_return=returns.mean().item(),
            std_return=returns.std(unbiased=False).item(),
            mean_steps_to_success=(
                sum(success_lengths) / len(success_lengths) if success_lengths else float("nan")
            ),
            mean_peak_force=sum(peak_forces) / len(episodes),
            unstable_episodes=sum(int(final["unstable"].item()) for final in finals),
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


@torch.no_grad()
def evaluate_batched(
    env: EnvBase, policy: TensorDictModuleBase, *, seeds: Sequence[int], max_steps: int
) -> list[EvalResult]:
    """Evaluate N runs at once: ``len(seeds)`` runs x E deterministic episodes, one
    :class:`EvalResult` per run.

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
    return [EvalResult.from_episodes([rollout[n, e, : lengths[n, e]] for e in range(episodes)])
            for n in range(runs)]
