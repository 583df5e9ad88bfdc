"""Actor-Average-Critic (AAC) loss: TD3 with a target averaged over K frozen critic snapshots.

AAC (paper eq. 11) replaces TD3's target critic with the average of the last K critic
estimates, each one a clipped double-Q of a frozen snapshot at the smoothed target action:

    y = r + γ · (1/K) Σ_k min_i Q_{k,i}(s', μ_target(s') + clip(ε, -c, c))

Everything else — the critic regression, the actor's deterministic policy gradient through
the first critic, target policy smoothing — is TD3's, so :class:`AACLoss` subclasses
:class:`~torchrl.objectives.TD3Loss` and only re-implements :meth:`value_loss`.

The K snapshots live in one stacked parameter TensorDict of batch shape
``[K, num_qvalue_nets]`` (``snapshot_qvalue_network_params``): a set of buffers, so it is part
of ``state_dict``, moves with ``.to(device)`` and is never trained. It is written in place as a
ring by :class:`~aac_rl.objectives.CriticSnapshotUpdater` through :meth:`AACLoss.store_snapshot`
and evaluated in a single vmapped call over its ``K * num_qvalue_nets`` critics.
"""

from __future__ import annotations

from typing import Literal, get_args

import torch
from tensordict import TensorDictBase, TensorDictParams
from tensordict.nn import TensorDictModule, TensorDictModuleBase
from torchrl.data.tensor_specs import TensorSpec
from torchrl.envs.utils import step_mdp
from torchrl.objectives import TD3Loss
from torchrl.objectives.utils import _cache_values, distance_loss

from aac_rl.validation import check_choice, check_int

SnapshotSource = Literal["online", "target"]
SnapshotReduction = Literal["mean_of_min", "min_of_mean"]


