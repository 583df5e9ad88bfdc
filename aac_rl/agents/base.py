"""What the trainer needs from an agent, whatever its algorithm.

An :class:`Agent` owns its networks, losses, optimisers and target/snapshot updaters. It
collects with ``exploration_policy``, is evaluated through ``policy``, needs
``env_transforms()`` on the envs they run in, sees every collected batch in ``observe``, stores
its ``replay_keys`` in the replay buffer, learns from every replay sample in ``update``, and
checkpoints ``state_dict``; a transfer starts a fresh agent from another's ``networks_of``.

The trainer drives a :class:`PopulationAgent`: the same interface for ``num_members`` runs
trained in lockstep — collected batches ``[N, frames]``, replay samples ``[N, B]``, metrics
``[N]`` — plus what each member needs to be a single run of its own (``member_policy``,
``member_state_dict``). The DDPG / TD3 / AAC agent is one natively; any other :class:`Agent`
trains as a population of one (:class:`~aac_rl.agents.population_of_one.PopulationOfOne`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

import torch
from tensordict import NestedKey, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import Transform


@runtime_checkable
class Agent(Protocol):
    policy: TensorDictModuleBase
    """Deterministic policy used for evaluation (and for transfer to another task)."""

    exploration_policy: TensorDictModuleBase
    """Policy used by the collector: ``policy`` plus exploration noise."""

    @property
    def replay_keys(self) -> list[NestedKey]:
        """The entries ``update`` reads from a replay sample: the trainer stores only these
        (half the sampling cost of storing every entry the env and the collector write)."""

    def env_transforms(self) -> list[Transform]:
        """Transforms the policy needs on its env: the observation scaling its networks were
        built for (``observation_scale``, if any) and, for adInfoHRL, the primer of the option
        and hold counter it carries between steps.
        """

    def observe(self, batch: TensorDictBase) -> TensorDictBase | None:
        """Called with every collected batch, before it enters the replay buffer; returns the
        metrics of any learning it triggered (the trainer logs them under ``train/``).

        Off-policy agents ignore it; adInfoHRL fills its on-policy option buffer here and trains
        its option network when that is due.
        """
        return None

    def update(self, sample: TensorDictBase, *, update_actor: bool = True) -> TensorDictBase:
        """One gradient step on a replay sample; returns detached scalar metrics.

        ``update_actor=False`` steps the critic(s) and the targets only, the policy frozen (a
        re-train's critic warm-up, ``transfer_critic_warmup``)."""

    def critic_estimate(self, transitions: TensorDictBase) -> torch.Tensor:
        """The critic's Q(s, a) of each transition's ``observation`` and ``action`` (the mean
        over twin critics, as ``train/pred_value`` reports it), batch shape kept: the return
        the agent expects, to set beside the one it gets (an overestimating critic shows)."""

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume: networks, optimisers, updaters, counters."""

    def load_state_dict(self, state: dict[str, Any]) -> None: ...

    def networks_of(self, state: dict[str, Any]) -> dict[str, Any]:
        """The trained networks in a ``state_dict`` of this agent's kind, without targets,
        snapshots or optimiser states: what a transfer starts from
        (:mod:`aac_rl.agents.transfer`)."""

    def load_networks(self, networks: dict[str, Any]) -> None:
        """Start this freshly built agent from trained ``networks`` (of ``networks_of``):
        its targets and snapshots become copies of them, all else stays as built."""


@runtime_checkable
class PopulationAgent(Agent, Protocol):
    """An :class:`Agent` of ``num_members`` runs whose inputs and outputs carry a leading run
    dimension: ``observe`` takes ``[N, frames]`` batches, ``update`` ``[N, B]`` samples (each
    row one run's own transitions) and both return metrics of batch ``[N]``; ``policy`` and
    ``exploration_policy`` act on envs of batch ``[N, ...]``."""

    num_members: int

    def member_policy(self, member: int) -> TensorDictModuleBase:
        """The deterministic policy of one run, for an env without a run dimension."""

    def member_state_dict(self, member: int) -> dict[str, Any]:
        """One run's state, in the format of a population of one's ``state_dict``."""

    def load_member_networks(self, networks: Sequence[dict[str, Any]]) -> None:
        """Start each run of this freshly built population from one source's trained
        networks (``networks_of`` a member state), e.g. the ``init_from`` sources."""
