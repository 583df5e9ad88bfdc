"""Verdicts on the paper's claims: does group A score higher than group B, at these seeds?

A claim (:class:`~aac_rl.experiments.spec.ClaimSpec`, the ``claims:`` of an experiment preset)
names two groups of algorithms -- disjoint, or run two ways on a transfer's target (e.g. the
same algorithms re-trained against from scratch) -- and a per-seed score. It is judged on each
*stratum* -- a task of the learning curves, its settings pooled, or a transfer's target -- by
the probability of improvement P(A > B): the chance that a run of A scores higher than a run
of B of the same setting (ties count half; rliable's Mann-Whitney estimate), with the runs of all
algorithms of a group pooled, and its percentile confidence interval from a bootstrap of the
two groups' runs, each resampled on its own (:func:`~aac_rl.experiments.stats.improvement_estimate`;
``TableOptions.bootstrap_unit``: per run of each setting, rliable's stratified bootstrap, or
per seed, a seed's runs in all the pooled settings together):

- **confirmed**: the interval lies above 1/2;
- **contradicted**: it lies below 1/2;
- **undecided**: it contains 1/2 -- these seeds cannot tell.

A *trend* claim ("increasingly so from one to three pegs") is judged on the difference
P(A > B) of the last stratum minus that of the first, with the same bootstrap: confirmed if its
interval lies above 0, contradicted below 0, undecided otherwise. A claim over several strata
is *confirmed* when every stratum confirms it, *contradicted* when some contradict it and none
confirms it, *partly confirmed* when some confirm and none contradict, *mixed* when strata
disagree, and *undecided* when none decides. Strata with a group not (fully) run are listed as
not run and left out.

Scores, per seed, from its success-rate curve (or a test's one evaluation):

- ``auc``: the mean over all evaluations -- the area under the learning curve, i.e. sample
  efficiency at the suite's budget;
- ``final``: the mean over the last ``final_window`` evaluations;
- ``retention``: ``final`` minus the best mean of any ``final_window`` consecutive
  evaluations (0 = the run kept the best it ever reached; stability).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np

from aac_rl.experiments.results import Curves
from aac_rl.experiments.spec import ClaimSpec, SuiteSpec
from aac_rl.experiments.stats import Estimate, improvement_change_estimate, improvement_estimate
from aac_rl.experiments.tables import (
    SUCCESS,
    TableOptions,
    format_estimate,
    markdown_table,
    seed_matrix,
)

CONFIRMED, CONTRADICTED, UNDECIDED = "confirmed", "contradicted", "undecided"

Load = Callable[[str, str, str], Sequence[Curves] | None]
"""(algorithm, stratum, mode) -> the finished curves of that algorithm's runs of that mode
(train, test, retrain, scratch) there, one per pooled setting (a transfer: one), or None where
they are not all there."""


def seed_scores(curves: Curves, score: str, window: int) -> np.ndarray:
    """The claim score of each seed of ``curves``: ``(seeds,)``."""
    success = np.asarray(curves[SUCCESS], dtype=float)
    if score == "auc":
        return success.mean(axis=1)
    final = success[:, -window:].mean(axis=1)
    if score == "final":
        return final
    if score == "retention":
        width = min(window, success.shape[1])
        kernel = np.ones(width) / width
        best = np.array([np.convolve(row, kernel, mode="valid").max() for row in success])
        return final - best
    raise ValueError(f"score={score!r} is invalid; allowed: auc, final, retention")


def verdict(estimate: Estimate, null: float) -> str:
    """confirmed / contradicted / undecided: where ``estimate``'s interval lies from ``null``."""
    if estimate.low > null:
        return CONFIRMED
    if estimate.high < null:
        return CONTRADICTED
    return UNDECIDED


def overall_verdict(verdicts: Sequence[str]) -> str:
    """A claim's verdict from its strata's (see the module docstring)."""
    confirmed, contradicted = CONFIRMED in verdicts, CONTRADICTED in verdicts
    if not verdicts:
        return "not run"
    if confirmed and contradicted:
        return "mixed"
    if confirmed:
        return CONFIRMED if all(v == CONFIRMED for v in verdicts) else "partly confirmed"
    return CONTRADICTED if contradicted else UNDECIDED


@dataclass(frozen=True)
class StratumResult:
    stratum: str
    frames: tuple[float, float]
    """Each group's budget on the stratum (better, than): the smallest among its runs; a
    test's is 0, it does not train there."""
    better_mean: float
    than_mean: float
    improvement: Estimate
    verdict: str
    pairs: Mapping[tuple[str, str], Estimate]
    """P(a > b) for each algorithm a of the better group and b of the other: the detail
    behind the pooled estimate."""


@dataclass(frozen=True)
class ClaimResult:
    claim: ClaimSpec
    strata: tuple[StratumResult, ...]
    not_run: tuple[str, ...]
    trend: tuple[Estimate, str] | None
    verdict: str
    missing: tuple[str, ...] = ()
    """What the suite lacks to judge the claim at all (then ``verdict`` is "not judged")."""


