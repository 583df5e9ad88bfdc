"""The algorithm description of the DDPG, TD3 and AAC agents.

One typed dataclass is the single source of truth for the Hydra ``algo`` group, the trainer,
the builders and the tests. It validates itself on construction, so a bad value fails before
any network is built or any frame collected.

Defaults are the authors' public code: batch 200, learning rates 1e-3, tau 0.005,
exploration noise 0.1, target-policy noise 0.2 clipped at 0.2 (TD3's original clips at 0.5),
1000 random frames; AAC uses TD3's hyperparameters. For AAC the defaults follow the paper's
text (eq. 11: snapshots of the online critic, one per delayed policy update, each snapshot's
clipped double-Q averaged); :meth:`ActorCriticConfig.aac_authors_code` gives the variant the
authors' code actually runs (snapshots of the soft target critic).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass
from typing import Any, ClassVar, Literal, get_args

from aac_rl.objectives.aac import SnapshotReduction, SnapshotSource
from aac_rl.validation import (
    check_choice,
    check_int,
    check_layer_sizes,
    check_range,
    check_scales,
    from_mapping,
)

Algo = Literal["ddpg", "td3", "aac"]
LossFunction = Literal["l2", "l1", "smooth_l1"]

_CHOICES: dict[str, tuple[str, ...]] = {
    "algo": get_args(Algo),
    "loss_function": get_args(LossFunction),
    "snapshot_source": get_args(SnapshotSource),
    "snapshot_reduction": get_args(SnapshotReduction),
}
_MIN_INT: dict[str, int] = {
    "batch_size": 1,
    "init_random_frames": 0,
    "policy_delay": 1,
    "num_snapshots": 1,
    "snapshot_interval": 1,
}
_DEFAULT_POLICY_DELAY: dict[str, int] = {"ddpg": 1, "td3": 2, "aac": 2}


@dataclass
class ActorCriticConfig:
    """Hyperparameters of one DDPG / TD3 / AAC agent."""

    trains_populations: ClassVar[bool] = True
    """Many seeds of it train as one population (networks stacked along a run dimension)."""

    algo: Algo
    """``"ddpg"`` (TorchRL's DDPGLoss), ``"td3"`` (TD3Loss) or ``"aac"`` (AACLoss)."""

    hidden_sizes: tuple[int, ...] = (400, 300)
    """Hidden widths of the actor and of each critic."""
    actor_lr: float = 1e-3
    critic_lr: float = 1e-3
    gamma: float = 0.99
    tau: float = 0.005
    """Polyak rate of the target networks (and, for AAC, of the target critic if snapshotted)."""
    batch_size: int = 200
    """Replay minibatch of one update (the trainer samples it)."""
    init_random_frames: int = 1000
    """Frames collected with uniformly random actions before the policy acts (the trainer's)."""
    exploration_noise: float = 0.1
    """Std of the Gaussian added to the policy's action while collecting, in action units."""
    policy_noise: float = 0.2
    """Std of TD3/AAC's target-policy smoothing noise, in action units."""
    noise_clip: float = 0.2
    """Clip of the smoothing noise (the paper's code; TD3's original uses 0.5)."""
    policy_delay: int | None = None
    """Critic steps per actor + target step. ``None``: 1 for DDPG, 2 for TD3 and AAC."""
    loss_function: LossFunction = "l2"
    """Critic regression loss; ``"l2"`` is the squared TD error of the paper's eq. (10)."""

    num_snapshots: int = 5
    """AAC only: K, the frozen critic snapshots averaged in the target (paper: 2, 3, 5, 10)."""
    snapshot_source: SnapshotSource = "online"
    """AAC only: snapshot the ``"online"`` critic (paper text) or the soft ``"target"`` critic
    (authors' code)."""
    snapshot_interval: int = 1
    """AAC only: delayed policy updates between two snapshots."""
    snapshot_reduction: SnapshotReduction = "mean_of_min"
    """AAC only: ``"mean_of_min"`` (paper eq. 11, authors' code) or ``"min_of_mean"``."""

    deactivate_vmap: bool = False
    """TD3/AAC: evaluate the stacked critics in a Python loop instead of one vmapped call
    (TorchRL's ``deactivate_vmap``). Measured faster on 2 CPU cores at 256-unit critics
    (docs/objectives.md, Speed); keep vmap on accelerators."""

    critic_inputs: tuple[str, ...] = ()
    """Extra critic input keys (e.g. ``"dr_params"``) for a privileged critic; their widths are
    read from the env's observation spec. The actor never sees them."""
    observation_key: str = "observation"
    """The policy's (and critic's) observation entry."""
    observation_scale: tuple[float, ...] = ()
    """Fixed per-entry divisors of the observation before any network sees it (TorchRL's
    ``ObservationNorm`` on the agent's envs, :mod:`aac_rl.agents.observation`); empty: the
    env's units as they are."""
    actor_last_layer_init: float | None = None
    """Draw the actor's output layer from U(-w, w) (DDPG: 3e-3) so the untrained policy acts
    near 0; ``0`` makes it exactly 0 — in the residual action modes, the PD controller alone.
    ``None``: PyTorch's default."""

    def __post_init__(self) -> None:
        for name, choices in _CHOICES.items():
            check_choice(name, getattr(self, name), choices)
        if self.policy_delay is None:
            self.policy_delay = _DEFAULT_POLICY_DELAY[self.algo]
        for name, minimum in _MIN_INT.items():
            check_int(name, getattr(self, name), minimum)
        self.hidden_sizes = tuple(self.hidden_sizes)
        check_layer_sizes("hidden_sizes", self.hidden_sizes)
        check_choice("deactivate_vmap", self.deactivate_vmap, (False, True))
        self.critic_inputs = tuple(self.critic_inputs)
        if not all(isinstance(key, str) and key for key in self.critic_inputs):
            raise ValueError(
                f"critic_inputs={self.critic_inputs!r} is invalid; allowed: non-empty key names"
            )
        self.observation_scale = tuple(self.observation_scale)
        check_scales("observation_scale", self.observation_scale)
        if self.actor_last_layer_init is not None:
            check_range("actor_last_layer_init", self.actor_last_layer_init, 0.0, 1.0)
        check_range("actor_lr", self.actor_lr, 0.0, low_open=True)
        check_range("critic_lr", self.critic_lr, 0.0, low_open=True)
        check_range("gamma", self.gamma, 0.0, 1.0)
        check_range("tau", self.tau, 0.0, 1.0, low_open=True)
        for name in ("exploration_noise", "policy_noise", "noise_clip"):
            check_range(name, getattr(self, name), 0.0)

    @property
    def replay_sample_size(self) -> int:
        """Rows of one replay sample handed to ``update`` (the trainer's interface shared with
        :class:`~aac_rl.hrl.AdInfoHRLConfig`, which may draw a separate policy minibatch)."""
        return self.batch_size

    @property
    def first_update_frame(self) -> int:
        """Frames collected before learning starts: the end of the random phase."""
        return self.init_random_frames

    @classmethod
    def aac_authors_code(cls, **overrides: Any) -> ActorCriticConfig:
        """AAC as the authors' code runs it: after each delayed policy update, a copy of the
        soft-updated target critic joins the last K; the target averages their clipped
        double-Q values. Any field can still be overridden (e.g. ``num_snapshots=10``)."""
        settings = dict(
            algo="aac",
            snapshot_source="target",
            snapshot_interval=1,
            snapshot_reduction="mean_of_min",
        )
        return cls(**{**settings, **overrides})

    @classmethod
    def from_dict(cls, mapping: Mapping[str, Any]) -> ActorCriticConfig:
        """Build from a plain mapping (e.g. the Hydra ``algo`` group); unknown keys are an error."""
        return from_mapping(cls, mapping)

    def to_dict(self) -> dict[str, Any]:
        """The fields as a plain dict (round-trips through :meth:`from_dict`)."""
        return {f.name: getattr(self, f.name) for f in dataclasses.fields(self)}

