"""The target updater of :class:`~aac_rl.objectives.AACLoss`: Polyak targets plus a snapshot ring.

One :meth:`CriticSnapshotUpdater.step` does what :class:`~torchrl.objectives.SoftUpdate` does
for TD3 — soft-updates every ``target_*_params`` of the loss (the target actor, and the target
critic where the loss snapshots it) — and then, every ``snapshot_interval`` steps, writes the
loss's snapshot source into the next slot of its ring, overwriting the oldest snapshot.

Call it where a TD3 loop calls ``SoftUpdate.step()``: after each delayed actor update. The
interval therefore counts updater steps, i.e. delayed policy updates; with interval 1 the
ring holds the snapshots of the last K policy updates, as in the authors' code. (TorchRL's
``TD3Trainer`` steps its updater after every optimisation step; there it counts critic steps.)
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from torchrl.objectives import SoftUpdate

from aac_rl.objectives.aac import AACLoss
from aac_rl.validation import check_int


class CriticSnapshotUpdater(SoftUpdate):
    """Soft-updates the targets of an :class:`AACLoss` and fills its critic-snapshot ring.

    Args:
        loss_module (AACLoss): the loss whose targets and ring are updated.

    Keyword Args:
        tau (float, optional): Polyak factor of the soft target updates. Exclusive with
            ``eps``; exactly one of the two is required (as in ``SoftUpdate``).
        eps (float, optional): ``1 - tau``.
        snapshot_interval (int): number of :meth:`step` calls between two snapshots
            (``>= 1``); a snapshot is written on every ``snapshot_interval``-th call.
            Defaults to ``1``.

    ``state_dict`` holds the step counter, from which the next ring slot follows; the
    ring itself and the targets are buffers of the loss and are saved with it.
    """

    loss_module: AACLoss

    def __init__(
        self,
        loss_module: AACLoss,
        *,
        tau: float | None = None,
        eps: float | None = None,
        snapshot_interval: int = 1,
    ) -> None:
        if not isinstance(loss_module, AACLoss):
            raise ValueError(
                f"loss_module must be an AACLoss, got {type(loss_module).__name__}."
            )
        check_int("snapshot_interval", snapshot_interval, 1)
        if loss_module.snapshot_source == "online" and not loss_module.delay_actor:
            # SoftUpdate would refuse it too ("no target parameters"); say which fields.
            raise ValueError(
                "an AACLoss with snapshot_source='online' and delay_actor=False keeps no "
                "target network for CriticSnapshotUpdater to soft-update; use "
                "delay_actor=True or snapshot_source='target'."
            )
        super().__init__(loss_module, eps=eps, tau=tau)
        self.snapshot_interval = snapshot_interval
        self.counter = 0

    @property
    def num_snapshots_written(self) -> int:
        """Snapshots written so far; the next one goes to slot ``num_snapshots_written % K``."""
        return self.counter // self.snapshot_interval

    def step(self) -> None:
        """Soft-updates the targets, then writes a snapshot if one is due."""
        super().step()
        self.counter += 1
        if self.counter % self.snapshot_interval == 0:
            slot = (self.num_snapshots_written - 1) % self.loss_module.num_snapshots
            self.loss_module.store_snapshot(slot)

    def state_dict(self) -> dict[str, Any]:
        return {**super().state_dict(), "snapshot_interval": self.snapshot_interval}

    def load_state_dict(self, state_dict: Mapping[str, Any]) -> None:
        if state_dict.get("snapshot_interval", self.snapshot_interval) != self.snapshot_interval:
            raise ValueError(
                "snapshot_interval of the checkpoint "
                f"({state_dict['snapshot_interval']}) differs from this updater's "
                f"({self.snapshot_interval}): the ring would be resumed out of phase."
            )
        super().load_state_dict(state_dict)
