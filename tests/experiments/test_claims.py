"""Verdicts on claims: the scores, the decision rule, the trend, the preset's validation and
the report's section."""

import dataclasses

import numpy as np
import pytest

from aac_rl.experiments.claims import (
    CONFIRMED,
    CONTRADICTED,
    UNDECIDED,
    claims_section,
    judge,
    overall_verdict,
    seed_scores,
    verdict,
)
from aac_rl.experiments.manifest import read_manifest, write_manifest
from aac_rl.experiments.report import ReportConfig, make_report
from aac_rl.experiments.results import Curves
from aac_rl.experiments.spec import ClaimSpec, SuiteSpec, TransferSpec
from aac_rl.experiments.stats import Estimate
from aac_rl.experiments.tables import SUCCESS, TableOptions

OPTIONS = TableOptions(final_window=2, bootstrap_resamples=300)
SUITE = SuiteSpec(name="s", algorithms={"a": (), "b": (), "c": ()}, seeds=(0,), frames=1,
                  tasks=("one", "two"), settings=("s1", "s2"))


def curves(success: np.ndarray) -> Curves:
    success = np.asarray(success, dtype=float)
    return Curves(frames=np.arange(1, success.shape[1] + 1) * 1000.0,
                  values={SUCCESS: success}, seeds=tuple(range(len(success))),
                  finished=len(success))


def claim(**fields) -> ClaimSpec:
    data = {"name": "c", "text": "a beats b", "better": ["a"], "than": ["b"], "score": "final",
            **fields}
    return ClaimSpec.from_dict(data, "claim")


def test_seed_scores():
    c = curves([[0.0, 1.0, 1.0, 0.0, 0.5], [0.2, 0.2, 0.2, 0.2, 0.2]])
    np.testing.assert_allclose(seed_scores(c, "auc", 2), [0.5, 0.2])
    np.testing.assert_allclose(seed_scores(c, "final", 2), [0.25, 0.2])
    # best 2-window mean of seed 0 is 1.0 (evaluations 2-3): it lost 0.75 of it.
    np.testing.assert_allclose(seed_scores(c, "retention", 2), [-0.75, 0.0])


def test_verdicts():
    assert verdict(Estimate(0.8, 0.6, 0.9), 0.5) == CONFIRMED
    assert verdict(Estimate(0.2, 0.1, 0.4), 0.5) == CONTRADICTED
    assert verdict(Estimate(0.6, 0.4, 0.8), 0.5) == UNDECIDED
    assert overall_verdict([CONFIRMED, CONFIRMED]) == CONFIRMED
    assert overall_verdict([CONFIRMED, UNDECIDED]) == "partly confirmed"
    assert overall_verdict([CONFIRMED, CONTRADICTED]) == "mixed"
    assert overall_verdict([CONTRADICTED, UNDECIDED]) == CONTRADICTED
    assert overall_verdict([UNDECIDED]) == UNDECIDED
    assert overall_verdict([]) == "not run"


def _loader(table):
    """``load`` from {(algorithm, stratum[, mode]): [per-setting success arrays]} (without a
    mode: any mode's runs); missing -> None."""
    def load(algorithm, stratum, mode):
        found = table.get((algorithm, stratum, mode), table.get((algorithm, stratum)))
        return None if found is None else [curves(s) for s in found]
    return load


HIGH = np.full((5, 4), 0.9) + np.linspace(0, 0.05, 5)[:, None]
LOW = np.full((5, 4), 0.1) + np.linspace(0, 0.05, 5)[:, None]


def test_judge_confirms_contradicts_and_leaves_undecided():
    table = {("a", "one"): [HIGH, HIGH], ("b", "one"): [LOW, LOW],
             ("a", "two"): [LOW, LOW], ("b", "two"): [HIGH, HIGH]}
    result = judge(claim(), SUITE, _loader(table), OPTIONS)
    by_task = {r.stratum: r for r in result.strata}
    assert by_task["one"].verdict == CONFIRMED and by_task["one"].improvement.point == 1.0
    assert by_task["two"].verdict == CONTRADICTED and by_task["two"].improvement.point == 0.0
    assert result.verdict == "mixed" and result.not_run == ()
    same = judge(claim(tasks=["one"]), SUITE, _loader({("a", "one"): [HIGH, HIGH],
                                                       ("b", "one"): [HIGH, HIGH]}), OPTIONS)
    assert same.strata[0].improvement.point == 0.5 and same.verdict == UNDECIDED


def test_judge_pools_a_group_and_reports_each_pair():
    table = {("a", "one"): [HIGH, HIGH], ("c", "one"): [LOW, LOW], ("b", "one"): [LOW, LOW]}
    result = judge(claim(better=["a", "c"], tasks=["one"]), SUITE, _loader(table), OPTIONS)
    stratum = result.strata[0]
    # a beats every b run, c ties them: pooled 0.5 * (1 + 0.5) = 0.75
    assert stratum.improvement.point == pytest.approx(0.75)
    assert stratum.pairs[("a", "b")].point == 1.0
    assert stratum.pairs[("c", "b")].point == pytest.approx(0.5)


