"""Learning-curve figures in the paper's layout: a row of panels, mean over seeds ± std band.

One function draws every figure of the report: a learning-curve figure has one panel per
setting and one series per algorithm; a transfer figure has one panel per transfer and, per
algorithm (one colour), the re-trained run (solid), the from-scratch baseline (dashed) and the
tested source policy (dotted, flat: a fixed policy does not change with the frames of the
target's budget).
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


def plot_panels(
    panels: Sequence[Panel],
    metric: str,
    path: Path,
    *,
    title: str,
    bounds: tuple[float, float] | None = None,
) -> Path:
    """Draw ``panels`` side by side, ``metric`` (mean ± std over seeds, the band clipped to
    ``bounds``) against frames."""
    keys = list(dict.fromkeys(s.color_key for p in panels for s in p.series))
    colors = dict(zip(keys, plt.get_cmap("tab10").colors * (len(keys) // 10 + 1)))
    width = max(4.2 * len(panels), 6.0)
    fig, axes = plt.subplots(1, len(panels), figsize=(width, 3.6), squeeze=False, sharey=True)
    for ax, panel in zip(axes[0], panels):
        for series in panel.series:
            values = series.curves[metric]
            frames = series.curves.frames
            if series.kind == "test":
                frames = np.array([0.0, series.span or 1.0])
                values = np.repeat(values, 2, axis=1)
            mean, low, high = mean_and_band(values, bounds)
            color = colors[series.color_key]
            ax.plot(frames, mean, LINESTYLES[series.kind], color=color,
                    label=f"{series.label} (n={values.shape[0]})")
            ax.fill_between(frames, low, high, color=color, alpha=0.2, linewidth=0)
        # Wrapped: a transfer's title (name, source -> target) is wider than its panel.
        ax.set_title(textwrap.fill(panel.title, TITLE_WIDTH), fontsize=10)
        ax.set_yscale(y_scale(metric))
        ax.set_xlabel("frames")
        ax.grid(alpha=0.3)
        ax.ticklabel_format(axis="x", style="sci", scilimits=(0, 0))
    axes[0][0].set_ylabel(metric)
    handles: dict[str, object] = {}
    for ax in axes[0]:
        for handle, label in zip(*ax.get_legend_handles_labels()):
            handles.setdefault(label, handle)
    columns = max(1, min(len(handles), int(width // 2.4)))
    fig.legend(list(handles.values()), list(handles), loc="lower center", fontsize=8,
               ncol=columns, bbox_to_anchor=(0.5, 0.0))
    fig.suptitle(title)
    rows = -(-len(handles) // columns)
    fig.tight_layout(rect=(0, 0.055 * rows + 0.03, 1, 1))
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
