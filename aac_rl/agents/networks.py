"""Actor and critic networks shared by DDPG, TD3, AAC and adInfoHRL.

Both are plain TorchRL modules reading and writing TensorDict keys, so they plug into any
TorchRL loss, collector or evaluator:

* the actor maps ``observation`` to a deterministic ``action`` squashed by tanh onto the
  bounds of the action spec;
* the critic maps ``observation`` and ``action`` (and, optionally, extra inputs such as the
  ``dr_params`` of domain randomisation, for a privileged critic) to ``state_action_value``.
"""

from __future__ import annotations

from collections.abc import Sequence

from tensordict.nn import TensorDictModule, TensorDictSequential
from torch import nn
from torchrl.data import Bounded
from torchrl.modules import MLP, TanhModule, ValueOperator


def make_actor(
    observation_dim: int,
    action_spec: Bounded,
    hidden_sizes: Sequence[int] = (400, 300),
    *,
    observation_key: str = "observation",
    action_key: str = "action",
    activation: type[nn.Module] = nn.ReLU,
    last_layer_init: float | None = None,
) -> TensorDictSequential:
    """A deterministic MLP policy whose output is tanh-squashed onto ``action_spec``'s bounds.

    ``last_layer_init=w`` draws the output layer's weights and biases from U(-w, w) (DDPG,
    Lillicrap et al.: 3e-3) so that the untrained policy acts near the centre of the action
    box (``0``: exactly at it; the gradient still reaches the output layer, whose input is
    non-zero, and the hidden layers from the first actor step on); ``None`` keeps PyTorch's
    default initialisation.
    """
    action_dim = action_spec.shape[-1]
    body = MLP(
        in_features=observation_dim,
        out_features=action_dim,
        num_cells=list(hidden_sizes),
        activation_class=activation,
    )
    if last_layer_init is not None:
        output_layer = body[-1]
        nn.init.uniform_(output_layer.weight, -last_layer_init, last_layer_init)
        nn.init.uniform_(output_layer.bias, -last_layer_init, last_layer_init)
    return TensorDictSequential(
        TensorDictModule(body, in_keys=[observation_key], out_keys=["action_logits"]),
        TanhModule(in_keys=["action_logits"], out_keys=[action_key], spec=action_spec),
    )


def make_critic(
    observation_dim: int,
    action_dim: int,
    hidden_sizes: Sequence[int] = (400, 300),
    *,
    observation_key: str = "observation",
    action_key: str = "action",
    extra_inputs: dict[str, int] | None = None,
    activation: type[nn.Module] = nn.ReLU,
) -> ValueOperator:
    """A Q(s, a) MLP. ``extra_inputs`` maps further input keys (e.g. ``dr_params``) to widths."""
    extra_inputs = dict(extra_inputs or {})
    body = MLP(
        in_features=observation_dim + action_dim + sum(extra_inputs.values()),
        out_features=1,
        num_cells=list(hidden_sizes),
        activation_class=activation,
    )
    # torchrl's MLP concatenates its positional inputs along the last dimension.
    return ValueOperator(body, in_keys=[observation_key, action_key, *extra_inputs])
