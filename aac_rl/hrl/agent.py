"""The adInfoHRL agent: networks, losses, optimisers, target updater and the three schedules.

Schedules (the paper and its official code, docs/hrl.md):

* every replay sample: one critic step (:meth:`AdInfoHRLAgent.update`);
* every ``policy_delay`` critic steps: one option-policy step, on the critic's sample or on a
  separate one of ``policy_batch_size`` rows, and a soft update of the target heads and critics;
* every ``option_update_every`` collected frames (:meth:`AdInfoHRLAgent.observe`), and once at
  ``learning_starts`` if that is set: ``option_update_iters`` option-network steps on the
  on-policy buffer of the frames collected since the last one, then the buffer is cleared.

The behaviour density that weights the option-network loss is the gating probability of the
acting option (at its selection step) times the Gaussian exploration density of the action;
frames collected before ``init_random_frames`` (uniform random actions) get density 1, as in
the official code. The advantages of the on-policy buffer are computed once per option-network
training, not once per iteration as the official code does: the target networks do not change
during that training, so only the draw of the target smoothing noise and next option differs.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import torch
from tensordict import NestedKey, TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase, TensorDictSequential
from torch import nn
from torch.distributions import Normal
from torchrl.data import Bounded, LazyTensorStorage, ReplayBuffer
from torchrl.envs import EnvBase, Transform
from torchrl.modules import AdditiveGaussianModule
from torchrl.objectives import SoftUpdate

from aac_rl.agents.builders import make_adam
from aac_rl.agents.networks import make_actor, make_critic
from aac_rl.agents.observation import make_observation_scaling
from aac_rl.agents.transfer import start_from, trained_networks
from aac_rl.hrl.config import AdInfoHRLConfig
from aac_rl.hrl.loss import AdInfoHRLLoss
from aac_rl.hrl.option_actor import (
    OPTION_ACTION_KEY,
    OPTION_KEY,
    OPTION_LOGITS_KEY,
    OptionActor,
)
from aac_rl.hrl.option_network import OptionNetwork

OBSERVATION_KEY = "observation"
ACTION_KEY = "action"


_NETWORKS = ("actor_network_params", "qvalue_network_params", "option_network")
"""The loss's trained networks; its target actor and critics copy the first two."""

_ACTING_TARGETS = ("target_actor_network_params", "target_qvalue_network_params")
"""The targets the policy acts through: the gating scores each option by the target critic's
Q1 of the target head's action, so they are part of the trained policy."""


