"""What an experiment suite is: a grid of training runs and the transfers built on them.

An experiment preset (``configs/experiment/*.yaml``) names algorithms (each a list of ``aac-rl
train`` overrides), tasks (``env`` presets), contact settings (``setting`` presets), seeds and the
frame budget of a learning curve; each transfer names a source (task, setting) and a target. The
spec is validated here as a whole, before a single config is composed, so that a typo fails with
the field's name instead of half-way through a suite that runs for days.
"""

from __future__ import annotations

import os
import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace
from typing import Any

_NAME = re.compile(r"^[A-Za-z0-9][A-Za-z0-9_.-]*$")
"""Labels become folder names: no path separators, no spaces, no leading dot."""

GRID_KEYS = frozenset({
    "env", "setting", "env.n_pegs", "env.friction", "env.clearance_mm", "seed", "total_frames",
    "init_from", "output_dir", "resume", "progress",
})
"""Keys the suite sets for each run itself; an override of one would silently break the grid."""


@dataclass(frozen=True)
class Condition:
    """One environment condition: a task preset (``env=...``) and a setting (``setting=...``)."""

    task: str
    setting: str

    @property
    def label(self) -> str:
        return f"{self.task}_{self.setting}"

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str) -> Condition:
        _require_keys(data, {"task", "setting"}, where)
        return cls(
            task=_name(data["task"], f"{where}.task"),
            setting=_name(data["setting"], f"{where}.setting"),
        )


@dataclass(frozen=True)
class TransferSpec:
    """Train on ``source``; then test the policy on ``target`` and re-train it there, next to a
    from-scratch baseline on ``target`` with the same frame budget (paper Figs. 6-8)."""

    name: str
    source: Condition
    target: Condition
    figure: str
    """Transfers that share a figure are drawn as its panels (the paper groups them so)."""
    algorithms: tuple[str, ...] = ()
    """Labels of the suite's algorithms whose policies are transferred; empty = all of them.
    A transfer costs a re-train per algorithm and seed (and a from-scratch run where the suite
    has no learning curve on the target), so a small machine may afford it for some
    algorithms only."""
    retrain_overrides: tuple[str, ...] = ()
    """``aac-rl train`` overrides for this transfer's re-trains only -- how to re-train, e.g.
    ``transfer_learning_starts=1000`` (the source policy fills the buffer before the first
    update) or ``transfer_critic_warmup=2000`` (the critics refit before the actor moves);
    its tests and from-scratch baselines are unchanged. The target stays
    ``target``: env and setting keys are refused."""

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str) -> TransferSpec:
        _require_keys(data, {"name", "source", "target"}, where,
                      optional={"figure", "algorithms", "retrain_overrides"})
        name = _name(data["name"], f"{where}.name")
        source = Condition.from_dict(data["source"], f"{where}.source")
        target = Condition.from_dict(data["target"], f"{where}.target")
        if source == target:
            raise ValueError(f"{where}: source and target are both {source.label}; a transfer "
                             "needs a different target")
        figure = _name(data.get("figure") or name, f"{where}.figure")
        algorithms = tuple(_name(a, f"{where}.algorithms")
                           for a in _sequence(data.get("algorithms", ()), f"{where}.algorithms"))
        retrain_overrides = _overrides(data.get("retrain_overrides", ()),
                                       f"{where}.retrain_overrides", reserved=GRID_KEYS)
        if any(override_key(o).startswith("env.") for o in retrain_overrides):
            raise ValueError(f"{where}.retrain_overrides: {list(retrain_overrides)} changes the "
                             f"env; the target is {target.label} (give it as the target instead)")
        return cls(name=name, source=source, target=target, figure=figure, algorithms=algorithms,
                   retrain_overrides=retrain_overrides)


TRANSFER_MODES = ("test", "retrain")
"""A transfer's policy tested on its target as it is, or re-trained there (paper Figs. 6-8)."""
CLAIM_SCORES = ("auc", "final", "retention")
"""Per-seed scores a claim compares (:mod:`aac_rl.experiments.claims`): ``auc`` = the mean
success rate over all evaluations (sample efficiency: area under the curve), ``final`` = over
the last ones, ``retention`` = final minus the best window before (stability: 0 keeps what it
learnt)."""
CLAIM_MODES = ("train", "test", "retrain", "scratch")


