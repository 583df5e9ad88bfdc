"""Networks stacked along a leading *run* dimension: one module computes N independent MLPs.

A population of N runs keeps every actor (and every critic) as one module whose weights are
``[N, in, out]`` and whose biases are ``[N, 1, out]``; a layer is one ``torch.baddbmm``, i.e.
one batched matrix product for all N runs. The input carries the run dimension first, ``[N,
*, in]``, so the same module serves the collector (``[N, obs]``), a replay batch (``[N, B,
obs]``) and batched evaluation episodes (``[N, E, obs]``); with N = 1 the run dimension may be
left out, so one run is a drop-in single network. The run count is read from the
weights at each call, so TorchRL's losses can swap in a member's slice of them (``[1, ...]``)
or vmap over stacked copies (TD3's twin critics, AAC's snapshot ring) like any parameters.

Batched matmul rather than ``MultiAgentMLP(share_params=False)`` / ``torch.vmap`` over stacked
``nn.Linear`` parameters: measured on two CPU cores (``benchmarks/update_speed.py``,
docs/training.md) the vmapped MLP costs several times more per call at small widths, where
the per-operator dispatch dominates; both compute the same products.

Each member is initialised as an ``nn.Linear`` of torchrl's ``MLP`` would be under that
member's seed (:func:`stack_mlps`), so member ``n`` starts from exactly the weights a single
run with the same seed starts from.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import torch
from torch import nn

MEMBER_PARAM_NDIM = 3
"""Dimensions of one member's weight ``[1, in, out]`` and bias ``[1, 1, out]``: a tensor of a
stacked layer (possibly stacked again by a loss, e.g. ``[2, N, in, out]`` for TD3's twins) has
its run dimension at ``ndim - MEMBER_PARAM_NDIM``."""


class BatchedLinear(nn.Module):
    """N independent affine maps ``x[n] @ weight[n] + bias[n]``, one ``baddbmm``."""

    def __init__(self, weight: torch.Tensor, bias: torch.Tensor) -> None:
        super().__init__()
        if weight.ndim != 3 or bias.shape != (weight.shape[0], 1, weight.shape[2]):
            raise ValueError(
                f"weight must be [N, in, out] and bias [N, 1, out]; got {tuple(weight.shape)} "
                f"and {tuple(bias.shape)}"
            )
        self.weight = nn.Parameter(weight)
        self.bias = nn.Parameter(bias)

    @property
    def in_features(self) -> int:
        return self.weight.shape[1]

    @property
    def out_features(self) -> int:
        return self.weight.shape[2]

    def forward(self, x: torch.Tensor) -> torch.Tensor:
        runs = self.weight.shape[0]
        # One run accepts any batch shape (a population of one is a drop-in single network).
        if runs > 1 and x.shape[0] != runs:
            raise ValueError(
                f"input of shape {tuple(x.shape)} has no leading run dimension of size {runs}"
            )
        flat = x.reshape(runs, -1, x.shape[-1])
        out = torch.baddbmm(self.bias, flat, self.weight)
        return out.reshape(*x.shape[:-1], self.out_features)


class BatchedMLP(nn.Sequential):
    """An MLP over N runs; positional inputs are concatenated on the last dimension (as
    torchrl's ``MLP`` does, so a critic reads ``observation`` and ``action`` alike)."""

    def forward(self, *inputs: torch.Tensor) -> torch.Tensor:
        x = inputs[0] if len(inputs) == 1 else torch.cat(inputs, -1)
        return super().forward(x)


def stack_mlps(mlps: Sequence[nn.Sequential]) -> BatchedMLP:
    """One :class:`BatchedMLP` holding the given (identically shaped) MLPs as its N members.

    Linear layers are stacked (weights transposed to ``[in, out]``); every other layer
    (activations) is taken from the first MLP and must hold no parameters.
    """
    layers = []
    for position, layer in enumerate(mlps[0]):
        if isinstance(layer, nn.Linear):
            members = [mlp[position] for mlp in mlps]
            weight = torch.stack([m.weight.detach().T for m in members]).contiguous()
            bias = torch.stack([m.bias.detach() for m in members]).unsqueeze(1)
            layers.append(BatchedLinear(weight, bias))
        elif any(True for _ in layer.parameters()):
            raise ValueError(f"cannot stack layer {layer!r}: only Linear layers hold parameters")
        else:
            layers.append(layer)
    return BatchedMLP(*layers)


def run_dim(tensor: torch.Tensor) -> int:
    """The run dimension of a stacked layer's parameter (or of a same-shaped optimiser state)."""
    return tensor.ndim - MEMBER_PARAM_NDIM


_STACKED_STATE_KEYS = ("exp_avg", "exp_avg_sq", "max_exp_avg_sq")
"""Per-parameter optimiser state shaped like its parameter (Adam's moments)."""


def _is_stacked(key: str, value: Any) -> bool:
    """Whether a state entry is a stacked layer's parameter (or its optimiser moment)."""
    if not isinstance(value, torch.Tensor) or value.ndim < MEMBER_PARAM_NDIM:
        return False
    return key in _STACKED_STATE_KEYS or key.endswith((".weight", ".bias"))


def member_state(state: Any, member: int, key: str = "") -> Any:
    """Member ``member``'s slice of a population's ``state_dict`` (nested dicts and lists):
    every stacked tensor narrowed to that run (a run dimension of size 1, i.e. the state of a
    population of one), everything else (counters, Adam's step, bounds) as it is."""
    if isinstance(state, Mapping):
        return {k: member_state(v, member, str(k)) for k, v in state.items()}
    if isinstance(state, list):
        return [member_state(v, member, key) for v in state]
    if _is_stacked(key, state):
        return state.narrow(run_dim(state), member, 1).clone()
    return state


def stack_member_states(states: Sequence[Any], key: str = "") -> Any:
    """The inverse of :func:`member_state`: one population's state from its members' (each a
    population of one's), stacked tensors concatenated along their run dimension.

    Entries that are not stacked (counters, Adam's step, bounds) are shared by a population:
    they must agree, or the members could not go on in lockstep.
    """
    first = states[0]
    if isinstance(first, Mapping):
        for other in states[1:]:
            if other.keys() != first.keys():
                raise ValueError(f"member states differ in their entries at {key or 'the top'}")
        return {k: stack_member_states([s[k] for s in states], str(k)) for k in first}
    if isinstance(first, list):
        return [stack_member_states(parts, key) for parts in zip(*states)]
    if _is_stacked(key, first):
        return torch.cat(list(states), dim=run_dim(first))
    for other in states[1:]:
        same = torch.equal(first, other) if isinstance(first, torch.Tensor) else first == other
        if not same:
            raise ValueError(
                f"{key}: members disagree ({first!r} vs {other!r}); a population's members "
                "must come from runs at the same stage of training"
            )
    return first
