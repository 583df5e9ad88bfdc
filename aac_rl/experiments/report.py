"""``aac-rl plot``: a suite folder -> learning-curve and transfer figures plus a results table.

Per task of the learning curves it also aggregates the final success rates over the settings
with rliable (IQM, optimality gap, probability of improvement over a baseline, each with its
stratified-bootstrap interval) and draws their performance profiles.

Everything is read from the folder: the spec from ``suite.json`` and the runs it implies, the
evaluations from each run's files. So the report of a finished suite can be rebuilt at any time,
and that of a running one shows what is there so far.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Any

from aac_rl.envs import PAPER_SETTINGS
from aac_rl.experiments.claims import claims_section, judge
from aac_rl.experiments.grid import Job, expand, runs_of
from aac_rl.experiments.manifest import read_manifest
from aac_rl.experiments.plots import Panel, Series, plot_panels
from aac_rl.experiments.results import load_curves, load_tests
from aac_rl.experiments.spec import ClaimSpec, Condition, SuiteSpec
from aac_rl.experiments.stats import performance_profiles
from aac_rl.experiments.tables import (
    RETURN,
    SUCCESS,
    TableOptions,
    aggregate_columns,
    aggregate_rows,
    columns,
    markdown_table,
    success_matrix,
    table_row,
)
from aac_rl.validation import check_int

REPORT_NAME = "results.md"
MODE_LABELS = {"test": "tested", "retrain": "re-trained", "scratch": "from scratch"}
"""The three ways to a transfer target, in the order of the table rows."""
BASELINE = "td3"
"""The algorithm the aggregate tables compare every other one with (if the suite has it;
otherwise its first algorithm)."""
PROFILE_THRESHOLDS = tuple(i / 20 for i in range(21))
"""Final success rates τ at which a performance profile counts the runs scoring above τ."""


@dataclass(frozen=True)
class ReportConfig:
    """The keys of ``configs/plot.yaml``."""

    suite_dir: str
    output_dir: str | None = None
    """Where figures and ``results.md`` go (default: ``<suite_dir>/report``)."""
    metrics: tuple[str, ...] = (RETURN, SUCCESS)
    """One figure per metric and task (and per transfer figure)."""
    table: TableOptions = field(default_factory=TableOptions)
    max_frames: int | None = None
    """Use the evaluations up to this many frames only: compares runs at an equal budget, e.g.
    the first half of a suite that is being extended, or the paper's budget of a longer one."""

    def __post_init__(self) -> None:
        if self.max_frames is not None:
            check_int("max_frames", self.max_frames, 1)

    @classmethod
    def from_dict(cls, data: Mapping[str, Any]) -> ReportConfig:
        data = dict(data)
        table_keys = set(TableOptions.__dataclass_fields__)
        known = {"suite_dir", "output_dir", "metrics", "max_frames"} | table_keys
        unknown = sorted(set(data) - known)
        if unknown:
            raise ValueError(f"unknown key(s) {unknown} in the plot config; valid: {sorted(known)}")
        metrics = tuple(data.pop("metrics", cls.metrics))
        if not metrics or not all(isinstance(m, str) and m for m in metrics):
            raise ValueError(f"metrics must be a non-empty list of metric names, got {metrics!r}")
        table = TableOptions(**{k: data.pop(k) for k in table_keys & set(data)})
        return cls(metrics=metrics, table=table, **data)

    @property
    def report_dir(self) -> Path:
        return Path(self.output_dir) if self.output_dir else Path(self.suite_dir) / "report"


@dataclass(frozen=True)
class _Group:
    """The runs behind one line of a figure and one row of a table."""

    label: str
    algorithm: str
    kind: str
    jobs: list[Job]