@dataclass(frozen=True)
class ClaimSpec:
    """A claim of the paper the suite can decide: the ``better`` algorithms score higher than
    the ``than`` ones, judged separately on each task (learning curves, pooled over
    ``settings``) or on each transfer's target (``mode`` test / retrain / scratch). On a
    transfer's target the two groups may be run in different ways (``than_mode``), so that
    one algorithm can be set against itself: re-trained against from scratch asks whether a
    transferred policy is worth starting from.

    Its form is validated with the suite; the names it uses are checked when it is judged,
    so that a suite trimmed on the command line (``algorithms=[td3]``) still runs,
    and its report lists the claims it cannot judge and why."""

    name: str
    text: str
    """The claim in words, with where the paper makes it."""
    better: tuple[str, ...]
    than: tuple[str, ...]
    score: str
    mode: str = "train"
    than_mode: str | None = None
    """How the ``than`` group's runs were made, if not as the ``better`` group's (``mode``)."""
    tasks: tuple[str, ...] = ()
    """Learning-curve tasks to judge on (``mode: train``); empty = all of the suite's."""
    settings: tuple[str, ...] = ()
    """Settings pooled within each task (``mode: train``); empty = all of the suite's."""
    transfers: tuple[str, ...] = ()
    """Transfers whose targets to judge on (the other modes); empty = all of the suite's."""
    trend: bool = False
    """The claim is that the advantage *grows* from the first task (transfer) judged on to
    the last, e.g. "increasingly so from one to three pegs"."""

    @classmethod
    def from_dict(cls, data: Mapping[str, Any], where: str) -> ClaimSpec:
        _require_keys(data, {"name", "text", "better", "than", "score"}, where,
                      optional={"mode", "than_mode", "tasks", "settings", "transfers", "trend"})

        def names(key: str, required: bool = False) -> tuple[str, ...]:
            items = tuple(_name(v, f"{where}.{key}")
                          for v in _sequence(data.get(key, ()), f"{where}.{key}"))
            if required and not items:
                raise ValueError(f"{where}.{key} must name at least one algorithm")
            return items

        better, than = names("better", required=True), names("than", required=True)
        score, mode = data["score"], data.get("mode", "train")
        than_mode = data.get("than_mode") or None
        if score not in CLAIM_SCORES:
            raise ValueError(f"{where}.score={score!r} is invalid; allowed: {CLAIM_SCORES}")
        if mode not in CLAIM_MODES:
            raise ValueError(f"{where}.mode={mode!r} is invalid; allowed: {CLAIM_MODES}")
        transfer_modes = tuple(m for m in CLAIM_MODES if m != "train")
        if than_mode is not None and (mode == "train" or than_mode not in transfer_modes):
            raise ValueError(f"{where}.than_mode={than_mode!r} is invalid with mode {mode}; "
                             f"allowed: one of {transfer_modes}, with mode one of them too "
                             "(the two groups are judged on the same transfer targets)")
        if than_mode == mode:
            than_mode = None
        if than_mode is None and set(better) & set(than):
            raise ValueError(f"{where}: {sorted(set(better) & set(than))} both in better and "
                             "than; a claim compares two disjoint groups (or one run two "
                             "ways: than_mode)")
        if "test" in (mode, than_mode) and score != "final":
            raise ValueError(f"{where}.score={score!r} with a test: a test is one "
                             "evaluation; allowed: final")
        if mode == "train" and data.get("transfers"):
            raise ValueError(f"{where}.transfers is for the transfer modes; mode is train")
        if mode != "train" and (data.get("tasks") or data.get("settings")):
            raise ValueError(f"{where}.tasks/settings are for mode train; mode is {mode}")
        trend = data.get("trend", False)
        if not isinstance(trend, bool):
            raise ValueError(f"{where}.trend={trend!r} is invalid; allowed: true or false")
        listed = names("tasks") if mode == "train" else names("transfers")
        if trend and len(listed) == 1:
            raise ValueError(f"{where}.trend: a trend needs at least two "
                             f"{'tasks' if mode == 'train' else 'transfers'}, got {list(listed)}")
        return cls(name=_name(data["name"], f"{where}.name"), text=str(data["text"]),
                   better=better, than=than, score=score, mode=mode, than_mode=than_mode,
                   tasks=names("tasks"),
                   settings=names("settings"), transfers=names("transfers"), trend=trend)

    @property
    def modes(self) -> tuple[str, str]:
        """How the ``better`` and the ``than`` group's runs were made."""
        return self.mode, self.than_mode or self.mode

    def pairs(self) -> list[tuple[str, str]]:
        """The (better, than) algorithm pairs reported beside the pooled verdict: every pair,
        or, for one group run two ways, each algorithm against itself."""
        if self.than_mode is not None and self.better == self.than:
            return [(a, a) for a in self.better]
        return [(a, b) for a in self.better for b in self.than]

    def strata(self, suite: SuiteSpec) -> tuple[str, ...]:
        """What the claim is judged on one by one: tasks, or transfers (the suite's, in its
        order, unless the claim lists its own)."""
        if self.mode == "train":
            return self.tasks or suite.tasks
        return self.transfers or tuple(t.name for t in suite.transfers)

    def missing(self, suite: SuiteSpec) -> list[str]:
        """The names the claim uses that ``suite`` does not have (empty: it can be judged)."""
        have = {"algorithm": set(suite.algorithms), "task": set(suite.tasks),
                "setting": set(suite.settings), "transfer": {t.name for t in suite.transfers}}
        used = [("algorithm", a) for a in (*self.better, *self.than)]
        used += [("task", t) for t in self.tasks] + [("setting", s) for s in self.settings]
        used += [("transfer", t) for t in self.transfers]
        out = [f"{kind} {name}" for kind, name in used if name not in have[kind]]
        runs_in = {"test": "test", "retrain": "retrain", "scratch": "retrain"}
        for mode in dict.fromkeys(runs_in[m] for m in self.modes if m in runs_in):
            if mode not in suite.transfer_modes:
                out.append(f"transfer mode {mode}")
        if not self.strata(suite):
            out.append("learning curves" if self.mode == "train" else "transfers")
        if self.trend and len(self.strata(suite)) < 2:
            out.append("two tasks to compare" if self.mode == "train" else "two transfers")
        return out


