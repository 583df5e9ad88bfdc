"""What the trainer needs from an agent, whatever its algorithm.

An agent owns its networks, losses, optimisers and target/snapshot updaters. The trainer only
collects with ``exploration_policy``, evaluates ``policy``, appends ``env_transforms()`` to the
envs they run in, hands every collected batch to ``observe``, stores its ``replay_keys`` in the
replay buffer and hands every replay sample to ``update``, and checkpoints ``state_dict``.
"""

from __future__ import annotations

from typing import Any, Protocol, runtime_checkable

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

    def update(self, sample: TensorDictBase) -> TensorDictBase:
        """One gradient step on a replay sample; returns detached scalar metrics."""

    def state_dict(self) -> dict[str, Any]:
        """Everything needed to resume: networks, optimisers, updaters, counters."""

    def load_state_dict(self, state: dict[str, Any]) -> None: ...
