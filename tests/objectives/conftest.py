"""Tiny networks and replay batches shared by the AACLoss / CriticSnapshotUpdater tests."""

from __future__ import annotations

import copy

import pytest
import torch
from tensordict import TensorDict
from torchrl.data import Bounded

from aac_rl.agents import make_actor, make_critic

OBS_DIM, ACTION_DIM, HIDDEN = 3, 2, (16, 16)


@pytest.fixture
def action_spec() -> Bounded:
    return Bounded(-1.0, 1.0, shape=(ACTION_DIM,))


@pytest.fixture
def networks(action_spec):
    """A factory of (actor, [critic, critic]) copies of one seeded initialisation."""
    torch.manual_seed(0)
    actor = make_actor(OBS_DIM, action_spec, HIDDEN)
    critics = [make_critic(OBS_DIM, ACTION_DIM, HIDDEN) for _ in range(2)]

    def copies():
        return copy.deepcopy(actor), [copy.deepcopy(c) for c in critics]

    return copies


@pytest.fixture
def batch(action_spec) -> TensorDict:
    """A replay batch of 8 transitions, the last two of them terminal."""
    generator = torch.Generator().manual_seed(1)
    size = 8
    terminated = torch.zeros(size, 1, dtype=torch.bool)
    terminated[-2:] = True
    return TensorDict(
        {
            "observation": torch.randn(size, OBS_DIM, generator=generator),
            "action": torch.rand(size, ACTION_DIM, generator=generator) * 2 - 1,
            ("next", "observation"): torch.randn(size, OBS_DIM, generator=generator),
            ("next", "reward"): torch.randn(size, 1, generator=generator),
            ("next", "done"): terminated.clone(),
            ("next", "terminated"): terminated,
        },
        [size],
    )