@dataclass(frozen=True)
class SuiteSpec:
    """A validated experiment preset."""

    name: str
    algorithms: Mapping[str, tuple[str, ...]]
    """Label -> ``aac-rl train`` overrides, e.g. ``aac_k5: [algo=aac, algo.num_snapshots=5]``."""
    seeds: tuple[int, ...]
    frames: int
    """Frames of every learning-curve run and of every transfer's source run (paper: 1e5)."""
    tasks: tuple[str, ...] = ()
    """Env presets of the learning curves (single, dual, triple); may be empty for a suite
    of transfers only."""
    settings: tuple[str, ...] = ()
    """Setting presets of the learning curves (f05_c1, f05_c05, f10_c1)."""
    transfers: tuple[TransferSpec, ...] = ()
    transfer_frames: int = 50_000
    """Frames of each re-train and from-scratch run on a transfer target (paper: 5e4)."""
    transfer_modes: tuple[str, ...] = TRANSFER_MODES
    """What each transfer runs: ``test`` (the source policy on the target as it is) and
    ``retrain`` (re-trained there, beside a from-scratch baseline with the same budget). A
    test costs a few evaluation episodes, a re-train one or two training runs per seed (the
    baseline is a learning curve's start where the suite has one), so a small machine may run
    the tests of every transfer first."""
    overrides: tuple[str, ...] = ()
    """Overrides applied to every run after the algorithm's (e.g. smaller networks)."""
    description: str = ""
    claims: tuple[ClaimSpec, ...] = ()
    """The paper's claims that ``aac-rl plot`` gives a verdict on."""

    @property
    def curves(self) -> tuple[Condition, ...]:
        """The (task, setting) grid of the learning curves."""
        return tuple(Condition(t, s) for t in self.tasks for s in self.settings)

    def select(self, labels: Sequence[str]) -> SuiteSpec:
        """The suite cut down to the algorithms ``labels`` (``aac-rl suite|plot
        'algorithms=[td3,aac_k5]'``), in the preset's order: a transfer keeps the selected of
        its algorithms and is dropped if it has none. This is how a suite is run in parts (one
        algorithm per lane, say) and how part of a folder is reported; the runs it keeps are
        the whole suite's, folder for folder. Claims are kept: those naming an algorithm left
        out are reported as not judged, with the missing names."""
        where = "algorithms"
        labels = [_name(label, where) for label in _sequence(labels, where)]
        unknown = sorted(set(labels) - set(self.algorithms))
        if not labels or unknown:
            raise ValueError(f"{where}={labels} is invalid: {unknown or 'empty'}; allowed: a "
                             f"non-empty list of experiment.algorithms {list(self.algorithms)}")
        transfers = []
        for transfer in self.transfers:
            if not transfer.algorithms:
                transfers.append(transfer)  # all of the suite's, i.e. the selected ones
                continue
            kept = tuple(a for a in transfer.algorithms if a in labels)
            if kept:
                transfers.append(replace(transfer, algorithms=kept))
        if not self.tasks and not transfers:
            raise ValueError(f"{where}={labels}: none of experiment.transfers moves their "
                             "policies and the suite has no learning curves; it would run nothing")
        return replace(self, transfers=tuple(transfers),
                       algorithms={a: o for a, o in self.algorithms.items() if a in labels})

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> SuiteSpec:
        where = "experiment"
        _require_keys(
            data,
            {"name", "algorithms", "seeds", "frames"},
            where,
            optional={"tasks", "settings", "transfers", "transfer_frames", "transfer_modes",
                      "overrides", "description", "claims"},
        )
        algorithms = data["algorithms"]
        if not isinstance(algorithms, Mapping) or not algorithms:
            raise ValueError(f"{where}.algorithms must be a non-empty mapping label -> overrides, "
                             f"got {algorithms!r}")
        algorithms = {
            _name(label, f"{where}.algorithms key"):
                _overrides(o, f"{where}.algorithms.{label}", reserved=GRID_KEYS)
            for label, o in algorithms.items()
        }
        seeds = _sequence(data["seeds"], f"{where}.seeds")
        if not seeds or not all(isinstance(s, int) and s >= 0 for s in seeds):
            raise ValueError(f"{where}.seeds must be a non-empty list of ints >= 0, got {seeds!r}")
        if len(set(seeds)) != len(seeds):
            raise ValueError(f"{where}.seeds has duplicates: {seeds!r}")
        tasks = tuple(_name(t, f"{where}.tasks") for t in _sequence(data.get("tasks", ()),
                                                                   f"{where}.tasks"))
        settings = tuple(_name(s, f"{where}.settings") for s in _sequence(data.get("settings", ()),
                                                                          f"{where}.settings"))
        if bool(tasks) != bool(settings):
            raise ValueError(f"{where}.tasks={list(tasks)} and {where}.settings={list(settings)}: "
                             "learning curves need both (or neither, for a transfer-only suite)")
        transfers = tuple(
            TransferSpec.from_dict(t, f"{where}.transfers[{i}]")
            for i, t in enumerate(_sequence(data.get("transfers", ()), f"{where}.transfers"))
        )
        for i, transfer in enumerate(transfers):
            unknown = sorted(set(transfer.algorithms) - set(algorithms))
            if unknown:
                raise ValueError(f"{where}.transfers[{i}].algorithms: {unknown} not in "
                                 f"{where}.algorithms {sorted(algorithms)}")
        names = [t.name for t in transfers]
        if len(set(names)) != len(names):
            raise ValueError(f"{where}.transfers: names must be unique, got {names}")
        modes = tuple(_sequence(data.get("transfer_modes", TRANSFER_MODES),
                                f"{where}.transfer_modes"))
        if not modes or len(set(modes)) != len(modes) or not set(modes) <= set(TRANSFER_MODES):
            raise ValueError(f"{where}.transfer_modes={list(modes)} is invalid: a non-empty list "
                             f"of distinct modes from {list(TRANSFER_MODES)}")
        if not tasks and not transfers:
            raise ValueError(f"{where}: neither learning curves (tasks x settings) nor transfers; "
                             "the suite would run nothing")
        claims = tuple(
            ClaimSpec.from_dict(c, f"{where}.claims[{i}]")
            for i, c in enumerate(_sequence(data.get("claims", ()), f"{where}.claims"))
        )
        claim_names = [c.name for c in claims]
        if len(set(claim_names)) != len(claim_names):
            raise ValueError(f"{where}.claims: names must be unique, got {claim_names}")
        return cls(
            name=_name(data["name"], f"{where}.name"),
            algorithms=algorithms,
            seeds=tuple(seeds),
            frames=_positive_int(data["frames"], f"{where}.frames"),
            tasks=tasks,
            settings=settings,
            transfers=transfers,
            transfer_frames=_positive_int(data.get("transfer_frames", 50_000),
                                          f"{where}.transfer_frames"),
            transfer_modes=modes,
            overrides=_overrides(data.get("overrides", ()), f"{where}.overrides",
                                 reserved=GRID_KEYS | {"algo"}),
            description=str(data.get("description", "")),
            claims=claims,
        )