def make_report(config: ReportConfig, spec: SuiteSpec | None = None) -> list[Path]:
    """Write the figures and ``results.md``; returns their paths (the table last). The runs
    are those of ``spec``, by default the folder's own (``suite.json``)."""
    suite_dir = Path(config.suite_dir)
    spec = spec or read_manifest(suite_dir)
    jobs = expand(spec)
    out = config.report_dir
    figures: list[Path] = []
    lines = [f"# Results: {spec.name}\n", *([f"{spec.description}\n"] if spec.description else []),
             _legend(config.table)]

    def group(label: str, algorithm: str, kind: str, condition: Condition,
              transfer: str | None = None) -> _Group:
        return _Group(label, algorithm, kind,
                      runs_of(jobs, spec, kind, algorithm, condition, transfer))

    def section(title: str, groups: list[_Group]) -> Panel:
        panel, rows = _panel(title, groups, suite_dir, config, span=spec.transfer_frames)
        lines.extend([f"### {title}\n", markdown_table(columns(config.table), rows)
                      if rows else "_no evaluations yet_\n"])
        return panel

    if spec.curves:
        frames = min(spec.frames, config.max_frames or spec.frames)
        lines.append(f"## Learning curves ({frames} frames)\n")
    for task in spec.tasks:
        panels = [
            section(_condition_title(condition),
                    [group(a, a, "train", condition) for a in spec.algorithms])
            for condition in (Condition(task, setting) for setting in spec.settings)
        ]
        figures += _figures([panels], config.metrics, out, f"curves_{task}",
                            f"{task} peg-in-hole")
        aggregate, profile = _aggregate(task, panels, config, out)
        lines.extend(aggregate)
        figures += profile

    if spec.transfers:
        lines.append(f"## Transfers (source: {spec.frames} frames; target: "
                     f"{spec.transfer_frames} frames)\n")
    for figure in dict.fromkeys(t.figure for t in spec.transfers):
        panels = [
            section(f"{t.name}: {t.source.label} -> {t.target.label}", [
                group(f"{a} {MODE_LABELS[mode]}", a, mode, t.target,
                      None if mode == "scratch" else t.name)
                for a in t.algorithms or spec.algorithms for mode in MODE_LABELS
            ])
            for t in spec.transfers if t.figure == figure
        ]
        figures += _figures(per_algorithm_rows(panels), config.metrics, out, f"transfer_{figure}",
                            f"transfer: {figure}", color_order=tuple(MODE_LABELS))

    if spec.claims:
        lines.extend(claims_section(
            [judge(c, spec, _claim_loader(c, spec, jobs, suite_dir, config), config.table)
             for c in spec.claims], config.table))
    lines += ["## Figures\n", *(f"![{p.stem}]({p.name})\n" for p in figures)]
    out.mkdir(parents=True, exist_ok=True)
    table_path = out / REPORT_NAME
    table_path.write_text("\n".join(lines))
    return [*figures, table_path]


def _aggregate(task: str, panels: Sequence[Panel], config: ReportConfig, out: Path
               ) -> tuple[list[str], list[Path]]:
    """The aggregate table over ``panels`` (one per setting) and the performance profiles of
    the final success rates, for the algorithms evaluated in every setting."""
    per_panel = [{s.color_key: s.curves for s in panel.series} for panel in panels]
    names = [name for name in dict.fromkeys(k for p in per_panel for k in p)
             if all(name in p for p in per_panel)]
    if not names:
        return [], []
    curves = {name: [p[name] for p in per_panel] for name in names}
    baseline = BASELINE if BASELINE in curves else names[0]
    lines = [f"### {task}: aggregate over the {len(panels)} setting(s)\n",
             markdown_table(aggregate_columns(config.table, baseline),
                            aggregate_rows(curves, config.table, baseline))]
    profiles, bands = performance_profiles(
        {name: success_matrix(per_setting, config.table) for name, per_setting in curves.items()},
        PROFILE_THRESHOLDS, resamples=config.table.bootstrap_resamples,
        confidence=config.table.confidence, seed=config.table.seed)
    path = out / f"curves_{task}_profile.png"
    _plot_profiles(profiles, bands, path, title=f"{task} peg-in-hole: final success, all settings")
    return lines, [path]


def _plot_profiles(profiles: Mapping[str, Any], bands: Mapping[str, Any], path: Path, *,
                   title: str) -> None:
    """rliable's performance-profile plot: per algorithm the fraction of runs whose final
    success rate exceeds τ, with its confidence band."""
    import matplotlib.pyplot as plt  # after plots.py has chosen the Agg backend
    from rliable import plot_utils

    fig, ax = plt.subplots(figsize=(6.0, 4.0))
    plot_utils.plot_performance_profiles(
        profiles, list(PROFILE_THRESHOLDS), performance_profile_cis=bands, ax=ax,
        xlabel=r"final success rate $\tau$", ylabel=r"fraction of runs with success $> \tau$")
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def _figures(rows: Sequence[Sequence[Panel]], metrics: Sequence[str], out: Path, stem: str,
             title: str, color_order: Sequence[str] = ()) -> list[Path]:
    if not any(panel.series for row in rows for panel in row):
        return []  # nothing evaluated yet
    return [plot_panels(rows, metric, out / f"{stem}_{metric.split('/')[-1]}.png", title=title,
                        bounds=(0.0, 1.0) if metric == SUCCESS else None,
                        color_order=color_order)
            for metric in metrics]


