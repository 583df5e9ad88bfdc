"""The evaluation protocol: deterministic episodes from fixed seeds.

Each evaluation replays the same ``episodes`` start conditions (the env is re-seeded from
``seed`` before every round), so two checkpoints are compared on paired episodes and the
learning curve is not blurred by which hole offsets happened to be drawn. Success rate is the
primary metric; the return is reported too, because the paper's curves show it.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass

import torch
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import EnvBase
from torchrl.envs.utils import ExplorationType, set_exploration_type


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


@torch.no_grad()
def evaluate(
    env: EnvBase, policy: TensorDictModuleBase, *, episodes: int, seed: int, max_steps: int
) -> EvalResult:
    """Run ``episodes`` deterministic episodes of ``policy`` on ``env``."""
    if episodes < 1:
        raise ValueError(f"episodes={episodes} is invalid; allowed: >= 1")
    env.set_seed(seed)
    returns, successes, lengths, peak_forces, unstable = [], [], [], [], 0
    with set_exploration_type(ExplorationType.DETERMINISTIC):
        for _ in range(episodes):
            episode = env.rollout(max_steps, policy, break_when_any_done=True)
            final = episode[-1]["next"]
            returns.append(episode["next", "reward"].sum().item())
            successes.append(bool(final["success"].item()))
            lengths.append(episode.shape[0])
            peak_forces.append(episode["next", "max_force"].max().item())
            unstable += int(final["unstable"].item())
    returns_t = torch.tensor(returns)
    success_lengths = [n for n, ok in zip(lengths, successes) if ok]
    return EvalResult(
        episodes=episodes,
        success_rate=sum(successes) / episodes,
        mean_return=returns_t.mean().item(),
        std_return=returns_t.std(unbiased=False).item(),
        mean_steps_to_success=(
            sum(success_lengths) / len(success_lengths) if success_lengths else float("nan")
        ),
        mean_peak_force=sum(peak_forces) / episodes,
        unstable_episodes=unstable,
    )
