"""The composite option actor of adInfoHRL: gating over O deterministic option policies.

One TensorDict module does what the official code spreads over a Python loop per head:

* all O option heads (each built by :func:`aac_rl.agents.networks.make_actor`) are evaluated in
  one ``torch.vmap`` call over their stacked parameters, so O costs one batched forward, not O;
* the gating scores each option by the *target* critic's Q1 of the *target* head's action (as
  the official code does) and picks ``argmax`` when deterministic or samples the softmax when
  exploring;
* the chosen option is held for ``hold_steps`` environment steps. The option, the gating logits
  of its selection step and the hold counter live in the TensorDict (``option``,
  ``option_logits``, ``option_steps_left``), primed to zero at every reset by
  :func:`option_primer`, so a new episode always re-selects and the collector carries them
  between steps like a recurrent state; they end up in the replay buffer with the transition.

The module holds *references* to the parameters owned by :class:`~aac_rl.hrl.loss.AdInfoHRLLoss`
(its online heads, target heads and target critics): optimiser steps and soft updates on the
loss are seen by the collector at once, with no weight copy.
"""

from __future__ import annotations

import torch
from tensordict import TensorDict, TensorDictBase
from tensordict.nn import TensorDictModuleBase
from torch import Tensor
from torch.distributions import Categorical as CategoricalDistribution
from torchrl.data import Categorical, Unbounded
from torchrl.envs import TensorDictPrimer
from torchrl.envs.utils import ExplorationType, exploration_type

from aac_rl.validation import check_int

OPTION_KEY = "option"
"""Index of the acting option, int64 of shape ``[*batch]``."""
OPTION_LOGITS_KEY = "option_logits"
"""Gating logits (target Q1 of each option) of the step that selected the acting option."""
OPTION_STEPS_LEFT_KEY = "option_steps_left"
"""Further steps the acting option is held; 0 (its reset value) means "select now"."""
OPTION_ACTION_KEY = "option_action"
"""The acting head's action before exploration noise, kept to evaluate the behaviour density."""
STATE_ACTION_VALUE_KEY = "state_action_value"


def functional_call(
    module: TensorDictModuleBase, params: TensorDictBase, out_key: str, **inputs: Tensor
) -> Tensor:
    """``module``'s ``out_key`` on tensor ``inputs`` with ``params`` swapped in.

    Leading dimensions of the inputs broadcast through the MLPs, so one call scores a whole
    ``[O, *batch]`` block.
    """
    batch_size = next(iter(inputs.values())).shape[:-1]
    with params.to_module(module):
        return module(TensorDict(inputs, batch_size=batch_size)).get(out_key)


def stacked_call(
    module: TensorDictModuleBase, params: TensorDictBase, out_key: str, **inputs: Tensor
) -> Tensor:
    """:func:`functional_call` for each leading slice of ``params``, in one vmapped call.

    Returns ``[P, *batch, ...]`` for ``P`` stacked parameter sets and shared ``inputs``.
    """
    return torch.vmap(lambda p: functional_call(module, p, out_key, **inputs))(params)


def option_values(
    critic: TensorDictModuleBase,
    critic_params: TensorDictBase,
    observation: Tensor,
    option_actions: Tensor,
    *,
    observation_key: str,
    action_key: str,
) -> Tensor:
    """Q(s, a_o) of every option's action ``[O, *batch, A]`` under one critic: ``[O, *batch]``.

    The O actions go through the critic as one ``[O, *batch]`` block (cheaper than a vmap).
    """
    observation = observation.expand(*option_actions.shape[:-1], observation.shape[-1])
    inputs = {observation_key: observation, action_key: option_actions}
    return functional_call(critic, critic_params, STATE_ACTION_VALUE_KEY, **inputs).squeeze(-1)


def gating(
    head: TensorDictModuleBase,
    target_head_params: TensorDictBase,
    critic: TensorDictModuleBase,
    target_q1_params: TensorDictBase,
    observation: Tensor,
    *,
    observation_key: str,
    action_key: str,
) -> tuple[Tensor, Tensor]:
    """Gating logits ``[*batch, O]`` = Q'_1(s, μ'_o(s)), and the target actions ``[O, *batch, A]``.

    Shared by the collector's option choice and the critic target's next-option draw.
    """
    inputs = {observation_key: observation}
    target_actions = stacked_call(head, target_head_params, action_key, **inputs)
    q1 = option_values(
        critic,
        target_q1_params,
        observation,
        target_actions,
        observation_key=observation_key,
        action_key=action_key,
    )
    return q1.movedim(0, -1), target_actions


def gather_option(option_actions: Tensor, option: Tensor) -> Tensor:
    """The action ``[*batch, A]`` of each sample's ``option`` out of ``[O, *batch, A]``."""
    index = option.reshape(1, *option.shape, 1).expand(1, *option_actions.shape[1:])
    return option_actions.gather(0, index).squeeze(0)