class AdInfoHRLAgent:
    """Implements :class:`aac_rl.agents.base.Agent`; build it with :func:`make_adinfohrl_agent`."""

    policy: TensorDictModuleBase
    exploration_policy: TensorDictModuleBase

    def __init__(
        self,
        config: AdInfoHRLConfig,
        loss: AdInfoHRLLoss,
        action_spec: Bounded,
        device: torch.device,
        observation_scaling: Sequence[Transform] = (),
    ) -> None:
        self.config = config
        self._observation_scaling = list(observation_scaling)
        self.loss = loss
        self.device = device
        self.target_updater = SoftUpdate(loss, tau=config.tau)

        def option_actor(deterministic: bool) -> OptionActor:
            return OptionActor(
                loss.actor_network,
                loss.actor_network_params,
                loss.target_actor_network_params,
                loss.qvalue_network,
                loss.target_qvalue_network_params,
                hold_steps=config.option_hold_steps,
                deterministic=deterministic,
                observation_key=OBSERVATION_KEY,
                action_key=ACTION_KEY,
            )

        self.policy = option_actor(deterministic=True)
        self.exploration_policy = TensorDictSequential(
            option_actor(deterministic=False),
            AdditiveGaussianModule(
                action_spec,
                sigma_init=config.exploration_noise,
                sigma_end=config.exploration_noise,
                action_key=ACTION_KEY,
                device=device,
            ),
        )
        self.critic_optimizer = make_adam(loss.qvalue_network_params.parameters(), config.critic_lr)
        self.actor_optimizer = make_adam(loss.actor_network_params.parameters(), config.actor_lr)
        self.option_optimizer = make_adam(loss.option_network.parameters(), config.option_lr)
        self.option_buffer = ReplayBuffer(
            storage=LazyTensorStorage(config.option_update_every, device=device)
        )
        self.frames = 0
        """Environment frames seen by :meth:`observe`."""
        self.updates = 0
        """Critic steps taken by :meth:`update`."""
        self.option_updates = 0
        """Option-network trainings run."""

    @property
    def replay_keys(self) -> list[NestedKey]:
        """What ``update`` reads from a replay sample: the loss module's ``in_keys``."""
        return list(self.loss.in_keys)

    def env_transforms(self) -> list[Transform]:
        """Transforms the collector's and the evaluator's envs need: the observation scaling of
        ``config.observation_scale`` (if any) and the option-state primer."""
        scaling = [transform.clone() for transform in self._observation_scaling]
        return [*scaling, self.policy.make_tensordict_primer()]

    # ------------------------------------------------------------------ collection
    @torch.no_grad()
    def behaviour_log_prob(self, batch: TensorDictBase, random: bool) -> torch.Tensor:
        """log p_behaviour(a | s): gating log-prob of the acting option + Gaussian log-density."""
        if random:
            return torch.zeros(batch.shape, device=self.device)
        option = batch.get(OPTION_KEY)
        gating = batch.get(OPTION_LOGITS_KEY).log_softmax(-1)
        gating = gating.gather(-1, option.unsqueeze(-1)).squeeze(-1)
        noise = Normal(batch.get(OPTION_ACTION_KEY), self.config.exploration_noise)
        return gating + noise.log_prob(batch.get(ACTION_KEY)).sum(-1)

    def observe(self, batch: TensorDictBase) -> TensorDictBase | None:
        """Stores the batch in the on-policy buffer; trains the option network when it is due
        and then returns the metrics of its last step."""
        batch = batch.reshape(-1)
        random = self.frames < self.config.init_random_frames
        transitions = batch.select(
            OBSERVATION_KEY,
            ACTION_KEY,
            ("next", OBSERVATION_KEY),
            ("next", "reward"),
            ("next", "done"),
            ("next", "terminated"),
        ).to(self.device)
        transitions.set(
            self.loss.tensor_keys.behaviour_log_prob,
            self.behaviour_log_prob(batch.to(self.device), random),
        )
        self.option_buffer.extend(transitions)
        self.frames += batch.numel()
        if self._option_training_due():
            return self._train_option_network()
        return None

    def _option_training_due(self) -> bool:
        """Training k is due at ``k * option_update_every`` frames, k = 1, 2, ...; with
        ``learning_starts`` set, training 0 at ``learning_starts`` frames (the official code:
        ``total_step_cnt > 1e3 and total_step_cnt >= option_ite * 5000``)."""
        config = self.config
        if config.learning_starts is None:
            return self.frames >= (self.option_updates + 1) * config.option_update_every
        due_at = max(self.option_updates * config.option_update_every, config.learning_starts)
        return self.frames >= due_at

    def _train_option_network(self) -> TensorDictBase:
        data = self.loss.add_advantage(self.option_buffer[:])
        for _ in range(self.config.option_update_iters):
            index = torch.randint(len(data), (self.config.option_batch_size,), device=self.device)
            loss, metadata = self.loss.option_loss(data[index])
            self.option_optimizer.zero_grad(set_to_none=True)
            loss.backward()
            self.option_optimizer.step()
        self.option_buffer.empty()
        self.option_updates += 1
        return TensorDict(loss_option=loss.detach(), **metadata)

    # ------------------------------------------------------------------ learning
    def update(self, sample: TensorDictBase, *, update_actor: bool = True) -> TensorDictBase:
        """One critic step; every ``policy_delay``-th call also an option-policy step (unless
        ``update_actor`` is false: a critic warm-up) and a soft target update.

        With ``policy_batch_size`` set, ``sample`` holds ``config.replay_sample_size`` rows drawn
        uniformly: the first ``batch_size`` are the critic's minibatch and the rest the option
        policies' — two independent uniform draws, as the official code's two ``sample_batch``
        calls. Otherwise the option policies step on the critic's sample.

        Returns ``loss_qvalue`` always, ``loss_actor`` and ``option_fraction`` (share of the
        sample assigned to each option) on the calls that step the option policies.
        """
        sample = sample.to(self.device)
        critic_sample, policy_sample = self._split(sample)
        loss_qvalue, _ = self.loss.value_loss(critic_sample)
        self.critic_optimizer.zero_grad(set_to_none=True)
        loss_qvalue.backward()
        self.critic_optimizer.step()
        self.updates += 1
        metrics = TensorDict(loss_qvalue=loss_qvalue.detach())
        if self.updates % self.config.policy_delay == 0:
            if update_actor:
                loss_actor, metadata = self.loss.actor_loss(policy_sample)
                self.actor_optimizer.zero_grad(set_to_none=True)
                loss_actor.backward()
                self.actor_optimizer.step()
                metrics.update(loss_actor=loss_actor.detach(), **metadata)
            self.target_updater.step()
        return metrics

    @torch.no_grad()
    def critic_estimate(self, transitions: TensorDictBase) -> torch.Tensor:
        """Q(s, a) of each transition's observation and action, the mean over the twin critics
        (the online ones, which the option policies are trained against)."""
        transitions = transitions.to(self.device)
        keys = self.loss.tensor_keys
        return self.loss.critic_values(
            transitions.get(keys.observation), transitions.get(keys.action),
            self.loss.qvalue_network_params,
        ).mean(0)

    def _split(self, sample: TensorDictBase) -> tuple[TensorDictBase, TensorDictBase]:
        """(critic minibatch, option-policy minibatch) of one replay sample."""
        config = self.config
        if config.policy_batch_size is None:
            return sample, sample
        if sample.batch_size != (config.replay_sample_size,):
            raise ValueError(
                f"with policy_batch_size={config.policy_batch_size}, update needs a sample of "
                f"replay_sample_size={config.replay_sample_size} rows (batch_size "
                f"{config.batch_size} for the critic, then the option policies'), got "
                f"batch size {list(sample.batch_size)}"
            )
        return sample[: config.batch_size], sample[config.batch_size :]

    # ------------------------------------------------------------------ checkpoints
    def state_dict(self) -> dict[str, Any]:
        """Networks and targets, optimisers, the on-policy buffer and the schedule counters."""
        return {
            "config": self.config.to_dict(),
            "loss": self.loss.state_dict(),
            "critic_optimizer": self.critic_optimizer.state_dict(),
            "actor_optimizer": self.actor_optimizer.state_dict(),
            "option_optimizer": self.option_optimizer.state_dict(),
            "option_buffer": self.option_buffer.state_dict(),
            "frames": self.frames,
            "updates": self.updates,
            "option_updates": self.option_updates,
        }

    def load_state_dict(self, state: dict[str, Any]) -> None:
        saved = AdInfoHRLConfig.from_dict(state["config"])
        if saved.num_options != self.config.num_options:
            raise ValueError(
                f"checkpoint has num_options={saved.num_options}, this agent "
                f"{self.config.num_options}"
            )
        self.loss.load_state_dict(state["loss"])
        self.critic_optimizer.load_state_dict(state["critic_optimizer"])
        self.actor_optimizer.load_state_dict(state["actor_optimizer"])
        self.option_optimizer.load_state_dict(state["option_optimizer"])
        self.option_buffer.load_state_dict(state["option_buffer"])
        self.frames = state["frames"]
        self.updates = state["updates"]
        self.option_updates = state["option_updates"]

    def networks_of(self, state: dict[str, Any]) -> dict[str, Any]:
        """The trained networks (option policies, critics, option network) in a
        :meth:`state_dict`, with the target heads and critics the gating acts through: what
        a transfer starts from and ``aac-rl evaluate`` tests (:mod:`aac_rl.agents.transfer`)."""
        return trained_networks(state, (*_NETWORKS, *_ACTING_TARGETS))

    def load_networks(self, networks: dict[str, Any]) -> None:
        """Start this freshly built agent from trained ``networks``: the gating's targets as
        trained (as copies of the online networks for networks saved without them), the
        optimisers, the option buffer and the schedules fresh."""
        self.load_state_dict(
            start_from(self.state_dict(), networks, _NETWORKS, acting_targets=_ACTING_TARGETS)
        )