def judge(claim: ClaimSpec, suite: SuiteSpec, load: Load, options: TableOptions
          ) -> ClaimResult:
    """Score every stratum of ``claim`` whose runs are all there, and give the verdicts."""
    missing = claim.missing(suite)
    if missing:
        return ClaimResult(claim, (), (), None, "not judged", tuple(missing))
    strata = claim.strata(suite)
    boot = options.bootstrap
    results, not_run, matrices = [], [], {}
    better_mode, than_mode = claim.modes
    for stratum in strata:
        groups = [_group_scores(claim, names, mode, stratum, load, options)
                  for names, mode in ((claim.better, better_mode), (claim.than, than_mode))]
        if any(g is None for g in groups):
            not_run.append(stratum)
            continue
        (better, better_frames), (than, than_frames) = groups
        estimate = improvement_estimate(better, than, **boot)
        matrices[stratum] = (better, than)
        pairs = {(a, b): improvement_estimate(
                     _group_scores(claim, [a], better_mode, stratum, load, options)[0],
                     _group_scores(claim, [b], than_mode, stratum, load, options)[0], **boot)
                 for a, b in claim.pairs()}
        results.append(StratumResult(stratum, (better_frames, than_frames),
                                     float(better.mean()), float(than.mean()), estimate,
                                     verdict(estimate, 0.5), pairs))
    trend = None
    if claim.trend:
        ends = [s for s in strata if s in matrices]
        if len(ends) >= 2 and ends[0] == strata[0] and ends[-1] == strata[-1]:
            estimate = improvement_change_estimate(matrices[ends[0]], matrices[ends[-1]], **boot)
            trend = (estimate, verdict(estimate, 0.0))
        final = overall_verdict([trend[1]]) if trend else "not run"
    else:
        final = overall_verdict([r.verdict for r in results])
    return ClaimResult(claim, tuple(results), tuple(not_run), trend, final)


def _group_scores(claim: ClaimSpec, names: Sequence[str], mode: str, stratum: str, load: Load,
                  options: TableOptions) -> tuple[np.ndarray, float] | None:
    """The pooled ``(runs, settings)`` scores of the algorithms ``names``' ``mode`` runs on
    ``stratum`` and the smallest budget among them; None if any of them is missing there."""
    blocks, frames = [], []
    for name in names:
        per_setting = load(name, stratum, mode)
        if per_setting is None:
            return None
        blocks.append(seed_matrix(
            [seed_scores(c, claim.score, options.final_window) for c in per_setting],
            [c.seeds for c in per_setting]))
        frames.append(min(float(c.frames[-1]) for c in per_setting))
    return np.concatenate(blocks, axis=0), min(frames)


def _frames(frames: tuple[float, float]) -> str:
    """One budget when both groups had it, else both: a test (0) against 1e4 from scratch."""
    better, than = frames
    return f"{better:.0f}" if better == than else f"{better:.0f} vs {than:.0f}"


def claims_section(results: Sequence[ClaimResult], options: TableOptions) -> list[str]:
    """The markdown of the report's "Claims" section."""
    level = f"{100 * options.confidence:g}%"
    lines = ["## Claims\n", _CLAIMS_LEGEND.format(level=level, window=options.final_window,
                                                  unit=options.bootstrap_text)]
    for result in results:
        claim = result.claim
        lines.append(f"### {claim.name}: **{result.verdict}**\n")
        better_mode, than_mode = claim.modes
        runs = ("" if better_mode == "train" else f" ({better_mode} runs)" if
                better_mode == than_mode else f" ({better_mode} runs vs {than_mode} runs)")
        lines.append(f"{claim.text} -- *{', '.join(claim.better)}* vs *{', '.join(claim.than)}*,"
                     f" score `{claim.score}`{runs}.\n")
        if result.strata:
            rows = [[r.stratum, _frames(r.frames), f"{r.better_mean:.3f}", f"{r.than_mean:.3f}",
                     format_estimate(r.improvement), r.verdict] for r in result.strata]
            lines.append(markdown_table(
                ["on", "frames", "better: mean score", "than: mean score",
                 f"P(better > than) [{level} CI]", "verdict"], rows))
            pairs = list(result.strata[0].pairs)
            if len(pairs) > 1:
                ways = ("", "") if claim.than_mode is None else (f" {better_mode}",
                                                                 f" {than_mode}")
                lines.append(markdown_table(
                    ["pair", *(r.stratum for r in result.strata)],
                    [[f"{a}{ways[0]} > {b}{ways[1]}",
                      *(format_estimate(r.pairs[(a, b)]) for r in result.strata)]
                     for a, b in pairs]))
        if result.trend is not None:
            estimate, trend_verdict = result.trend
            lines.append(f"Trend {result.strata[0].stratum} -> {result.strata[-1].stratum}: "
                         f"change of P(better > than) {format_estimate(estimate)} -> "
                         f"{trend_verdict}.\n")
        if result.missing:
            lines.append(f"The suite has no {', '.join(result.missing)}.\n")
        if result.not_run:
            lines.append(f"Not run (yet): {', '.join(result.not_run)}.\n")
    return lines


_CLAIMS_LEGEND = (
    "Each claim is judged per task (its settings pooled) or per transfer target by "
    "P(better > than): the probability that a run of the *better* group (its algorithms' "
    "runs pooled) scores higher than one of the *than* group on the same setting, with its "
    "{level} bootstrap CI (resamples of {unit}). **confirmed**: CI above 0.5; "
    "**contradicted**: below 0.5; **undecided**: contains 0.5. Scores per seed: `auc` = mean "
    "success rate over all evaluations (sample efficiency), `final` = over the last {window}, "
    "`retention` = final minus the best {window}-evaluation window (stability; 0 = kept its "
    "best). `frames`: the groups' training budget there, both where they differ (a test "
    "trains 0). A claim is *confirmed* where every task confirms it, *partly confirmed* where some "
    "do and none contradicts, *mixed* where they disagree; a trend claim is judged on the "
    "change of P from its first task to its last.\n"
)
