"""AdInfoHRLLoss: the TD3 critic, the option policies and the option network of adInfoHRL.

Three losses on one set of parameters, each a method returning ``(loss, metadata)`` as
TorchRL's ``TD3Loss`` does, because they run on different schedules (docs/hrl.md):

* :meth:`~AdInfoHRLLoss.value_loss`, every critic step: twin-critic TD3 target whose next
  option is *sampled* from the gating softmax over target Q1 values, then the target head of
  that option with clipped smoothing noise;
* :meth:`~AdInfoHRLLoss.actor_loss`, every ``policy_delay`` critic steps: each sample is
  assigned to ``argmax_o p(o|s,a)`` of the option network and each head takes the
  deterministic policy gradient of Q1 on its own samples only;
* :meth:`~AdInfoHRLLoss.option_loss`, on an on-policy buffer at its own schedule:
  reconstruction MAE + λ · advantage-weighted information term + c_reg · KL between the
  assignment of x and of a perturbed x (see :func:`information_term` for the sign caution).

The O heads and the 2 critics are stacked (``convert_to_functional(..., expand_dim=...)``) and
evaluated with ``vmap``; ``target_actor_network_params`` and ``target_qvalue_network_params``
are soft-updated by a TorchRL ``SoftUpdate`` on this module.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import torch
from tensordict import TensorDict, TensorDictBase, TensorDictParams
from tensordict.nn import TensorDictModuleBase, dispatch
from tensordict.utils import NestedKey
from torch import Tensor
from torch.distributions import Categorical as CategoricalDistribution
from torchrl.data import Bounded
from torchrl.objectives import LossModule, ValueEstimators
from torchrl.objectives.utils import dispatch_value_estimator

from aac_rl.hrl.config import IMPORTANCE_WEIGHTS, OBJECTIVES, ImportanceWeights, Objective
from aac_rl.hrl.option_actor import (
    STATE_ACTION_VALUE_KEY,
    gather_option,
    gating,
    option_values,
    stacked_call,
)
from aac_rl.hrl.option_network import OptionNetwork
from aac_rl.validation import check_choice

_EPS = 1e-8  # inside the logs of the entropies and the KL, as in the official code


def information_term(probs: Tensor, weights: Tensor, c_ent: float, objective: Objective) -> Tensor:
    """The advantage-weighted information term of the option-network loss (to be minimised).

    ``probs`` ``[B, O]`` are p(o|x_i); ``weights`` ``[B]`` the importance weights normalised
    to mean 1. With H the entropy and p̄ = mean_i(w_i p(o|x_i)) the weighted marginal:

    * ``"paper"``: mean_i w_i H(p(o|x_i)) - c_ent H(p̄), i.e. minus the weighted mutual
      information when c_ent = 1: it is lowest for confident *and* balanced assignments;
    * ``"authors_code"``: the official code as written,
      sum_i w_i Σ_o p log p - c_ent Σ_o p̄ log p̄ = -sum_i w_i H_i + c_ent H(p̄). Its sign
      rewards uncertain per-sample assignments and collapsed marginals, and its conditional
      part is a batch sum while the marginal part is a single term.
    """
    plogp = probs * torch.log(probs + _EPS)
    marginal = (weights.unsqueeze(-1) * probs).mean(0)
    marginal_plogp = (marginal * torch.log(marginal + _EPS)).sum()
    if objective == "paper":
        conditional_entropy = -(weights * plogp.sum(-1)).mean()
        return conditional_entropy + c_ent * marginal_plogp
    if objective == "authors_code":
        return (weights.unsqueeze(-1) * plogp).sum() - c_ent * marginal_plogp
    raise ValueError(f"objective must be one of {OBJECTIVES}, got {objective!r}")


def normalised_importance_weights(
    advantage: Tensor, behaviour_log_prob: Tensor, kind: ImportanceWeights
) -> Tensor:
    """Importance weights of a minibatch ``[B]``, normalised to mean 1.

    * ``"advantage"``: W ∝ exp(A - max A) / p_behaviour (the paper), computed as a softmax in
      log space: the same numbers without overflow;
    * ``"inverse_density"``: W ∝ 1 / p_behaviour, what the official code's
      ``tf.exp(Advantage - np.max(Advantage)) / sampling_prob`` evaluates to, since numpy's
      max of a symbolic TensorFlow 1 tensor is that tensor and the exponent is 0.
    """
    if kind == "advantage":
        log_weights = advantage - behaviour_log_prob
    elif kind == "inverse_density":
        log_weights = -behaviour_log_prob
    else:
        raise ValueError(f"importance_weights must be one of {IMPORTANCE_WEIGHTS}, got {kind!r}")
    return log_weights.softmax(0) * log_weights.shape[0]


class AdInfoHRLLoss(LossModule):
    """adInfoHRL on top of TD3 (Osa, Tangkaratt & Sugiyama, ICLR 2019).

    Args:
        actor_network: the O option heads (e.g. O calls of ``make_actor``), independently
            initialised; stacked into ``actor_network_params`` ``[O, ...]``.
        qvalue_network: the twin critics (e.g. 2 calls of ``make_critic``); stacked into
            ``qvalue_network_params`` ``[2, ...]``. Q1 (index 0) drives the gating and the
            policy gradient, the minimum over critics the targets.
        option_network: p(o|s,a) encoder-decoder.
        action_spec: bounds of the action, to clamp the smoothed target actions.
        policy_noise, noise_clip: TD3 target-policy smoothing.
        info_coef, c_ent, c_reg, perturbation, objective, importance_weights: option-network
            loss, see :meth:`option_loss`, :func:`normalised_importance_weights` and
            :func:`information_term`.
    """

    @dataclass
    class _AcceptedKeys:
        """Tensordict keys read and written by the loss (change them with ``set_keys``).

        Attributes:
            observation: the state s, and ``("next", observation)`` the next state.
            action: the action taken (behaviour action with exploration noise).
            reward, done, terminated: read under ``"next"`` by the TD0 value estimator.
            state_action_value: key the critics write.
            advantage: A = y - V(s), written by :meth:`AdInfoHRLLoss.add_advantage`.
            behaviour_log_prob: log density of the behaviour policy for (s, a), read by
                :meth:`AdInfoHRLLoss.option_loss`.
        """

        observation: NestedKey = "observation"
        action: NestedKey = "action"
        reward: NestedKey = "reward"
        done: NestedKey = "done"
        terminated: NestedKey = "terminated"
        state_action_value: NestedKey = STATE_ACTION_VALUE_KEY
        advantage: NestedKey = "advantage"
        behaviour_log_prob: NestedKey = "behaviour_log_prob"

    tensor_keys: _AcceptedKeys
    default_keys = _AcceptedKeys
    default_value_estimator = ValueEstimators.TD0
    SUPPORTED_VALUE_ESTIMATORS = (ValueEstimators.TD0,)
    out_keys = ["loss_qvalue", "loss_actor"]

    actor_network: TensorDictModuleBase
    qvalue_network: TensorDictModuleBase
    actor_network_params: TensorDictParams
    qvalue_network_params: TensorDictParams
    target_actor_network_params: TensorDictParams
    target_qvalue_network_params: TensorDictParams

    def __init__(
        self,
        actor_network: Sequence[TensorDictModuleBase],
        qvalue_network: Sequence[TensorDictModuleBase],
        option_network: OptionNetwork,
        *,
        action_spec: Bounded,
        policy_noise: float = 0.2,
        noise_clip: float = 0.5,
        info_coef: float = 0.1,
        c_ent: float = 4.0,
        c_reg: float = 1.0,
        perturbation: float = 0.04,
        objective: Objective = "paper",
        importance_weights: ImportanceWeights = "advantage",
    ) -> None:
        super().__init__()
        num_options, num_critics = len(actor_network), len(qvalue_network)
        if num_options < 1:
            raise ValueError(f"actor_network must hold >= 1 option heads, got {num_options}")
        if num_critics < 1:
            raise ValueError(f"qvalue_network must hold >= 1 critics, got {num_critics}")
        if option_network.num_options != num_options:
            raise ValueError(
                f"option_network has {option_network.num_options} options but "
                f"{num_options} heads were given"
            )
        check_choice("objective", objective, OBJECTIVES)
        check_choice("importance_weights", importance_weights, IMPORTANCE_WEIGHTS)
        if not isinstance(action_spec, Bounded):
            raise ValueError(f"action_spec must be Bounded, got {type(action_spec).__name__}")
        for name, value in (
            ("policy_noise", policy_noise),
            ("noise_clip", noise_clip),
            ("info_coef", info_coef),
            ("c_ent", c_ent),
            ("c_reg", c_reg),
            ("perturbation", perturbation),
        ):
            if value < 0:
                raise ValueError(f"{name} must be >= 0, got {value}")

        self.convert_to_functional(
            list(actor_network), "actor_network", num_options, create_target_params=True
        )
        self.convert_to_functional(
            list(qvalue_network), "qvalue_network", num_critics, create_target_params=True
        )
        self.option_network = option_network
        self.num_options = num_options
        self.register_buffer("min_action", action_spec.space.low.clone())
        self.register_buffer("max_action", action_spec.space.high.clone())
        self.policy_noise = policy_noise
        self.noise_clip = noise_clip
        self.info_coef = info_coef
        self.c_ent = c_ent
        self.c_reg = c_reg
        self.perturbation = perturbation
        self.objective = objective
        self.importance_weights = importance_weights

    # ------------------------------------------------------------------ value estimation
    def make_value_estimator(self, value_type: ValueEstimators | None = None, **hyperparams):
        value_type, hp = self._prepare_value_estimator_kwargs(value_type, **hyperparams)
        if value_type is None:
            return self
        # Like TD3: the next-state value is computed here and passed to the estimator.
        dispatch_value_estimator(
            self,
            value_type,
            supported=self.SUPPORTED_VALUE_ESTIMATORS,
            tensor_keys={
                "value": self.tensor_keys.state_action_value,
                "reward": self.tensor_keys.reward,
                "done": self.tensor_keys.done,
                "terminated": self.tensor_keys.terminated,
            },
            value_network=None,
            **hp,
        )
        return self

    def _forward_value_estimator_keys(self, **kwargs) -> None:
        if self._value_estimator is not None:
            self._value_estimator.set_keys(
                value=self.tensor_keys.state_action_value,
                reward=self.tensor_keys.reward,
                done=self.tensor_keys.done,
                terminated=self.tensor_keys.terminated,
            )

    @property
    def in_keys(self) -> list[NestedKey]:
        keys = self.tensor_keys
        return [
            keys.observation,
            keys.action,
            ("next", keys.observation),
            ("next", keys.reward),
            ("next", keys.done),
            ("next", keys.terminated),
        ]

    # ------------------------------------------------------------------ shared pieces
    def head_actions(self, observation: Tensor, params: TensorDictBase) -> Tensor:
        """Every option head's action under ``params``: ``[O, *batch, action_dim]``."""
        return stacked_call(
            self.actor_network,
            params,
            self.tensor_keys.action,
            **{self.tensor_keys.observation: observation},
        )

    def _option_values(
        self, observation: Tensor, actions: Tensor, params: TensorDictBase
    ) -> Tensor:
        """Q(s, a_o) of ``[O, *batch, A]`` actions under one critic's params: ``[O, *batch]``."""
        return option_values(
            self.qvalue_network,
            params,
            observation,
            actions,
            observation_key=self.tensor_keys.observation,
            action_key=self.tensor_keys.action,
        )

    def _stacked_option_values(
        self, observation: Tensor, actions: Tensor, params: TensorDictBase
    ) -> Tensor:
        """:meth:`_option_values` for every stacked critic, one vmapped call: ``[C, O, *batch]``."""
        return torch.vmap(lambda p: self._option_values(observation, actions, p))(params)

    def critic_values(
        self, observation: Tensor, action: Tensor, params: TensorDictBase
    ) -> Tensor:
        """Q_c(s, a) for every stacked critic: ``[C, *batch]``."""
        return self._stacked_option_values(observation, action.unsqueeze(0), params).squeeze(1)

    @torch.no_grad()
    def target_value(self, tensordict: TensorDictBase) -> Tensor:
        """y = r + γ (1 - terminated) min_c Q'_c(s', μ'_{o'}(s') + ε).

        The next option is drawn from the gating softmax, o' ~ softmax_o Q'_1(s', μ'_o(s')), and
        ε is TD3's clipped smoothing noise.
        """
        next_observation = tensordict.get(("next", self.tensor_keys.observation))
        target_params = self.target_qvalue_network_params
        gating_logits, target_actions = gating(
            self.actor_network,
            self.target_actor_network_params,
            self.qvalue_network,
            target_params[0],
            next_observation,
            observation_key=self.tensor_keys.observation,
            action_key=self.tensor_keys.action,
        )
        next_option = CategoricalDistribution(logits=gating_logits).sample()
        next_action = gather_option(target_actions, next_option)
        noise = (torch.randn_like(next_action) * self.policy_noise).clamp(
            -self.noise_clip, self.noise_clip
        )
        next_action = (next_action + noise).clamp(self.min_action, self.max_action)
        next_value = self.critic_values(
            next_observation, next_action, target_params
        ).min(0).values
        return self.value_estimator.value_estimate(
            tensordict, next_value=next_value.unsqueeze(-1)
        ).squeeze(-1)

    # ------------------------------------------------------------------ the three losses
    def value_loss(self, tensordict: TensorDictBase) -> tuple[Tensor, dict[str, Tensor]]:
        """Sum over the twin critics of the mean squared TD error (the official code's MSE)."""
        target = self.target_value(tensordict)
        current = self.critic_values(
            tensordict.get(self.tensor_keys.observation),
            tensordict.get(self.tensor_keys.action),
            self.qvalue_network_params,
        )
        loss = (current - target).pow(2).mean(-1).sum(0)
        return loss, {"pred_value": current.detach(), "target_value": target}

    def actor_loss(self, tensordict: TensorDictBase) -> tuple[Tensor, dict[str, Tensor]]:
        """Σ_o of -mean Q1(s, μ_o(s)) over the samples assigned to option o by p(o|s,a).

        Each head's gradient comes from its own samples only; a head with no sample in the
        batch gets a zero gradient. The critic is detached.
        """
        observation = tensordict.get(self.tensor_keys.observation)
        with torch.no_grad():
            x = self.option_network.inputs(observation, tensordict.get(self.tensor_keys.action))
            assignment = self.option_network.logits(x).argmax(-1)
        actions = self.head_actions(observation, self.actor_network_params)
        action = gather_option(actions, assignment)
        q1 = self._option_values(observation, action, self.qvalue_network_params.detach()[0])
        counts = torch.bincount(assignment.flatten(), minlength=self.num_options)
        loss = -(q1 / counts[assignment]).sum()
        return loss, {"option_fraction": counts.float() / assignment.numel()}

    @torch.no_grad()
    def add_advantage(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Writes the advantage A = y - V(s) of each sample.

        V(s) = Σ_o softmax(q)_o q_o with q_o = min_c Q'_c(s, μ'_o(s)), the value of the gating.
        """
        observation = tensordict.get(self.tensor_keys.observation)
        target_actions = self.head_actions(observation, self.target_actor_network_params)
        values = self._stacked_option_values(
            observation, target_actions, self.target_qvalue_network_params
        ).min(0).values
        state_value = (values.softmax(0) * values).sum(0)
        tensordict.set(self.tensor_keys.advantage, self.target_value(tensordict) - state_value)
        return tensordict

    def option_loss(self, tensordict: TensorDictBase) -> tuple[Tensor, dict[str, Tensor]]:
        """Option-network loss on an on-policy minibatch holding advantage and behaviour log-prob.

        Importance weights as :func:`normalised_importance_weights` makes them. ``"paper"`` averages
        every per-sample term over the batch; ``"authors_code"`` is the official code's
        minimised quantity as written: the per-sample MAE summed over the batch plus the batch
        size times (λ · information term + c_reg · KL summed over the batch).
        """
        keys = self.tensor_keys
        x = self.option_network.inputs(
            tensordict.get(keys.observation), tensordict.get(keys.action)
        )
        batch = x.shape[0]
        weights = normalised_importance_weights(
            tensordict.get(keys.advantage),
            tensordict.get(keys.behaviour_log_prob),
            self.importance_weights,
        ).detach()

        logits, reconstruction = self.option_network(x)
        probs = logits.softmax(-1)
        perturbed = x + self.perturbation * x.abs() * torch.randn_like(x)
        perturbed_probs = self.option_network.logits(perturbed).softmax(-1)

        reconstruction_error = (reconstruction - x).abs().mean(-1)
        information = information_term(probs, weights, self.c_ent, self.objective)
        kl = (probs * (torch.log(probs + _EPS) - torch.log(perturbed_probs + _EPS))).sum(-1)
        if self.objective == "paper":
            loss = (
                reconstruction_error.mean()
                + self.info_coef * information
                + self.c_reg * kl.mean()
            )
        else:
            loss = reconstruction_error.sum() + batch * (
                self.info_coef * information + self.c_reg * kl.sum()
            )
        metadata = {
            "option_reconstruction": reconstruction_error.mean().detach(),
            "option_information": information.detach(),
            "option_kl": kl.mean().detach(),
            "option_marginal": (weights.unsqueeze(-1) * probs).mean(0).detach(),
        }
        return loss, metadata

    @dispatch
    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        """Critic and option-policy losses on one replay sample (not the option-network loss)."""
        loss_qvalue, value_metadata = self.value_loss(tensordict)
        loss_actor, actor_metadata = self.actor_loss(tensordict)
        return TensorDict(
            loss_qvalue=loss_qvalue,
            loss_actor=loss_actor,
            **value_metadata,
            **actor_metadata,
        )
