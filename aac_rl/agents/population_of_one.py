"""An agent without a run dimension, seen by the population trainer as a population of one.

adInfoHRL's composite option actor (per-option heads vmapped inside one module, an option and
hold counter carried between steps, an on-policy option buffer) is not stacked over runs; it
trains one seed per process. This adapter gives it the population interface: the run
dimension of size 1 is dropped on the way in (``[1, frames]`` batches, ``[1, B]`` samples) and
added to the metrics on the way out, and its own checkpoint format is the member format.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from tensordict import NestedKey, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import Transform

from aac_rl.agents.base import Agent


class PopulationOfOne:
    """Implements :class:`~aac_rl.agents.PopulationAgent` for N = 1 around an
    :class:`~aac_rl.agents.Agent`."""

    num_members = 1

    def __init__(self, agent: Agent) -> None:
        self.agent = agent
        self.policy: TensorDictModuleBase = agent.policy
        self.exploration_policy: TensorDictModuleBase = agent.exploration_policy

    @property
    def replay_keys(self) -> list[NestedKey]:
        return self.agent.replay_keys

    def env_transforms(self) -> list[Transform]:
        return self.agent.env_transforms()

    def observe(self, batch: TensorDictBase) -> TensorDictBase | None:
        metrics = self.agent.observe(batch.reshape(-1))
        return None if metrics is None else metrics.unsqueeze(0)

    def update(self, sample: TensorDictBase, *, update_actor: bool = True) -> TensorDictBase:
        return self.agent.update(sample.squeeze(0), update_actor=update_actor).unsqueeze(0)

    def critic_estimate(self, transitions: TensorDictBase) -> torch.Tensor:
        return self.agent.critic_estimate(transitions.squeeze(0)).unsqueeze(0)

    def member_policy(self, member: int) -> TensorDictModuleBase:
        self._check(member)
        return self.agent.policy

    def state_dict(self) -> dict[str, Any]:
        return self.agent.state_dict()

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.agent.load_state_dict(state)

    def member_state_dict(self, member: int) -> dict[str, Any]:
        self._check(member)
        return self.agent.state_dict()

    def networks_of(self, state: dict[str, Any]) -> dict[str, Any]:
        return self.agent.networks_of(state)

    def load_networks(self, networks: dict[str, Any]) -> None:
        self.agent.load_networks(networks)

    def load_member_networks(self, networks: Sequence[dict[str, Any]]) -> None:
        if len(networks) != 1:
            raise ValueError(f"{len(networks)} sources for a population of one")
        self.agent.load_networks(networks[0])

    @staticmethod
    def _check(member: int) -> None:
        if member != 0:
            raise IndexError(f"member {member} of a population of one")