def per_algorithm_rows(transfers: Sequence[Panel]) -> list[list[Panel]]:
    """A transfer figure's grid: a row per transfer, a panel per algorithm holding its three
    ways to the target, coloured by way (series key: the mode). A transfer none of whose
    policies has been tested or re-trained yet is left out: its from-scratch baseline alone
    shows nothing of the transfer."""
    rows = []
    for transfer in transfers:
        if all(s.kind == "scratch" for s in transfer.series):
            continue
        by_algorithm: dict[str, list[Series]] = {}
        for s in transfer.series:
            by_algorithm.setdefault(s.color_key, []).append(
                replace(s, label=MODE_LABELS[s.kind], color_key=s.kind))
        rows.append([Panel(f"{algorithm} — {transfer.title}", series)
                     for algorithm, series in by_algorithm.items()])
    return rows


def _panel(title: str, groups: Sequence[_Group], suite_dir: Path, config: ReportConfig, *,
           span: int) -> tuple[Panel, list[list[str]]]:
    """Load each group's runs; those with evaluations become a series and a table row."""
    metrics = tuple(dict.fromkeys((*config.metrics, SUCCESS, RETURN)))
    series, rows = [], []
    for g in groups:
        if g.kind == "test":
            curves = load_tests(suite_dir, g.jobs, metrics)
        else:
            curves = load_curves(suite_dir, g.jobs, metrics, max_frames=config.max_frames)
        if curves is None:
            continue
        series.append(Series(g.label, curves, g.algorithm, kind=g.kind, span=span))
        rows.append(table_row(g.label, curves, config.table, efficiency=g.kind != "test"))
    return Panel(title, series), rows


def _claim_loader(claim: ClaimSpec, spec: SuiteSpec, jobs: Sequence[Job], suite_dir: Path,
                  config: ReportConfig):
    """``load(algorithm, stratum, mode)`` for :func:`~aac_rl.experiments.claims.judge`: the
    success curves of the algorithm's runs on a task's settings (or a transfer's target), only
    where every seed of every one of them has finished."""
    transfers = {t.name: t for t in spec.transfers}

    def load(algorithm: str, stratum: str, mode: str):
        if mode == "train":
            conditions = [(Condition(stratum, s), None) for s in claim.settings or spec.settings]
        else:
            transfer = transfers[stratum]
            conditions = [(transfer.target, None if mode == "scratch" else stratum)]
        out = []
        for condition, transfer_name in conditions:
            selected = runs_of(jobs, spec, mode, algorithm, condition, transfer_name)
            if not selected:
                return None
            curves = (load_tests(suite_dir, selected, (SUCCESS,)) if mode == "test" else
                      load_curves(suite_dir, selected, (SUCCESS,), max_frames=config.max_frames))
            if curves is None or curves.finished < len(selected):
                return None
            out.append(curves)
        return out

    return load


def _condition_title(condition: Condition) -> str:
    setting = PAPER_SETTINGS.get(condition.setting)
    detail = (f"friction {setting.friction:g}, clearance {setting.clearance_mm:g} mm"
              if setting else condition.setting)
    return f"{condition.task}, {detail}"


def _legend(options: TableOptions) -> str:
    return (
        f"Over seeds: *final* = each seed's mean over its last {options.final_window} "
        f"evaluations, then mean ± std; *frames to {100 * options.success_threshold:g}% "
        "success* = first evaluation at or above it, mean ± std over the seeds that reach it; "
        "*settled* = first evaluation from which a seed stays at or above it to the end; "
        "*drops* = evaluations below that rate after a seed first reached it, summed over seeds "
        "(in how many seeds; stability); "
        "*return spread* = std of all last-window returns of all seeds (stability); *IQM* = "
        "interquartile mean over seeds of their final scores with a "
        f"{100 * options.confidence:g}% percentile bootstrap CI "
        f"({options.bootstrap_resamples} resamples of {options.bootstrap_text}). *Aggregate* "
        "tables pool the "
        "final success rates of a task's settings as a (seeds, settings) matrix: IQM, "
        "*optimality gap* (mean shortfall from success rate 1; lower is better) and "
        "*P(better than* baseline*)* (probability that a run beats one of the baseline on the "
        "same setting), resampled likewise; *frames* is the smallest "
        "budget any of the algorithm's settings has reached so far.\n"
    )