@dataclass(frozen=True)
class SuiteConfig:
    """How ``aac-rl suite`` runs a spec (the top-level keys of ``configs/suite.yaml``)."""

    output_dir: str
    results_dir: str | None = None
    """Where finished runs' small artefacts are kept (:mod:`aac_rl.experiments.archive`), and
    read back as finished when their run folder is gone; None keeps nothing."""
    jobs: int = 1
    """Runs in flight at once (local worker processes, or Ray tasks)."""
    backend: str = "local"
    """``local`` (a process pool on this machine) or ``ray`` (a Ray cluster)."""
    ray_address: str | None = None
    """``ray.init(address=...)``: ``auto`` joins a running cluster; null starts a local one of
    ``jobs x threads_per_job`` CPUs (so ``jobs`` runs at a time, as locally) for the suite."""
    threads_per_job: int = 1
    """Torch intra-op threads per job; jobs, not threads, are the unit of parallelism."""
    population_size: int = 10
    """Runs that differ only in their seed train together, up to this many per process (one
    job); 1 trains every run in its own process."""
    keep_checkpoints: bool = True
    """False deletes a run's checkpoints and replay buffer (its resume state; a population's
    once all its members finished) from ``output_dir`` as soon as it finishes, so that a long
    suite needs disk for the runs in flight only. Results, ``networks.pt`` and the logs stay;
    such a run cannot be extended to more frames."""
    dry_run: bool = False
    """List the planned runs and their state (new / resume / done), run nothing."""

    BACKENDS = ("local", "ray")

    def __post_init__(self) -> None:
        if not isinstance(self.output_dir, str) or not self.output_dir:
            raise ValueError(f"output_dir must be a folder path, got {self.output_dir!r}")
        if self.results_dir is not None and (not isinstance(self.results_dir, str)
                                             or not self.results_dir):
            raise ValueError(f"results_dir must be a folder path or null, got "
                             f"{self.results_dir!r}")
        if self.results_dir is not None and (
                os.path.abspath(self.results_dir) == os.path.abspath(self.output_dir)):
            raise ValueError(f"results_dir={self.results_dir!r} is the output_dir; give the "
                             "kept results their own folder (or results_dir=null)")
        _positive_int(self.jobs, "jobs")
        _positive_int(self.threads_per_job, "threads_per_job")
        _positive_int(self.population_size, "population_size")
        if not isinstance(self.keep_checkpoints, bool):
            raise ValueError(f"keep_checkpoints must be true or false, got "
                             f"{self.keep_checkpoints!r}")
        if self.backend not in self.BACKENDS:
            raise ValueError(f"backend={self.backend!r} is invalid; allowed: {self.BACKENDS}")