class OptionActor(TensorDictModuleBase):
    """Gating + O option heads + hold counter, as one collector-ready TensorDict actor.

    Args:
        head: template option policy (from ``make_actor``); its own weights are never used,
            ``head_params`` / ``target_head_params`` are swapped in.
        head_params: online head parameters stacked along a leading dim of size O.
        target_head_params: target head parameters, same layout (used by the gating).
        critic: template critic (from ``make_critic``).
        target_critic_params: target critic parameters stacked ``[2, ...]``; the gating uses
            the first (Q1), as the official code does.
        hold_steps: environment steps an option acts before re-selection.
        deterministic: ``True`` always takes the argmax option; ``False`` samples the gating
            softmax whenever TorchRL's exploration type is RANDOM (or unset) and takes the
            argmax otherwise, as TorchRL's exploration modules do.
    """

    def __init__(
        self,
        head: TensorDictModuleBase,
        head_params: TensorDictBase,
        target_head_params: TensorDictBase,
        critic: TensorDictModuleBase,
        target_critic_params: TensorDictBase,
        *,
        hold_steps: int,
        deterministic: bool,
        observation_key: str = "observation",
        action_key: str = "action",
    ) -> None:
        super().__init__()
        check_int("hold_steps", hold_steps, 1)
        if head_params.batch_size != target_head_params.batch_size:
            raise ValueError("head_params and target_head_params must stack the same O heads")
        # Templates are kept out of the module tree: their own weights are placeholders.
        self.__dict__["head"] = head
        self.__dict__["critic"] = critic
        self.head_params = head_params
        self.target_head_params = target_head_params
        self.target_critic_params = target_critic_params
        self.hold_steps = hold_steps
        self.deterministic = deterministic
        self.observation_key = observation_key
        self.action_key = action_key
        self.in_keys = [observation_key, OPTION_KEY, OPTION_LOGITS_KEY, OPTION_STEPS_LEFT_KEY]
        self.out_keys = [
            OPTION_KEY,
            OPTION_LOGITS_KEY,
            OPTION_STEPS_LEFT_KEY,
            OPTION_ACTION_KEY,
            action_key,
        ]

    @property
    def num_options(self) -> int:
        return self.head_params.batch_size[0]

    def head_actions(self, observation: Tensor, *, target: bool = False) -> Tensor:
        """Every option head's action, ``[O, *batch, action_dim]``, in one vmapped call."""
        params = self.target_head_params if target else self.head_params
        inputs = {self.observation_key: observation}
        return stacked_call(self.head, params, self.action_key, **inputs)

    def gating_logits(self, observation: Tensor) -> Tensor:
        """Gating logits ``[*batch, O]``: the target critic's Q1 of each target head's action."""
        logits, _ = gating(
            self.head,
            self.target_head_params,
            self.critic,
            self.target_critic_params[0],
            observation,
            observation_key=self.observation_key,
            action_key=self.action_key,
        )
        return logits

    def make_tensordict_primer(self) -> TensorDictPrimer:
        """TorchRL's hook for stateful policies: the primer the env needs for this actor.

        Collectors built with ``auto_register_policy_transforms=True`` (and
        ``torchrl.modules.utils.get_primers_from_module``) find it themselves.
        """
        return option_primer(self.num_options)

    def _samples(self) -> bool:
        return not self.deterministic and exploration_type() in (ExplorationType.RANDOM, None)

    def forward(self, tensordict: TensorDictBase) -> TensorDictBase:
        missing = [key for key in self.in_keys[1:] if key not in tensordict.keys()]
        if missing:
            raise KeyError(
                f"OptionActor needs {missing} in its input: build the env with the agent's "
                "env_transforms() (an option_primer) so the option state is carried between steps"
            )
        observation = tensordict.get(self.observation_key)
        option = tensordict.get(OPTION_KEY)
        steps_left = tensordict.get(OPTION_STEPS_LEFT_KEY)
        select = steps_left <= 0

        logits = tensordict.get(OPTION_LOGITS_KEY)
        # Between selections the gating is not needed: skipping it saves the target heads and
        # critic on (hold_steps - 1) / hold_steps of the steps of a single env.
        if select.any():
            fresh_logits = self.gating_logits(observation)
            if self._samples():
                fresh_option = CategoricalDistribution(logits=fresh_logits).sample()
            else:
                fresh_option = fresh_logits.argmax(-1)
            option = torch.where(select, fresh_option, option)
            logits = torch.where(select.unsqueeze(-1), fresh_logits, logits)
        steps_left = torch.where(select, self.hold_steps - 1, steps_left - 1)

        action = gather_option(self.head_actions(observation), option)

        tensordict.set(OPTION_KEY, option)
        tensordict.set(OPTION_LOGITS_KEY, logits)
        tensordict.set(OPTION_STEPS_LEFT_KEY, steps_left)
        tensordict.set(OPTION_ACTION_KEY, action)
        tensordict.set(self.action_key, action)
        return tensordict


def option_primer(num_options: int) -> TensorDictPrimer:
    """Primes ``option``, ``option_logits`` and ``option_steps_left`` with zeros at every reset.

    Zero steps left makes the actor select a fresh option on the first step of each episode;
    on every step the primer copies the values the actor wrote at the root into ``"next"``, so
    they reach the following step.
    """
    check_int("num_options", num_options, 1)
    return TensorDictPrimer(
        {
            OPTION_KEY: Categorical(num_options, shape=(), dtype=torch.int64),
            OPTION_LOGITS_KEY: Unbounded(shape=(num_options,)),
            OPTION_STEPS_LEFT_KEY: Unbounded(shape=(), dtype=torch.int64),
        },
        default_value=0,
        expand_specs=True,  # unbatched specs, expanded to the env's batch (e.g. a population)
    )
