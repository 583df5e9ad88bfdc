"""Suites train the runs that differ only in their seed as populations.

After planning, the unfinished training runs of a suite are grouped: runs of the same kind
(train, re-train, from scratch) and state (new or resumed) whose configs are equal except for
the seed, the run folder and the ``init_from`` source form one :class:`Population` (at most
``population_size`` members; one for an algorithm that does not train populations: adInfoHRL),
trained in one process by :func:`~aac_rl.train.trainer.train_population`. Each member still
writes its own run folder, so planning, skipping, resuming, plots and the transfers built on a
member see single runs.

The population's checkpoint (the stacked agent and the replay buffer of all members, what a
resume reads) lives beside the member folders, in their common parent, under a name that lists
the members' folders, so two populations of the same parent never share one.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from omegaconf import DictConfig, OmegaConf

from aac_rl.experiments.plan import Ticket
from aac_rl.train.config import algorithm_config_from_dict

_MEMBER_KEYS = ("seed", "output_dir", "init_from", "progress")
"""Config keys in which the members of one population may differ."""


@dataclass(frozen=True)
class Population:
    """Training tickets run as one population (one process, one ``train_population`` call)."""

    tickets: tuple[Ticket, ...]

    @property
    def ids(self) -> list[str]:
        return [ticket.id for ticket in self.tickets]

    @property
    def state(self) -> str:
        return self.tickets[0].state

    @property
    def threads(self) -> int:
        return self.tickets[0].threads

    @property
    def path(self) -> Path:
        """Where the population's checkpoint goes: its only member's folder, or the members'
        common parent."""
        paths = [ticket.path for ticket in self.tickets]
        if len(paths) == 1:
            return Path(paths[0])
        return Path(os.path.commonpath(paths))

    @property
    def checkpoint_name(self) -> str | None:
        """``None`` for one member (its own ``checkpoint.pt``); else named by the members."""
        if len(self.tickets) == 1:
            return None
        folders = [str(Path(t.path).relative_to(self.path)).replace(os.sep, "_")
                   for t in self.tickets]
        return f"population-{'-'.join(folders)}.pt"


Unit = Ticket | Population
"""What a backend runs in one process: a single ticket (a test) or a population."""


def unit_ids(unit: Unit) -> list[str]:
    return unit.ids if isinstance(unit, Population) else [unit.id]


def unit_sources(unit: Unit) -> set[str]:
    """Ids of the runs outside ``unit`` whose results it needs first."""
    tickets = unit.tickets if isinstance(unit, Population) else (unit,)
    sources = {t.job.source for t in tickets if t.job.source is not None}
    return sources - set(unit_ids(unit))


def group_populations(tickets: Sequence[Ticket], population_size: int) -> list[Unit]:
    """The tickets as units: training runs grouped into populations of up to
    ``population_size``, tests alone; every unit after the units holding its sources."""
    groups: dict[tuple, list[Ticket]] = {}
    units: list[Unit | list[Ticket]] = []
    for ticket in tickets:
        if ticket.job.kind == "test" or population_size == 1:
            units.append(ticket)
            continue
        config = OmegaConf.create(ticket.config_yaml)
        size = population_size if algorithm_config_from_dict(config.algo).trains_populations else 1
        key = (ticket.job.kind, ticket.state, _shared_config(config))
        group = groups.get(key)
        if group is None or len(group) == size:
            group = groups[key] = []
            units.append(group)
        group.append(ticket)
    grouped = [Population(tuple(u)) if isinstance(u, list) else u for u in units]
    return _sources_first(grouped)


def _shared_config(config: DictConfig) -> str:
    for key in _MEMBER_KEYS:
        config.pop(key, None)
    return OmegaConf.to_yaml(config, sort_keys=True)


def _sources_first(units: list[Unit]) -> list[Unit]:
    """Order ``units`` so that each comes after every unit holding one of its sources."""
    owner = {run_id: index for index, unit in enumerate(units) for run_id in unit_ids(unit)}
    ordered: list[Unit] = []
    placed: set[int] = set()

    def place(index: int) -> None:
        if index in placed:
            return
        placed.add(index)
        for source in sorted(unit_sources(units[index])):
            if source in owner:
                place(owner[source])
        ordered.append(units[index])

    for index in range(len(units)):
        place(index)
    return ordered
