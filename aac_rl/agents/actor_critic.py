"""The DDPG / TD3 / AAC agent: the pieces of :mod:`aac_rl.agents.builders` and one update rule.

All three algorithms share the same loop (Fujimoto et al.'s TD3, with ``policy_delay=1`` for
DDPG): a critic step on every replay sample, and every ``policy_delay`` critic steps an actor
step followed by the target updater — Polyak targets for DDPG and TD3, Polyak targets plus the
critic-snapshot ring for AAC.

An agent is a *population* of N independent runs (N = 1 for a single run): its networks are
stacked along a leading run dimension (:mod:`aac_rl.agents.batched`) inside the same TorchRL
loss modules, a replay sample is ``[N, B]`` (each run's own transitions) and one optimiser
step updates every run. The runs stay independent because every operation is per run: the
losses are computed per element (``reduction="none"``), averaged over each run's batch and
*summed* over runs (a mean would scale each run's gradient by 1/N), Adam and the Polyak
updates are elementwise, and no gradient is clipped across runs.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch
from tensordict import NestedKey, TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase, TensorDictSequential
from torchrl.envs import EnvBase, Transform
from torchrl.modules import AdditiveGaussianModule, ValueOperator
from torchrl.objectives import DDPGLoss, LossModule
from torchrl.objectives.utils import TargetNetUpdater

from aac_rl.agents.batched import (
    MEMBER_PARAM_NDIM,
    member_state,
    run_dim,
    stack_member_states,
    stack_mlps,
)
from aac_rl.agents.builders import (
    env_action_spec,
    make_exploration_module,
    make_loss_module,
    make_networks,
    make_optimizers,
    make_population_networks,
    make_target_updater,
)
from aac_rl.agents.config import ActorCriticConfig
from aac_rl.agents.observation import make_observation_scaling
from aac_rl.agents.transfer import start_from, trained_networks

LossFn = Callable[[TensorDictBase], tuple[torch.Tensor, dict]]


class ActorCriticAgent:
    """An off-policy deterministic actor-critic agent for a population of ``num_members``
    runs (implements :class:`~aac_rl.agents.PopulationAgent`).

    Attributes:
        policy: the deterministic actor of all runs (input ``[N, ...]``; with one run, any
            batch shape); :meth:`member_policy` acts for one run alone.
        exploration_policy: ``policy`` followed by ``exploration_module``.
        loss: the TorchRL loss module; it owns the network, target and snapshot parameters.
        target_updater: ``SoftUpdate`` or ``CriticSnapshotUpdater``.
    """

    def __init__(
        self,
        config: ActorCriticConfig,
        policy: TensorDictSequential,
        exploration_module: AdditiveGaussianModule,
        loss: LossModule,
        target_updater: TargetNetUpdater,
        actor_optimizer: torch.optim.Optimizer,
        critic_optimizer: torch.optim.Optimizer,
        observation_scaling: Sequence[Transform] = (),
        num_members: int = 1,
    ) -> None:
        self.config = config
        self._observation_scaling = list(observation_scaling)
        self.policy = policy
        self.exploration_module = exploration_module
        self.exploration_policy = TensorDictSequential(policy, exploration_module)
        self.loss = loss
        self.target_updater = target_updater
        self.actor_optimizer = actor_optimizer
        self.critic_optimizer = critic_optimizer
        self.num_updates = 0
        self.num_members = num_members
        self._critics_stacked = not isinstance(loss, DDPGLoss)
        # The trained networks (a transfer's source); targets and snapshots copy them.
        critic = "qvalue_network_params" if self._critics_stacked else "value_network_params"
        self._networks = ("actor_network_params", critic)
        # DDPGLoss names its two losses differently from TD3Loss (and AACLoss).
        self._critic_loss: LossFn
        self._actor_loss: LossFn
        if isinstance(loss, DDPGLoss):
            self._critic_loss, self._actor_loss = loss.loss_value, loss.loss_actor
        else:
            self._critic_loss, self._actor_loss = loss.value_loss, loss.actor_loss

    @property
    def replay_keys(self) -> list[NestedKey]:
        """What ``update`` reads from a replay sample: the loss module's ``in_keys``."""
        return list(self.loss.in_keys)

    def env_transforms(self) -> list[Transform]:
        """The observation scaling of ``config.observation_scale`` (none when it is empty):
        the networks were built for the scaled observation. Fresh copies: a transform belongs
        to one env."""
        return [transform.clone() for transform in self._observation_scaling]

    def observe(self, batch: TensorDictBase) -> None:
        """Off-policy: collected data only reaches the agent through the replay buffer."""

    def update(self, sample: TensorDictBase, *, update_actor: bool = True) -> TensorDictBase:
        """One critic step; every ``policy_delay`` calls also an actor step (unless
        ``update_actor`` is false: a critic warm-up) and a target step.

        ``sample`` is ``[N, B]`` (with one run, ``[B]`` too). Returns per-run metrics of batch
        ``[N]``: ``loss_critic``, ``pred_value``, ``target_value`` and, on the steps that
        update the actor, ``loss_actor``.
        """
        self.num_updates += 1
        critic_loss, critic_info = self._critic_loss(sample)
        critic_loss = self._per_run_mean(critic_loss)
        _optimizer_step(self.critic_optimizer, critic_loss.sum())
        pred_value = critic_info["pred_value"].detach()
        if self._critics_stacked:  # [num_critics, N, B]: the mean over the critics, per run
            pred_value = pred_value.mean(0)
        metrics = {
            "loss_critic": critic_loss.detach(),
            "pred_value": self._per_run_mean(pred_value),
            "target_value": self._per_run_mean(critic_info["target_value"].detach()),
        }
        if self.num_updates % self.config.policy_delay == 0:
            if update_actor:
                actor_loss = self._per_run_mean(self._actor_loss(sample)[0])
                _optimizer_step(self.actor_optimizer, actor_loss.sum())
                metrics["loss_actor"] = actor_loss.detach()
            self.target_updater.step()
        return TensorDict(metrics, batch_size=[self.num_members])

    @torch.no_grad()
    def critic_estimate(self, transitions: TensorDictBase) -> torch.Tensor:
        """Q(s, a) of each transition's observation and action by the online critic(s), the
        mean over TD3's twins as ``train/pred_value`` reports it: ``[N, *]`` for
        ``transitions`` ``[N, *]`` (with one run, any batch), on the critics' device."""
        critic = self.loss.qvalue_network if self._critics_stacked else self.loss.value_network
        params = getattr(self.loss, self._networks[1])
        if not self._critics_stacked:
            params = params.unsqueeze(0)
        device = next(self.loss.parameters()).device
        inputs = transitions.select(*critic.in_keys).to(device)
        values = []
        for critic_params in params.unbind(0):
            with critic_params.to_module(critic):
                values.append(critic(inputs.copy()).get(critic.out_keys[0]).squeeze(-1))
        return torch.stack(values).mean(0)

    def _per_run_mean(self, value: torch.Tensor) -> torch.Tensor:
        """``[N, B]`` (or, with one run, ``[B]``) per-sample values -> ``[N]`` batch means."""
        return value.reshape(self.num_members, -1).mean(-1)

    def member_policy(self, member: int) -> TensorDictModuleBase:
        """The deterministic policy of run ``member`` alone, for an env without a run
        dimension (evaluation of one member); it reads the live, trained weights."""
        if not 0 <= member < self.num_members:
            raise IndexError(f"member {member} of a population of {self.num_members}")
        on_cpu = all(p.device.type == "cpu" for p in self.policy.parameters())
        if self.num_members == 1 and on_cpu:
            return self.policy
        return MemberPolicy(self.policy, member)

    def member_state_dict(self, member: int) -> dict[str, Any]:
        """Run ``member``'s state: a population of one's :meth:`state_dict`, which a single
        run (or ``init_from``) loads as it is."""
        return member_state(self.state_dict(), member)

    def networks_of(self, state: dict[str, Any]) -> dict[str, Any]:
        """The trained networks (actor, critics) in a :meth:`state_dict` or member state:
        what a transfer starts from (:mod:`aac_rl.agents.transfer`)."""
        return trained_networks(state, self._networks)

    def load_networks(self, networks: dict[str, Any]) -> None:
        """Start this freshly built agent from trained ``networks`` (of :meth:`networks_of`):
        targets and snapshots become copies of them; optimisers and counters stay fresh."""
        self.load_state_dict(start_from(self.state_dict(), networks, self._networks))

    def load_member_networks(self, networks: Sequence[dict[str, Any]]) -> None:
        """Start each run from one source's trained networks (one member's each)."""
        if len(networks) != self.num_members:
            raise ValueError(f"{len(networks)} sources for {self.num_members} runs")
        self.load_networks(networks[0] if len(networks) == 1 else stack_member_states(networks))

    def state_dict(self) -> dict[str, Any]:
        """Networks, targets, AAC's snapshot ring (all in ``loss``), optimisers, updater,
        exploration buffers and the update counter that phases the policy delay."""
        return {
            "loss": self.loss.state_dict(),
            "actor_optimizer": self.actor_optimizer.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
            "target_updater": self.target_updater.state_dict(),
            "exploration": self.exploration_module.state_dict(),
            "num_updates": self.num_updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        self.loss.load_state_dict(state["loss"])
        self.actor_optimizer.load_state_dict(state["actor_optimizer"])
        self.critic_optimizer.load_state_dict(state["critic_optimizer"])
        self.target_updater.load_state_dict(state["target_updater"])
        self.exploration_module.load_state_dict(state["exploration"])
        self.num_updates = state["num_updates"]


class MemberPolicy(TensorDictModuleBase):
    """One run of a population's policy, acting on inputs without the run dimension.

    It calls the population's policy with that run's slice of the stacked weights (views, so
    it always acts with the current weights) swapped in by ``TensorDict.to_module``. Inputs
    move to the policy's device and the outputs back to the input's (envs step on the CPU
    while a GPU learns).
    """

    def __init__(self, policy: TensorDictModuleBase, member: int) -> None:
        super().__init__()
        self.policy = policy
        self.member = member
        self.in_keys = list(policy.in_keys)
        self.out_keys = list(policy.out_keys)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        params = TensorDict.from_module(self.policy)
        sliced = params.apply(
            lambda p: p.narrow(run_dim(p), self.member, 1) if _is_stacked_param(p) else p
        )
        device = next(self.policy.parameters()).device
        with sliced.to_module(self.policy):
            out = self.policy(tensordict.select(*self.in_keys).unsqueeze(0).to(device))
        out = out.squeeze(0).select(*self.out_keys)
        return tensordict.update(out.to(tensordict.device) if tensordict.device else out)


def _is_stacked_param(value: torch.Tensor) -> bool:
    return value.ndim >= MEMBER_PARAM_NDIM


def _optimizer_step(optimizer: torch.optim.Optimizer, loss: torch.Tensor) -> None:
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    optimizer.step()


def make_actor_critic_agent(
    config: ActorCriticConfig,
    env: EnvBase,
    device: str | torch.device = "cpu",
    *,
    seeds: Sequence[int] | None = None,
) -> ActorCriticAgent:
    """Build a DDPG, TD3 or AAC agent for ``env``'s (one member's) specs.

    ``seeds``: one per run of the population, each run's networks initialised under its seed
    as a single run of that seed would be; ``None``: one run, initialised from the global
    generator as it stands.
    """
    action_spec = env_action_spec(env).to(device)
    # a scale that does not fit the env fails here, before any network is built
    observation_scaling = make_observation_scaling(
        config.observation_scale, env.observation_spec_unbatched, config.observation_key
    )
    if seeds is None:
        actor, critics = make_networks(config, env)
        actor[0].module = stack_mlps([actor[0].module])
        critics = [
            ValueOperator(stack_mlps([critic.module]), in_keys=critic.in_keys)
            for critic in critics
        ]
    else:
        actor, critics = make_population_networks(config, env, seeds)
    actor = actor.to(device)
    critics = [critic.to(device) for critic in critics]
    loss = make_loss_module(config, actor, critics, action_spec).to(device)
    loss.reduction = "none"  # per run; the agent sums the runs' batch means
    actor_optimizer, critic_optimizer = make_optimizers(config, loss)
    return ActorCriticAgent(
        config,
        policy=actor,
        exploration_module=make_exploration_module(config, action_spec),
        loss=loss,
        target_updater=make_target_updater(config, loss),
        actor_optimizer=actor_optimizer,
        critic_optimizer=critic_optimizer,
        observation_scaling=observation_scaling,
        num_members=1 if seeds is None else len(seeds),
    )