def uniform_last_layer_(module: nn.Module, bound: float) -> None:
    """Draws the weights and biases of ``module``'s last ``nn.Linear`` from U(-bound, bound),
    as ``make_actor(last_layer_init=...)`` does for a policy's output layer."""
    linear = [layer for layer in module.modules() if isinstance(layer, nn.Linear)]
    if not linear:
        raise ValueError(f"{type(module).__name__} has no nn.Linear layer to initialise")
    nn.init.uniform_(linear[-1].weight, -bound, bound)
    nn.init.uniform_(linear[-1].bias, -bound, bound)


def make_adinfohrl_loss(
    config: AdInfoHRLConfig, observation_dim: int, action_spec: Bounded
) -> AdInfoHRLLoss:
    """The loss with O independently initialised heads, twin critics and the option network."""
    action_dim = action_spec.shape[-1]
    heads = [
        make_actor(
            observation_dim,
            action_spec,
            config.hidden_sizes,
            last_layer_init=config.actor_last_layer_init,
        )
        for _ in range(config.num_options)
    ]
    critics = [
        make_critic(observation_dim, action_dim, config.hidden_sizes) for _ in range(2)
    ]
    option_network = OptionNetwork(
        observation_dim, action_dim, config.num_options, config.option_hidden_sizes
    )
    if config.critic_last_layer_init is not None:
        for critic in critics:
            uniform_last_layer_(critic, config.critic_last_layer_init)
    if config.option_last_layer_init is not None:
        uniform_last_layer_(option_network.encoder, config.option_last_layer_init)
        uniform_last_layer_(option_network.decoder, config.option_last_layer_init)
    loss = AdInfoHRLLoss(
        heads,
        critics,
        option_network,
        action_spec=action_spec,
        policy_noise=config.policy_noise,
        noise_clip=config.noise_clip,
        info_coef=config.info_coef,
        c_ent=config.c_ent,
        c_reg=config.c_reg,
        perturbation=config.perturbation,
        objective=config.objective,
        importance_weights=config.importance_weights,
    )
    loss.make_value_estimator(gamma=config.gamma)
    return loss


def make_adinfohrl_agent(
    config: AdInfoHRLConfig, env: EnvBase, device: torch.device | str = "cpu"
) -> AdInfoHRLAgent:
    """The adInfoHRL agent for ``env``'s flat ``observation`` vector and bounded ``action``."""
    device = torch.device(device)
    observation_spec = env.observation_spec.get(OBSERVATION_KEY, None)
    if observation_spec is None or len(observation_spec.shape) == 0:
        raise ValueError(
            f"env must expose a flat '{OBSERVATION_KEY}' vector; its observation keys are "
            f"{list(env.observation_spec.keys())}"
        )
    action_spec = env.action_spec
    if not isinstance(action_spec, Bounded):
        raise ValueError(f"env's action_spec must be Bounded, got {type(action_spec).__name__}")
    scaling = make_observation_scaling(  # a scale that does not fit fails here
        config.observation_scale, env.observation_spec_unbatched, OBSERVATION_KEY
    )
    loss = make_adinfohrl_loss(config, observation_spec.shape[-1], action_spec)
    return AdInfoHRLAgent(config, loss.to(device), action_spec.to(device), device, scaling)