def test_judge_with_the_seed_bootstrap_counts_a_repeated_setting_once():
    """Pooled settings run with the same seeds: where every seed repeats its score in the
    second setting, ``bootstrap_unit="seed"`` judges the pool exactly as the first setting
    alone, while the per-run draw counts the repeat as evidence and narrows the interval."""
    rng = np.random.default_rng(1)
    a, b = rng.uniform(0.3, 1.0, (5, 4)), rng.uniform(0.0, 0.7, (5, 4))
    by_seed = dataclasses.replace(OPTIONS, bootstrap_unit="seed")
    pooled = {("a", "one"): [a, a], ("b", "one"): [b, b]}
    alone = {("a", "one"): [a], ("b", "one"): [b]}
    judged = judge(claim(tasks=["one"]), SUITE, _loader(pooled), by_seed).strata[0].improvement
    assert judged == pytest.approx(
        judge(claim(tasks=["one"]), SUITE, _loader(alone), by_seed).strata[0].improvement)
    per_run = judge(claim(tasks=["one"]), SUITE, _loader(pooled), OPTIONS).strata[0].improvement
    assert per_run.point == pytest.approx(judged.point)
    assert per_run.high - per_run.low < judged.high - judged.low


def test_judge_lists_strata_not_run():
    table = {("a", "one"): [HIGH, HIGH], ("b", "one"): [LOW, LOW], ("a", "two"): [HIGH, HIGH]}
    result = judge(claim(), SUITE, _loader(table), OPTIONS)
    assert [r.stratum for r in result.strata] == ["one"] and result.not_run == ("two",)
    assert result.verdict == CONFIRMED


def test_trend_is_judged_on_the_change_of_the_probability():
    growing = {("a", "one"): [HIGH, HIGH], ("b", "one"): [HIGH, HIGH],
               ("a", "two"): [HIGH, HIGH], ("b", "two"): [LOW, LOW]}
    result = judge(claim(trend=True), SUITE, _loader(growing), OPTIONS)
    estimate, trend_verdict = result.trend
    assert estimate.point == pytest.approx(0.5) and trend_verdict == CONFIRMED
    assert result.verdict == CONFIRMED
    shrinking = {("a", "one"): [HIGH, HIGH], ("b", "one"): [LOW, LOW],
                 ("a", "two"): [HIGH, HIGH], ("b", "two"): [HIGH, HIGH]}
    assert judge(claim(trend=True), SUITE, _loader(shrinking), OPTIONS).verdict == CONTRADICTED
    # no last task: no trend to judge
    missing = {k: v for k, v in growing.items() if k[1] == "one"}
    result = judge(claim(trend=True), SUITE, _loader(missing), OPTIONS)
    assert result.trend is None and result.verdict == "not run"


@pytest.mark.parametrize(("fields", "message"), [
    ({"than": ["a"]}, "both in better and than"),
    ({"score": "median"}, r"claim.score='median' is invalid; allowed: \('auc', 'final'"),
    ({"mode": "later"}, "claim.mode='later' is invalid"),
    ({"tasks": ["one"], "mode": "retrain"}, "tasks/settings are for mode train"),
    ({"trend": True, "tasks": ["one"]}, "a trend needs at least two tasks"),
    ({"trend": "yes"}, "claim.trend='yes' is invalid"),
    ({"better": []}, "claim.better must name at least one algorithm"),
    ({"than_mode": "scratch"}, "claim.than_mode='scratch' is invalid with mode train"),
    ({"mode": "retrain", "score": "auc", "than_mode": "train"},
     "claim.than_mode='train' is invalid with mode retrain"),
    ({"than": ["a"], "mode": "retrain", "than_mode": "retrain"}, "both in better and than"),
    ({"mode": "retrain", "than_mode": "test", "score": "auc"}, "a test is one evaluation"),
])
def test_claim_validation_names_the_field(fields, message):
    with pytest.raises(ValueError, match=message):
        claim(**fields)


def test_test_claims_score_final_only():
    with pytest.raises(ValueError, match="a test is one evaluation; allowed: final"):
        claim(score="auc", mode="test")


def test_a_claim_on_what_the_suite_lacks_is_not_judged():
    """A suite trimmed on the command line keeps its claims; those it cannot judge say why."""
    result = judge(claim(better=["zz"], tasks=["one", "three"]), SUITE, _loader({}), OPTIONS)
    assert result.verdict == "not judged"
    assert result.missing == ("algorithm zz", "task three")
    assert claim(mode="retrain", score="auc").missing(SUITE) == ["transfers"]
    trimmed = dataclasses.replace(SUITE, tasks=("one",))
    assert claim(trend=True).missing(trimmed) == ["two tasks to compare"]
    tests_only = dataclasses.replace(SUITE, transfer_modes=("test",))
    assert "transfer mode retrain" in claim(mode="scratch", score="auc").missing(tests_only)
    assert "transfer mode test" not in claim(mode="test", score="final").missing(tests_only)


