"""What the trainer needs from an agent, whatever its algorithm.

An agent owns its networks, losses, optimisers and target/snapshot updaters, for a population
of ``num_members`` independent runs (one for a single run). The trainer only collects with
``exploration_policy`` on an env of batch ``[N]``, evaluates ``member_policy(n)`` for each run,
appends ``env_transforms()`` to the envs they run in, hands every collected ``[N, frames]``
batch to ``observe``, stores its ``replay_keys`` in the replay buffer and hands every ``[N, B]``
replay sample to ``update``, and checkpoints ``state_dict`` (the population) and
``member_state_dict(n)`` (one run, loadable as a population of one).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any, Protocol, runtime_checkable

from tensordict import NestedKey, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torchrl.envs import Transform


@runtime_checkable
class Agent(Protocol):
    num_members: int
    """N, the runs trained together."""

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
        """Called with every collected ``[N, frames]`` batch, before it enters the replay
        buffer; returns the ``[N]`` metrics of any learning it triggered (the trainer logs
        them under ``train/``).

        Off-policy agents ignore it; adInfoHRL fills its on-policy option buffer here and trains
        its option network when that is due.
        """
        return None

    def update(self, sample: TensorDictBase) -> TensorDictBase:
        """One gradient step of every run on a ``[N, B]`` replay sample; returns detached
        metrics of batch ``[N]`` (one row per run)."""

    def member_policy(self, member: int) -> TensorDictModuleBase:
        """The deterministic policy of one run, for an env without a run dimension."""

    def member_state_dict(self, member: int) -> dict[str, Any]:
        """One run's state, in the format of a population of one's ``state_dict``."""

    def load_member_state_dicts(self, states: Sequence[dict[str, Any]]) -> None:
        """Load one ``member_state_dict`` per run (e.g. the ``init_from`` sources)."""

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume: networks, optimisers, updaters, counters."""

    def load_state_dict(self, state: dict[str, Any]) -> None: ...
