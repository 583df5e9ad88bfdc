"""Small builders from an :class:`ActorCriticConfig` to TorchRL objects.

In the spirit of TorchRL's ``sota-implementations/td3/utils.py``: one function per piece —
networks, exploration policy, loss, target updater, optimisers — so that the agent, the
trainer and the HRL package can each take only the pieces they need.

DDPG and TD3 are TorchRL's own ``DDPGLoss`` / ``TD3Loss`` with ``SoftUpdate``; AAC is
:class:`~aac_rl.objectives.AACLoss` with :class:`~aac_rl.objectives.CriticSnapshotUpdater`.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence

import torch
from tensordict import TensorDictBase
from tensordict.nn import TensorDictModule, TensorDictModuleBase, TensorDictSequential
from torchrl.data import Bounded, Composite
from torchrl.envs import EnvBase
from torchrl.modules import AdditiveGaussianModule, ValueOperator
from torchrl.objectives import DDPGLoss, LossModule, SoftUpdate, TD3Loss
from torchrl.objectives.utils import TargetNetUpdater

from aac_rl.agents.batched import stack_mlps
from aac_rl.agents.config import ActorCriticConfig
from aac_rl.agents.networks import make_actor, make_critic
from aac_rl.objectives import AACLoss, CriticSnapshotUpdater


def env_action_spec(env: EnvBase) -> Bounded:
    """The (unbatched) bounded action spec the actor squashes onto."""
    spec = env.action_spec_unbatched
    if not isinstance(spec, Bounded):
        raise ValueError(
            f"DDPG/TD3/AAC need a Bounded action spec, got {type(spec).__name__}: {spec}"
        )
    return spec


def _feature_width(observation_spec: Composite, key: str) -> int:
    if key not in observation_spec.keys(True, True):
        raise ValueError(
            f"the env has no observation entry {key!r}; it has "
            f"{sorted(map(str, observation_spec.keys(True, True)))}"
        )
    return observation_spec[key].shape[-1]


def make_networks(
    config: ActorCriticConfig, env: EnvBase
) -> tuple[TensorDictSequential, list[ValueOperator]]:
    """The actor and the critics (one for DDPG, twins for TD3 and AAC), sized from ``env``.

    Each critic is built separately so that each keeps its own initialisation (TorchRL
    re-samples the parameters of a single critic expanded ``num_qvalue_nets`` times).
    """
    observation_spec = env.observation_spec_unbatched
    observation_dim = _feature_width(observation_spec, config.observation_key)
    extra_inputs = {key: _feature_width(observation_spec, key) for key in config.critic_inputs}
    action_spec = env_action_spec(env)
    actor = make_actor(
        observation_dim,
        action_spec,
        config.hidden_sizes,
        observation_key=config.observation_key,
        last_layer_init=config.actor_last_layer_init,
    )
    num_critics = 1 if config.algo == "ddpg" else 2
    critics = [
        make_critic(
            observation_dim,
            action_spec.shape[-1],
            config.hidden_sizes,
            observation_key=config.observation_key,
            extra_inputs=extra_inputs,
        )
        for _ in range(num_critics)
    ]
    return actor, critics


def make_population_networks(
    config: ActorCriticConfig, env: EnvBase, seeds: Sequence[int]
) -> tuple[TensorDictSequential, list[ValueOperator]]:
    """:func:`make_networks` for a population: member ``n`` is built under ``seeds[n]``
    (``torch.manual_seed``), exactly as a single run of that seed builds its networks, and the
    members are stacked along a leading run dimension (:mod:`aac_rl.agents.batched`).

    Leaves the global generator where the last member's build left it; for one member,
    where a single run's build leaves it.
    """
    members = []
    for seed in seeds:
        torch.manual_seed(seed)
        members.append(make_networks(config, env))
    actor = members[0][0]
    actor[0].module = stack_mlps([member_actor[0].module for member_actor, _ in members])
    critics = [
        ValueOperator(
            stack_mlps([member_critics[i].module for _, member_critics in members]),
            in_keys=critic.in_keys,
        )
        for i, critic in enumerate(members[0][1])
    ]
    return actor, critics


def make_exploration_module(
    config: ActorCriticConfig, action_spec: Bounded
) -> AdditiveGaussianModule:
    """Constant Gaussian action noise of std ``exploration_noise``, projected onto the bounds.

    sigma is fixed at 1 and the noise scale carried by ``std``, so no annealing ``step`` is
    needed (TD3's and the paper's exploration is not annealed).
    """
    return AdditiveGaussianModule(
        spec=action_spec,
        sigma_init=1.0,
        sigma_end=1.0,
        mean=0.0,
        std=config.exploration_noise,
        device=action_spec.device,
    )


class CarryKeys(TensorDictModuleBase):
    """Declares ``keys`` as inputs and outputs and leaves them untouched.

    TD3Loss (and so AACLoss) feeds its critics with what the *actor* reads plus the action:
    it selects ``actor_network.in_keys`` before evaluating the critic on the actor's action.
    A critic-only input such as ``dr_params`` would be dropped there, so the loss is given the
    actor followed by this module; the policy itself stays the bare actor and never needs
    ``dr_params`` at run time.
    """

    def __init__(self, keys: Sequence[str]) -> None:
        super().__init__()
        self.in_keys = list(keys)
        self.out_keys = list(keys)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        return tensordict


def make_loss_module(
    config: ActorCriticConfig,
    actor: TensorDictModule,
    critics: list[ValueOperator],
    action_spec: Bounded,
) -> LossModule:
    """``DDPGLoss``, ``TD3Loss`` or ``AACLoss``, with a TD(0) value estimator of ``gamma``.

    The loss shares the actor's and critics' parameters: training it trains ``actor``.
    """
    if config.critic_inputs:
        actor = TensorDictSequential(actor, CarryKeys(config.critic_inputs))
    if config.algo == "ddpg":
        (critic,) = critics
        loss: LossModule = DDPGLoss(
            actor,
            critic,
            loss_function=config.loss_function,
            delay_actor=True,
            delay_value=True,
        )
    else:
        td3_kwargs = dict(
            action_spec=action_spec,
            num_qvalue_nets=len(critics),
            policy_noise=config.policy_noise,
            noise_clip=config.noise_clip,
            loss_function=config.loss_function,
            deactivate_vmap=config.deactivate_vmap,
        )
        if config.algo == "td3":
            loss = TD3Loss(actor, critics, **td3_kwargs)
        else:
            loss = AACLoss(
                actor,
                critics,
                num_snapshots=config.num_snapshots,
                snapshot_source=config.snapshot_source,
                snapshot_reduction=config.snapshot_reduction,
                **td3_kwargs,
            )
    loss.make_value_estimator(gamma=config.gamma)
    return loss


def make_target_updater(config: ActorCriticConfig, loss: LossModule) -> TargetNetUpdater:
    """``SoftUpdate`` for DDPG and TD3; ``CriticSnapshotUpdater`` for AAC."""
    if isinstance(loss, AACLoss):
        return CriticSnapshotUpdater(
            loss, tau=config.tau, snapshot_interval=config.snapshot_interval
        )
    return SoftUpdate(loss, tau=config.tau)


def critic_params(loss: LossModule) -> list[torch.nn.Parameter]:
    """The trainable critic parameters (``value_network`` in DDPGLoss, ``qvalue_network``
    in TD3Loss and AACLoss)."""
    params = loss.value_network_params if isinstance(loss, DDPGLoss) else loss.qvalue_network_params
    return list(params.values(True, True))


def make_adam(params: Iterable[torch.nn.Parameter], lr: float) -> torch.optim.Adam:
    """Adam, as in the paper's code, with its fused kernel: on CPU the default per-tensor loop
    costs 4x more per step (0.84 vs 0.21 ms for twin 400-300 critics, measured), about 6% of
    a whole TD3 update."""
    return torch.optim.Adam(params, lr=lr, fused=True)


def make_optimizers(
    config: ActorCriticConfig, loss: LossModule
) -> tuple[torch.optim.Adam, torch.optim.Adam]:
    """Adam for the actor and for the critic(s)."""
    actor_params = list(loss.actor_network_params.values(True, True))
    return (
        make_adam(actor_params, config.actor_lr),
        make_adam(critic_params(loss), config.critic_lr),
    )