def _require_keys(data: Any, required: set[str], where: str,
                  optional: frozenset[str] | set[str] = frozenset()) -> None:
    if not isinstance(data, Mapping):
        raise ValueError(f"{where} must be a mapping, got {data!r}")
    missing = sorted(required - set(data))
    unknown = sorted(set(data) - required - set(optional))
    if missing:
        raise ValueError(f"{where} is missing key(s) {missing}")
    if unknown:
        raise ValueError(f"unknown key(s) {unknown} in {where}; "
                         f"valid keys: {sorted(required | set(optional))}")


def _name(value: Any, where: str) -> str:
    if not isinstance(value, str) or not _NAME.match(value):
        raise ValueError(f"{where}={value!r} is invalid; allowed: a name of letters, digits, "
                         "'_', '.', '-' (it becomes a folder name)")
    return value


def _sequence(value: Any, where: str) -> list[Any]:
    if isinstance(value, (str, bytes)) or not isinstance(value, Sequence):
        raise ValueError(f"{where} must be a list, got {value!r}")
    return list(value)


def override_key(override: str) -> str:
    """``+algo.tau=0.01`` -> ``algo.tau``: the config key a Hydra override sets."""
    return override.split("=", 1)[0].lstrip("+~")


def _overrides(value: Any, where: str, reserved: frozenset[str]) -> tuple[str, ...]:
    items = _sequence(value, where)
    for item in items:
        if not isinstance(item, str) or "=" not in item:
            raise ValueError(f"{where}: {item!r} is not a key=value override")
        if override_key(item) in reserved:
            raise ValueError(f"{where}: {item!r} sets {override_key(item)!r}, which the suite "
                             f"sets per run; reserved keys: {sorted(reserved)}")
    return tuple(items)


def _positive_int(value: Any, where: str) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < 1:
        raise ValueError(f"{where}={value!r} is invalid; allowed: an int >= 1")
    return value