def test_one_group_run_two_ways_is_set_against_itself():
    """Re-trained against from scratch: each algorithm's pair is itself, the pooled estimate
    compares the modes' runs."""
    two_ways = claim(better=["a", "b"], than=["a", "b"], score="auc", mode="retrain",
                     than_mode="scratch")
    suite = dataclasses.replace(SUITE, transfers=(TransferSpec.from_dict(
        {"name": "t", "source": {"task": "one", "setting": "s1"},
         "target": {"task": "two", "setting": "s1"}}, "t"),))
    assert two_ways.pairs() == [("a", "a"), ("b", "b")]
    assert two_ways.missing(suite) == []
    assert two_ways.missing(dataclasses.replace(suite, transfer_modes=("test",))) == [
        "transfer mode retrain"]
    table = {("a", "t", "retrain"): [HIGH], ("a", "t", "scratch"): [LOW],
             ("b", "t", "retrain"): [HIGH], ("b", "t", "scratch"): [HIGH]}
    result = judge(two_ways, suite, _loader(table), OPTIONS)
    stratum = result.strata[0]
    assert stratum.pairs[("a", "a")].point == 1.0 and stratum.pairs[("b", "b")].point == 0.5
    # pooled: a re-trained run beats every one of a's from-scratch runs and half of b's
    assert stratum.improvement.point == pytest.approx(0.5 * 1.0 + 0.5 * 0.5)
    assert claim(mode="retrain", score="auc", than_mode="retrain").than_mode is None


def test_a_test_against_from_scratch_runs_shows_both_budgets():
    """A test trains 0 frames on the target, the from-scratch runs 4000: the table says both,
    not the smaller one alone."""
    tested_vs_scratch = claim(score="final", mode="test", than_mode="scratch")
    suite = dataclasses.replace(SUITE, transfers=(TransferSpec.from_dict(
        {"name": "t", "source": {"task": "one", "setting": "s1"},
         "target": {"task": "two", "setting": "s1"}}, "t"),))
    test = dataclasses.replace(curves(HIGH[:, :1]), frames=np.zeros(1))

    def load(algorithm, stratum, mode):
        return [test] if mode == "test" else [curves(LOW)]
    result = judge(tested_vs_scratch, suite, load, OPTIONS)
    assert result.strata[0].frames == (0.0, 4000.0) and result.verdict == CONFIRMED
    assert "| t | 0 vs 4000 |" in "\n".join(claims_section([result], OPTIONS))
    same_budget = judge(claim(score="auc", mode="retrain", than_mode="scratch"), suite,
                        lambda *_: [curves(LOW)], OPTIONS)
    assert "| t | 4000 |" in "\n".join(claims_section([same_budget], OPTIONS))


def test_claims_survive_the_manifest(small_spec, tmp_path):
    spec = dataclasses.replace(small_spec, claims=(ClaimSpec.from_dict(
        {"name": "aac_wins", "text": "AAC beats TD3", "better": ["aac_k2"], "than": ["td3"],
         "score": "auc", "trend": False}, "claim"), ClaimSpec.from_dict(
        {"name": "transfer_pays", "text": "re-trained beats from scratch", "better": ["td3"],
         "than": ["td3"], "score": "auc", "mode": "retrain", "than_mode": "scratch"}, "claim")))
    write_manifest(spec, tmp_path)
    assert read_manifest(tmp_path) == spec


def test_report_gives_each_claim_a_verdict(synthetic_suite, small_spec, tmp_path):
    claims = tuple(ClaimSpec.from_dict(c, "claim") for c in [
        # td3's seed 2 is still running: nothing to judge yet
        {"name": "curves", "text": "AAC learns faster", "better": ["aac_k2"], "than": ["td3"],
         "score": "auc"},
        # both re-trained the same way (finals depend on the seed only): P = 0.5
        {"name": "retrained", "text": "AAC re-trains better", "better": ["aac_k2"],
         "than": ["td3"], "score": "final", "mode": "retrain"},
        # the synthetic re-trains and from-scratch runs have the same curves: P = 0.5
        {"name": "transfer_pays", "text": "re-training beats starting afresh",
         "better": ["aac_k2", "td3"], "than": ["aac_k2", "td3"], "score": "auc",
         "mode": "retrain", "than_mode": "scratch"},
    ])
    write_manifest(dataclasses.replace(small_spec, claims=claims), synthetic_suite)
    out = tmp_path / "report"
    make_report(ReportConfig.from_dict({"suite_dir": str(synthetic_suite),
                                        "output_dir": str(out), "bootstrap_resamples": 100}))
    text = (out / "results.md").read_text().split("## Claims")[1]
    assert "### curves: **not run**" in text and "Not run (yet): single." in text
    assert "### retrained: **undecided**" in text
    row = next(line for line in text.splitlines() if line.startswith("| to_dual |"))
    assert "| 0.50 [" in row and row.endswith("| undecided |")
    two_ways = text.split("### transfer_pays")[1]
    assert "score `auc` (retrain runs vs scratch runs)" in two_ways
    assert "| aac_k2 retrain > aac_k2 scratch | 0.50 [" in two_ways
    assert "aac_k2 retrain > td3 scratch" not in two_ways
