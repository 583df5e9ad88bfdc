"""Learning-curve figures in the paper's layout: a grid of panels, mean over seeds ± std band.

One function draws every figure of the report: a learning-curve figure is one row, a panel per
setting and a series (colour) per algorithm; a transfer figure has a row per transfer and a
panel per algorithm, each with the re-trained run (solid), the from-scratch baseline (dashed)
and the tested source policy (dotted, flat: a fixed policy does not change with the frames of
the target's budget) — the three ways to the target side by side, which is what a transfer
figure is read for. A critic's estimates are drawn a line per seed instead (see
:func:`per_seed`).
"""

from __future__ import annotations

import textwrap
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import matplotlib

matplotlib.use("Agg")  # files only; no display on a training machine
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from aac_rl.experiments.results import Curves  # noqa: E402

TITLE_WIDTH = 45
"""Characters per line of a panel title (three panels side by side)."""
PANEL_SIZE = (4.2, 3.0)
"""Inches per panel (width, height)."""

LINESTYLES = {"train": "-", "retrain": "-", "scratch": "--", "test": ":"}


@dataclass(frozen=True)
class Series:
    label: str
    curves: Curves
    color_key: str
    """Series with the same key share a colour (one per algorithm)."""
    kind: str = "train"
    span: float | None = None
    """For a test: the frames to draw its flat line across (the re-train budget)."""


@dataclass(frozen=True)
class Panel:
    title: str
    series: Sequence[Series]


def mean_and_band(
    values: np.ndarray, bounds: tuple[float, float] | None = None
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean over seeds (axis 0) and the ±1 std band, clipped to the metric's ``bounds`` (a
    success rate's band would otherwise leave [0, 1] wherever seeds disagree)."""
    mean, std = values.mean(axis=0), values.std(axis=0)
    low, high = mean - std, mean + std
    if bounds is not None:
        low, high = np.clip(low, *bounds), np.clip(high, *bounds)
    return mean, low, high


def y_scale(metric: str) -> str:
    """``symlog`` for a critic's estimates (``train/*_value``), whose blow-ups (1e5 where
    returns stay within ±2) would flatten every other curve on a linear axis; else linear."""
    return "symlog" if metric.startswith("train/") and metric.endswith("_value") else "linear"


def per_seed(metric: str) -> bool:
    """Whether ``metric`` is drawn a line per seed rather than as mean ± std: a critic's
    estimates are, because a collapse is one seed's critic blowing up, and a mean over seeds
    of which one sits at 1e6 describes none of them."""
    return y_scale(metric) == "symlog"


def plot_panels(
    rows: Sequence[Sequence[Panel]],
    metric: str,
    path: Path,
    *,
    title: str,
    bounds: tuple[float, float] | None = None,
    color_order: Sequence[str] = (),
) -> Path:
    """Draw ``rows`` of panels, ``metric`` (mean ± std over seeds, the band clipped to
    ``bounds``) against frames; one legend for the figure, a colour per series key, given out
    in ``color_order`` first (the same colour for a key in every figure), then as they come."""
    keys = list(dict.fromkeys([*color_order,
                               *(s.color_key for row in rows for p in row for s in p.series)]))
    colors = dict(zip(keys, plt.get_cmap("tab10").colors * (len(keys) // 10 + 1)))
    n_rows, n_columns = len(rows), max(len(row) for row in rows)
    width = max(PANEL_SIZE[0] * n_columns, 6.0)
    fig, axes = plt.subplots(n_rows, n_columns, figsize=(width, PANEL_SIZE[1] * n_rows + 0.6),
                             squeeze=False, sharey=True)
    for axes_row, row in zip(axes, rows):
        for ax in axes_row[len(row):]:
            ax.set_visible(False)  # a shorter row than the widest
        for ax, panel in zip(axes_row, row):
            draw_panel(ax, panel, metric, colors, bounds)
        axes_row[0].set_ylabel(metric)
    handles: dict[str, object] = {}
    for ax in axes.flat:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, handle)
    columns = max(1, min(len(handles), int(width // 2.4)))
    fig.legend(list(handles.values()), list(handles), loc="lower center", fontsize=8,
               ncol=columns, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(title)
    legend_rows = -(-len(handles) // columns)
    height = fig.get_figheight()
    fig.tight_layout(rect=(0, (0.2 * legend_rows + 0.1) / height, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


def draw_panel(ax, panel: Panel, metric: str, colors: dict[str, object],
               bounds: tuple[float, float] | None) -> None:
    """Draw ``panel``'s series of ``metric`` on the matplotlib axes ``ax``."""
    for series in panel.series:
        values = series.curves[metric]
        frames = series.curves.frames
        if series.kind == "test":
            frames = np.array([0.0, series.span or 1.0])
            values = np.repeat(values, 2, axis=1)
        color = colors[series.color_key]
        label = f"{series.label} (n={values.shape[0]})"
        if per_seed(metric):
            for i, seed in enumerate(values):
                ax.plot(frames, seed, LINESTYLES[series.kind], color=color, linewidth=0.8,
                        alpha=0.7, label=label if i == 0 else None)
            continue
        mean, low, high = mean_and_band(values, bounds)
        ax.plot(frames, mean, LINESTYLES[series.kind], color=color, label=label)
        ax.fill_between(frames, low, high, color=color, alpha=0.2, linewidth=0)
    # Wrapped: a transfer's title (name, source -> target) is wider than its panel.
    ax.set_title(textwrap.fill(panel.title, TITLE_WIDTH), fontsize=10)
    ax.set_yscale(y_scale(metric))
    ax.set_xlabel("frames")
    ax.grid(alpha=0.3)
    ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
