"""The option network p(o | s, a) of adInfoHRL: an encoder to option logits and a decoder back.

The encoder's softmax is the soft assignment of a state-action pair to an option; it decides
which option policy learns from each replay sample. The decoder reconstructs (s, a) from the
encoder's logits, an auto-encoding term that keeps the logits informative about the input
(the official code decodes the pre-softmax logits, and so does this module).
"""

from __future__ import annotations

from collections.abc import Sequence

import torch
from torch import Tensor, nn
from torchrl.modules import MLP

from aac_rl.validation import check_int


class OptionNetwork(nn.Module):
    """Encoder ``[s, a] -> O logits`` through ``hidden_sizes``; decoder back, mirrored."""

    def __init__(
        self,
        observation_dim: int,
        action_dim: int,
        num_options: int,
        hidden_sizes: Sequence[int] = (400, 300),
    ) -> None:
        super().__init__()
        check_int("num_options", num_options, 1)
        input_dim = observation_dim + action_dim
        self.num_options = num_options
        self.encoder = MLP(
            in_features=input_dim, out_features=num_options, num_cells=list(hidden_sizes)
        )
        self.decoder = MLP(
            in_features=num_options, out_features=input_dim, num_cells=list(hidden_sizes)[::-1]
        )

    @staticmethod
    def inputs(observation: Tensor, action: Tensor) -> Tensor:
        """The encoder's input x = [s, a], also the decoder's reconstruction target."""
        return torch.cat([observation, action], dim=-1)

    def logits(self, x: Tensor) -> Tensor:
        """Option logits of inputs x = [s, a]; ``softmax`` of them is p(o | s, a)."""
        return self.encoder(x)

    def forward(self, x: Tensor) -> tuple[Tensor, Tensor]:
        """Option logits of x and the decoder's reconstruction of x from them."""
        logits = self.encoder(x)
        return logits, self.decoder(logits)
