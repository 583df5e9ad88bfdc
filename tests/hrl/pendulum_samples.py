"""Replay samples of Pendulum-sized transitions (3-D observation, 1-D action in [-2, 2]), the
input of the adInfoHRL loss and agent tests."""

import torch
from tensordict import TensorDict


def pendulum_sample(rows: int = 32, terminated: bool = False) -> TensorDict:
    """``rows`` random transitions, all terminal or none."""
    return TensorDict(
        {
            "observation": torch.randn(rows, 3),
            "action": torch.rand(rows, 1) * 4 - 2,
            "next": {
                "observation": torch.randn(rows, 3),
                "reward": torch.randn(rows, 1),
                "done": torch.full((rows, 1), terminated),
                "terminated": torch.full((rows, 1), terminated),
            },
        },
        batch_size=[rows],
    )
