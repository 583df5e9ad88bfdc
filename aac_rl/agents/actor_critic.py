"""The DDPG / TD3 / AAC agent: the pieces of :mod:`aac_rl.agents.builders` and one update rule.

All three algorithms share the same loop (Fujimoto et al.'s TD3, with ``policy_delay=1`` for
DDPG): a critic step on every replay sample, and every ``policy_delay`` critic steps an actor
step followed by the target updater — Polyak targets for DDPG and TD3, Polyak targets plus the
critic-snapshot ring for AAC.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import torch
from tensordict import NestedKey, TensorDict, TensorDictBase
from tensordict.nn import TensorDictSequential
from torchrl.envs import EnvBase, Transform
from torchrl.modules import AdditiveGaussianModule
from torchrl.objectives import DDPGLoss, LossModule
from torchrl.objectives.utils import TargetNetUpdater

from aac_rl.agents.builders import (
    env_action_spec,
    make_exploration_module,
    make_loss_module,
    make_networks,
    make_optimizers,
    make_target_updater,
)
from aac_rl.agents.config import ActorCriticConfig
from aac_rl.agents.observation import make_observation_scaling

LossFn = Callable[[TensorDictBase], tuple[torch.Tensor, dict]]


class ActorCriticAgent:
    """An off-policy deterministic actor-critic agent (implements :class:`~aac_rl.agents.Agent`).

    Attributes:
        policy: the deterministic actor (evaluation, transfer).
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

    def update(self, sample: TensorDictBase) -> TensorDictBase:
        """One critic step; every ``policy_delay`` calls also an actor step and a target step.

        Returns scalar metrics: ``loss_critic``, ``pred_value``, ``target_value`` and, on the
        steps that update the actor, ``loss_actor``.
        """
        self.num_updates += 1
        critic_loss, critic_info = self._critic_loss(sample)
        _optimizer_step(self.critic_optimizer, critic_loss)
        metrics = {
            "loss_critic": critic_loss.detach(),
            "pred_value": critic_info["pred_value"].detach().mean(),
            "target_value": critic_info["target_value"].detach().mean(),
        }
        if self.num_updates % self.config.policy_delay == 0:
            actor_loss, _ = self._actor_loss(sample)
            _optimizer_step(self.actor_optimizer, actor_loss)
            self.target_updater.step()
            metrics["loss_actor"] = actor_loss.detach()
        return TensorDict(metrics)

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


def _optimizer_step(optimizer: torch.optim.Optimizer, loss: torch.Tensor) -> None:
    optimizer.zero_grad(set_to_none=True)
    loss.backward()
    optimizer.step()


def make_actor_critic_agent(
    config: ActorCriticConfig, env: EnvBase, device: str | torch.device = "cpu"
) -> ActorCriticAgent:
    """Build a DDPG, TD3 or AAC agent for ``env``'s specs from one algorithm description."""
    action_spec = env_action_spec(env).to(device)
    # a scale that does not fit the env fails here, before any network is built
    observation_scaling = make_observation_scaling(
        config.observation_scale, env.observation_spec_unbatched, config.observation_key
    )
    actor, critics = make_networks(config, env)
    actor = actor.to(device)
    critics = [critic.to(device) for critic in critics]
    loss = make_loss_module(config, actor, critics, action_spec).to(device)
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
    )
