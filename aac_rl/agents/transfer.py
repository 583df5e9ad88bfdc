"""A run's trained networks, and a fresh run started from them (a transfer).

A transfer (paper Figs. 6-8: a policy tested, or re-trained, on another task) starts from what
a source run learnt, not from where its optimiser was: the source's online networks (actor,
critics, adInfoHRL's option network) are loaded into a fresh agent, every target network and
AAC critic snapshot starts as a copy of the network it follows — the state a run is built
in; only targets the policy acts through (adInfoHRL's gating) are loaded as trained — and the
optimisers, the exploration schedule and the update counters start afresh, as in a
fine-tuning from published weights. So the networks alone (1-9 MB per run at 400-300, a fraction
of a checkpoint) are all a transfer reads, and sources trained for different numbers
of updates can be re-trained side by side in one population.

Both functions work on an agent's ``state_dict`` (a population of one's, for a population
agent), so they serve every agent whose networks live in its ``"loss"`` module's state.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

COPY_PREFIXES = ("target_", "snapshot_")
"""Loss entries that copy another network: TorchRL's target parameters (``target_<name>``)
and AAC's critic-snapshot ring (``snapshot_<name>``, one more leading dimension)."""


def trained_networks(state: dict[str, Any], names: Sequence[str]) -> dict[str, Any]:
    """The entries of ``state["loss"]`` that belong to the networks ``names`` (e.g.
    ``actor_network_params``), as ``{"loss": {...}}``."""
    prefixes = tuple(f"{name}." for name in names)
    return {"loss": {k: v for k, v in state["loss"].items() if k.startswith(prefixes)}}


def start_from(fresh: dict[str, Any], networks: dict[str, Any], names: Sequence[str],
               acting_targets: Sequence[str] = ()) -> dict[str, Any]:
    """``fresh`` (a newly built agent's state) with the trained ``networks`` (those of
    :func:`trained_networks` for the same ``names``) loaded, and every target and snapshot
    entry set to a copy of the network it copies.

    ``acting_targets`` names target networks the policy acts through (adInfoHRL's gating scores
    its options with the target critic and heads): when ``networks`` holds them they are
    loaded as trained, so the loaded policy is the trained one; networks saved without them
    (older runs) start them as copies, as any other target.

    Raises:
        KeyError: ``networks`` lacks an entry of the fresh agent's networks, or has one they
            lack (a source of another algorithm).
        ValueError: an entry's shape differs (other network sizes, or another option count).
    """
    loss, trained = dict(fresh["loss"]), networks["loss"]
    expected = trained_networks(fresh, names)["loss"].keys()
    optional = trained_networks(fresh, acting_targets)["loss"].keys()
    if not expected <= trained.keys() <= expected | optional:
        missing = sorted(expected - trained.keys())
        extra = sorted(trained.keys() - expected - optional)
        raise KeyError(f"the networks do not match: missing {missing}, unexpected {extra}")
    for key, value in loss.items():
        source = trained.get(key, trained.get(_copied(key)))
        if source is None:  # the loss's own buffers (action bounds, gamma) stay as built
            continue
        if source.shape != value.shape[value.ndim - source.ndim:]:
            raise ValueError(f"{key}: trained shape {tuple(source.shape)}, this agent's "
                             f"{tuple(value.shape)}")
        loss[key] = source.expand_as(value).clone()
    return {**fresh, "loss": loss}


def _copied(key: str) -> str:
    """The entry that ``key`` copies (``target_actor_network_params.x`` ->
    ``actor_network_params.x``); ``key`` itself when it copies nothing."""
    for prefix in COPY_PREFIXES:
        if key.startswith(prefix):
            return key.removeprefix(prefix)
    return key
