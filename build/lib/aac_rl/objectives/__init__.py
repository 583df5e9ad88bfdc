"""TorchRL objectives for Actor-Average-Critic (AAC).

``AACLoss`` is a sibling of :class:`torchrl.objectives.TD3Loss` whose critic target averages K
frozen critic snapshots; ``CriticSnapshotUpdater`` takes the place of
:class:`torchrl.objectives.SoftUpdate` and keeps those snapshots.
"""

from aac_rl.objectives.aac import AACLoss
from aac_rl.objectives.snapshot_updater import CriticSnapshotUpdater

__all__ = ["AACLoss", "CriticSnapshotUpdater"]