class AACLoss(TD3Loss):
    """TD3 loss whose critic target is the average over K frozen critic snapshots.

    A drop-in sibling of :class:`~torchrl.objectives.TD3Loss`: same constructor conventions,
    keys (``_AcceptedKeys``, :meth:`set_keys`), value estimators
    (:meth:`make_value_estimator`) and outputs. Pair it with
    :class:`~aac_rl.objectives.CriticSnapshotUpdater` where TD3 uses
    :class:`~torchrl.objectives.SoftUpdate`.

    Args:
        actor_network (TensorDictModule): the deterministic actor to train.
        qvalue_network (TensorDictModule or list of TensorDictModule): a Q-value network, or
            ``num_qvalue_nets`` of them (stacked; preferred, as each keeps its own
            initialisation — a single module is expanded and re-sampled by TorchRL).

    Keyword Args:
        num_snapshots (int): K, the number of frozen critic snapshots averaged in the target
            (``>= 1``). Defaults to ``5``.
        snapshot_source (str): what a snapshot copies. ``"online"``: the critic being trained,
            as in the paper's text and Averaged-DQN (no target critic is kept at all).
            ``"target"``: the Polyak-averaged target critic, as in the authors' code (the
            updater soft-updates it and snapshots it). Defaults to ``"online"``.
        snapshot_reduction (str): how the ``K x num_qvalue_nets`` values are reduced.
            ``"mean_of_min"``: mean over snapshots of each snapshot's clipped double-Q (paper
            eq. 11 and the authors' code). ``"min_of_mean"``: min over the twin critics of
            their snapshot averages. Defaults to ``"mean_of_min"``.
        action_spec, bounds, num_qvalue_nets, policy_noise, noise_clip, loss_function,
        delay_actor, priority_key, separate_losses, reduction, deactivate_vmap,
        use_prioritized_weights: as in :class:`~torchrl.objectives.TD3Loss`. TD3Loss's
        ``delay_qvalue`` is implied: a target critic exists iff ``snapshot_source="target"``.

    Before K snapshots have been written, every ring slot holds a copy of the critic at
    construction time (the snapshot source then), so the target starts as TD3's with a frozen
    initial critic and the oldest copies are replaced one by one. The authors' code instead
    averages over the shorter list of copies it has; the two differ only during the first
    ``K * snapshot_interval`` updater steps.

    Examples:
        >>> from aac_rl.agents import make_actor, make_critic
        >>> from torchrl.data import Bounded
        >>> from aac_rl.objectives import AACLoss, CriticSnapshotUpdater
        >>> spec = Bounded(-1.0, 1.0, shape=(2,))
        >>> actor = make_actor(3, spec, (32, 32))
        >>> critics = [make_critic(3, 2, (32, 32)) for _ in range(2)]
        >>> loss = AACLoss(actor, critics, action_spec=spec, num_snapshots=3)
        >>> loss.make_value_estimator(gamma=0.99)
        >>> updater = CriticSnapshotUpdater(loss, tau=0.005, snapshot_interval=1)
        >>> loss.snapshot_qvalue_network_params.batch_size
        torch.Size([3, 2])
        >>> _ = loss.select_out_keys("loss_actor", "loss_qvalue")  # as on TD3Loss
        >>> loss.out_keys
        ['loss_actor', 'loss_qvalue']
    """

    # TD3Loss lists its outputs as a plain class attribute, which tensordict turns into the
    # ``out_keys`` property (the setter that ``select_out_keys`` needs) only when the class
    # holding the list is first instantiated: ``TensorDictModuleBase.__new__`` looks at
    # ``cls.__dict__``, not at the bases. A subclass that inherits the list therefore sees a
    # bare list until some TD3Loss has been built in the process. Declaring the property and
    # its backing lists here, at class creation, makes AACLoss (and its subclasses) independent
    # of that history. The outputs are TD3Loss's: the losses, the predicted and target values,
    # the actor's Q value and the (snapshot-averaged) next-state value.
    out_keys = TensorDictModuleBase.out_keys
    _out_keys = _out_keys_apparent = [
        "loss_actor",
        "loss_qvalue",
        "pred_value",
        "state_action_value_actor",
        "next_state_value",
        "target_value",
    ]

    snapshot_qvalue_network_params: TensorDictParams

    def __init__(
        self,
        actor_network: TensorDictModule,
        qvalue_network: TensorDictModule | list[TensorDictModule],
        *,
        num_snapshots: int = 5,
        snapshot_source: SnapshotSource = "online",
        snapshot_reduction: SnapshotReduction = "mean_of_min",
        action_spec: TensorSpec | None = None,
        bounds: tuple[float, float] | None = None,
        num_qvalue_nets: int = 2,
        policy_noise: float = 0.2,
        noise_clip: float = 0.5,
        loss_function: str = "smooth_l1",
        delay_actor: bool = True,
        priority_key: str | None = None,
        separate_losses: bool = False,
        reduction: str | None = None,
        deactivate_vmap: bool = False,
        use_prioritized_weights: str | bool = "auto",
    ) -> None:
        check_int("num_snapshots", num_snapshots, 1)
        check_choice("snapshot_source", snapshot_source, get_args(SnapshotSource))
        check_choice("snapshot_reduction", snapshot_reduction, get_args(SnapshotReduction))
        super().__init__(
            actor_network,
            qvalue_network,
            action_spec=action_spec,
            bounds=bounds,
            num_qvalue_nets=num_qvalue_nets,
            policy_noise=policy_noise,
            noise_clip=noise_clip,
            loss_function=loss_function,
            delay_actor=delay_actor,
            # A target critic exists only to be snapshotted; with online snapshots the
            # ring takes its place entirely.
            delay_qvalue=snapshot_source == "target",
            priority_key=priority_key,
            separate_losses=separate_losses,
            reduction=reduction,
            deactivate_vmap=deactivate_vmap,
            use_prioritized_weights=use_prioritized_weights,
        )
        self.num_snapshots = num_snapshots
        self.snapshot_source = snapshot_source
        self.snapshot_reduction = snapshot_reduction
        # At construction the target critic, if any, is a copy of the online one.
        initial_critic = self.qvalue_network_params.data
        ring = initial_critic.expand(num_snapshots, *initial_critic.batch_size).clone()
        # no_convert keeps the leaves as buffers: checkpointed and moved, never optimised.
        self.snapshot_qvalue_network_params = TensorDictParams(ring, no_convert=True)

    def reset_parameters_recursive(self) -> None:
        """Re-initialises the networks and their targets as TD3Loss does, then the ring.

        Every ring slot is refilled with the re-initialised snapshot source, the state a new
        loss starts from; otherwise the target would still average the old critic.
        """
        super().reset_parameters_recursive()
        # Read from _modules as TD3Loss's reset does: attribute access to a target would warn
        # that no target updater is associated, which is about training, not re-initialising.
        prefix = "target_" if self.snapshot_source == "target" else ""
        source = self._modules[f"{prefix}qvalue_network_params"].data
        ring = self.snapshot_qvalue_network_params
        with torch.no_grad():
            ring.update_(source.expand(ring.batch_size))

    @property
    def snapshot_source_params(self) -> TensorDictBase:
        """The critic parameters a snapshot copies (``[num_qvalue_nets]``-stacked)."""
        if self.snapshot_source == "target":
            return self.target_qvalue_network_params
        return self.qvalue_network_params

    @torch.no_grad()
    def store_snapshot(self, index: int) -> None:
        """Copies the snapshot source into ring slot ``index``, in place."""
        if not 0 <= index < self.num_snapshots:
            raise IndexError(
                f"snapshot index must be in [0, {self.num_snapshots}), got {index}."
            )
        self.snapshot_qvalue_network_params[index].update_(self.snapshot_source_params.data)

    @property
    @_cache_values
    def _cached_flat_snapshot_params(self) -> TensorDictBase:
        # A view of the ring with the K and critic dims merged, so that one vmapped call
        # evaluates every snapshot of every critic. In-place ring writes show through it;
        # LossModule erases the cache when the module is moved or cast.
        return self.snapshot_qvalue_network_params.flatten(0, 1)

    def _snapshot_next_state_value(
        self, tensordict: TensorDictBase, noise: torch.Tensor
    ) -> torch.Tensor:
        """The averaged snapshot value at the smoothed target action, shape ``batch``."""
        next_td_actor = step_mdp(tensordict).select(*self.actor_network.in_keys, strict=False)
        with self.target_actor_network_params.to_module(
            self.actor_network, preserve_module_state=False
        ):
            next_td_actor = self.actor_network(next_td_actor)
        next_action = (next_td_actor.get(self.tensor_keys.action) + noise).clamp(
            self.min_action, self.max_action
        )
        next_td_actor.set(self.tensor_keys.action, next_action)
        num_critics = self.num_snapshots * self.num_qvalue_nets
        next_val_td = next_td_actor.select(*self.qvalue_network.in_keys, strict=False).expand(
            num_critics, *next_td_actor.batch_size
        )
        next_q = (
            self._vmap_qvalue_network00(next_val_td, self._cached_flat_snapshot_params)
            .get(self.tensor_keys.state_action_value)
            .squeeze(-1)
            .unflatten(0, (self.num_snapshots, self.num_qvalue_nets))
        )
        if self.snapshot_reduction == "mean_of_min":
            return next_q.amin(1).mean(0)
        return next_q.mean(0).amin(0)

    def value_loss(self, tensordict: TensorDictBase) -> tuple[torch.Tensor, dict]:
        """TD3's critic regression with the snapshot-averaged target.

        Mirrors :meth:`TD3Loss.value_loss` step for step (same random draws in the same
        order, same metadata); only the next-state value differs. TD3Loss exposes no hook for
        that value, hence the override.
        """
        weights = self._maybe_get_priority_weight(tensordict)
        tensordict = tensordict.clone(False)
        act = tensordict.get(self.tensor_keys.action)
        noise = (torch.randn_like(act) * self.policy_noise).clamp(
            -self.noise_clip, self.noise_clip
        )
        with torch.no_grad():
            next_state_value = self._snapshot_next_state_value(tensordict, noise)
        tensordict.set(
            ("next", self.tensor_keys.state_action_value), next_state_value.unsqueeze(-1)
        )

        qval_td = tensordict.select(*self.qvalue_network.in_keys, strict=False).expand(
            self.num_qvalue_nets, *tensordict.batch_size
        )
        current_qvalue = (
            self._vmap_qvalue_network00(qval_td, self.qvalue_network_params)
            .get(self.tensor_keys.state_action_value)
            .squeeze(-1)
        )
        target_value = self.value_estimator.value_estimate(tensordict).squeeze(-1)
        loss_qval = distance_loss(
            current_qvalue,
            target_value.expand_as(current_qvalue),
            loss_function=self.loss_function,
        ).sum(0)
        metadata = {
            "td_error": (current_qvalue - target_value).pow(2),
            "next_state_value": next_state_value,
            "pred_value": current_qvalue.detach(),
            "target_value": target_value.detach(),
        }
        loss_qval = self._reduce_loss(loss_qval, tensordict=tensordict, weights=weights)
        self._clear_weakrefs(
            tensordict,
            "actor_network_params",
            "qvalue_network_params",
            "target_actor_network_params",
            "target_qvalue_network_params",
            "snapshot_qvalue_network_params",
        )
        return loss_qval, metadata
