"""adInfoHRL (Osa, Tangkaratt & Sugiyama, ICLR 2019): the composite option actor and its loss.

* :class:`AdInfoHRLConfig` — every hyperparameter, validated;
* :class:`OptionActor` / :func:`option_primer` — gating over O option heads held for a few
  steps, with the option state carried in the TensorDict;
* :class:`OptionNetwork` — p(o | s, a) encoder-decoder;
* :class:`AdInfoHRLLoss` — TD3 critic, per-option policy gradients, option-network loss;
* :func:`make_adinfohrl_agent` — the agent the trainer drives (``aac_rl.agents.base.Agent``).
"""

from aac_rl.hrl.agent import AdInfoHRLAgent, make_adinfohrl_agent, make_adinfohrl_loss
from aac_rl.hrl.config import AdInfoHRLConfig
from aac_rl.hrl.loss import AdInfoHRLLoss, information_term, normalised_importance_weights
from aac_rl.hrl.option_actor import (
    OPTION_ACTION_KEY,
    OPTION_KEY,
    OPTION_LOGITS_KEY,
    OPTION_STEPS_LEFT_KEY,
    OptionActor,
    option_primer,
)
from aac_rl.hrl.option_network import OptionNetwork

__all__ = [
    "OPTION_ACTION_KEY",
    "OPTION_KEY",
    "OPTION_LOGITS_KEY",
    "OPTION_STEPS_LEFT_KEY",
    "AdInfoHRLAgent",
    "AdInfoHRLConfig",
    "AdInfoHRLLoss",
    "OptionActor",
    "OptionNetwork",
    "information_term",
    "normalised_importance_weights",
    "make_adinfohrl_agent",
    "make_adinfohrl_loss",
    "option_primer",
]
