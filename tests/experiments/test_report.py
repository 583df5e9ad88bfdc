"""`aac-rl plot` on a synthetic suite folder: figures, table, partial runs."""

import dataclasses

import matplotlib.image
import numpy as np
import pytest
from synthetic_suite import write_synthetic_suite

from aac_rl.experiments.plots import Panel, Series, draw_panel, mean_and_band, plot_panels, y_scale
from aac_rl.experiments.report import ReportConfig, make_report, per_algorithm_rows
from aac_rl.experiments.results import Curves
from aac_rl.experiments.spec import TransferSpec


def test_report_figures_and_table(synthetic_suite, tmp_path):
    out = tmp_path / "report_out"
    paths = make_report(ReportConfig.from_dict({
        "suite_dir": str(synthetic_suite), "output_dir": str(out), "final_window": 1,
        "bootstrap_resamples": 100,
    }))
    names = sorted(p.name for p in paths)
    assert names == sorted([
        "curves_single_mean_return.png", "curves_single_success_rate.png",
        "curves_single_profile.png", "transfer_to_dual_mean_return.png",
        "transfer_to_dual_success_rate.png", "results.md",
    ])
    image = matplotlib.image.imread(out / "curves_single_success_rate.png")
    assert image.shape[1] > 2 * image.shape[0]  # two setting panels side by side
    table = (out / "results.md").read_text()
    # Learning curves: td3 averages seed 2's first three evaluations with the others'.
    assert "### single, friction 0.5, clearance 1 mm" in table
    assert "### single, friction 1, clearance 1 mm" in table
    td3 = next(line for line in table.splitlines() if line.startswith("| td3 | 3 (2 finished)"))
    assert "| 300 |" in td3
    aac = next(line for line in table.splitlines() if line.startswith("| aac_k2 | 3 |"))
    # final success = the last evaluation: seeds 0.5, 0.7, 0.9.
    assert "| 0.70 ± 0.16 |" in aac
    # Only seed 2 (final 0.9) reaches 80% success, at 0.9 * i / 10 >= 0.8 -> i = 9.
    assert "| 900 ± 0 (1/3) |" in aac
    # Aggregate over the two settings (rliable): aac_k2's finals are 0.5, 0.7, 0.9 in each;
    # td3's runs stop where its seed 2 does, at 300 frames: 0.3 * (0.5, 0.7, 0.9).
    aggregate = table.split("### single: aggregate over the 2 setting(s)")[1].split("##")[0]
    agg_aac = next(line for line in aggregate.splitlines() if line.startswith("| aac_k2 |"))
    # IQM of (0.5, 0.5, 0.7, 0.7, 0.9, 0.9): mean of the middle four; gap 1 - mean = 0.30;
    # every aac_k2 run beats every td3 run.
    assert agg_aac.startswith("| aac_k2 | 3 x 2 | 1000 | 0.70 [")
    assert "| 0.30 [" in agg_aac and agg_aac.endswith("| 1.00 [1.00, 1.00] |")
    agg_td3 = next(line for line in aggregate.splitlines() if line.startswith("| td3 |"))
    assert agg_td3.startswith("| td3 | 3 x 2 | 300 | 0.21 [") and "(baseline)" in agg_td3
    profile = matplotlib.image.imread(out / "curves_single_profile.png")
    assert profile.std() > 0  # something was drawn
    # Transfers: td3 has all three modes, aac_k2 no test yet.
    transfer = table.split("## Transfers")[1]
    assert "| td3 tested | 3 | 0 |" in transfer and "n/a (test)" in transfer
    assert "| td3 re-trained | 3 | 500 |" in transfer
    assert "| aac_k2 from scratch | 3 | 500 |" in transfer
    assert "aac_k2 tested" not in transfer


def test_a_baseline_on_a_learning_curves_condition_is_read_off_those_curves(small_spec, tmp_path):
    """A transfer to a setting the suite draws curves on has no scratch runs: its from-scratch
    baseline is those curves cut at transfer_frames (500 of 1000 frames)."""
    to_f10 = TransferSpec.from_dict({"name": "to_f10",
                                     "source": {"task": "single", "setting": "f05_c1"},
                                     "target": {"task": "single", "setting": "f10_c1"}}, "t")
    spec = dataclasses.replace(small_spec, transfers=(to_f10,))
    suite = write_synthetic_suite(spec, tmp_path / "suite")
    assert not (suite / "scratch").exists()
    out = tmp_path / "report_out"
    make_report(ReportConfig.from_dict({"suite_dir": str(suite), "output_dir": str(out),
                                        "final_window": 1, "bootstrap_resamples": 100}))
    transfer = (out / "results.md").read_text().split("## Transfers")[1]
    # aac_k2's curves at 500 frames: half of their finals 0.5, 0.7, 0.9, all three finished.
    assert "| aac_k2 from scratch | 3 | 500 | 0.35 ± 0.08 |" in transfer
    # td3's seed 2 is still running (300 frames): cut to the evaluations all seeds have.
    assert "| td3 from scratch | 3 (2 finished) | 300 |" in transfer


def test_report_of_a_folder_that_is_not_a_suite(tmp_path):
    with pytest.raises(FileNotFoundError, match="suite.json not found"):
        make_report(ReportConfig.from_dict({"suite_dir": str(tmp_path)}))


def test_report_config_rejects_unknown_keys():
    with pytest.raises(ValueError, match=r"unknown key\(s\) \['colour'\]"):
        ReportConfig.from_dict({"suite_dir": "x", "colour": "red"})


def test_max_frames_compares_runs_at_an_equal_budget(synthetic_suite, tmp_path):
    """At 300 frames every seed has its first three evaluations, and all count as finished."""
    out = tmp_path / "report_300"
    make_report(ReportConfig.from_dict({
        "suite_dir": str(synthetic_suite), "output_dir": str(out), "final_window": 1,
        "bootstrap_resamples": 100, "max_frames": 300,
    }))
    table = (out / "results.md").read_text()
    assert "## Learning curves (300 frames)" in table
    aac = next(line for line in table.splitlines() if line.startswith("| aac_k2 | 3 |"))
    # final success = the evaluation at 300 frames: 0.3 * (0.5, 0.7, 0.9).
    assert "| 300 | 0.21 ± 0.05 |" in aac
    assert table.count("| td3 | 3 |") == 2  # both settings; seed 2 has reached 300 frames
    with pytest.raises(ValueError, match="max_frames=0 is invalid"):
        ReportConfig.from_dict({"suite_dir": str(synthetic_suite), "max_frames": 0})


def test_a_success_rates_band_stays_within_zero_and_one():
    seeds = np.array([[0.0, 1.0], [1.0, 1.0], [1.0, 0.0]])  # 3 seeds x 2 evaluations
    mean, low, high = mean_and_band(seeds, bounds=(0.0, 1.0))
    np.testing.assert_allclose(mean, [2 / 3, 2 / 3])
    np.testing.assert_allclose(high, [1.0, 1.0])  # mean + std = 1.14 unclipped
    np.testing.assert_allclose(low, [2 / 3 - np.sqrt(2) / 3] * 2)
    _, _, unbounded_high = mean_and_band(seeds)  # e.g. a return: not clipped
    np.testing.assert_allclose(unbounded_high, [2 / 3 + np.sqrt(2) / 3] * 2)


def test_plot_reports_a_folder_against_a_named_preset(synthetic_suite, tmp_path):
    """A suite run in parts leaves the last part's suite.json; naming the preset reports the
    folder as that preset's grid: here smoke's (setting f05_c1 only, seeds 0 and 1)."""
    from aac_rl.cli import main

    out = tmp_path / "as_smoke"
    assert main(["plot", f"suite_dir={synthetic_suite}", f"output_dir={out}", "experiment=smoke",
                 "bootstrap_resamples=50"]) == 0
    table = (out / "results.md").read_text()
    assert table.startswith("# Results: smoke")
    assert "### single, friction 0.5, clearance 1 mm" in table
    assert "friction 1, clearance 1 mm" not in table  # the folder's own spec has it
    assert "| aac_k2 | 2 |" in table  # seeds 0 and 1 of the folder's three


def test_plot_reports_some_of_a_folders_algorithms(synthetic_suite, tmp_path):
    from aac_rl.cli import main

    def table(name, *selection):
        assert main(["plot", f"suite_dir={synthetic_suite}", f"output_dir={tmp_path / name}",
                     *selection, "bootstrap_resamples=50"]) == 0
        return (tmp_path / name / "results.md").read_text()

    whole, td3_only = table("whole"), table("td3_only", "algorithms=[td3]")
    assert "| aac_k2 |" in whole and "aac_k2" not in td3_only
    td3_rows = [line for line in whole.splitlines() if line.startswith("| td3")]
    assert td3_rows and all(line in td3_only for line in td3_rows if "P(better" not in line)


def test_critic_estimates_are_drawn_on_a_symlog_axis():
    assert y_scale("train/pred_value") == y_scale("train/target_value") == "symlog"
    assert y_scale("eval/success_rate") == y_scale("train/loss_critic") == "linear"


@pytest.mark.parametrize("metric, lines", [("train/pred_value", 3), ("eval/success_rate", 1)])
def test_a_critics_estimates_are_drawn_a_line_per_seed(metric, lines, tmp_path):
    """Three seeds, one of whose critics blows up: its estimates get a line per seed (the
    mean would be the blow-up's), every other metric one mean line and its band."""
    values = np.array([[0.1, 0.2], [0.1, 0.3], [0.1, 1e5]])
    curves = Curves(np.arange(1.0, 3.0), {metric: values}, (0, 1, 2), 3)
    path = plot_panels([[Panel("td3", [Series("td3", curves, "td3")])]], metric,
                       tmp_path / "plot.png", title="t")
    assert path.exists()
    import matplotlib.pyplot as plt  # after plots.py has chosen the Agg backend

    fig, ax = plt.subplots()
    draw_panel(ax, Panel("td3", [Series("td3", curves, "td3")]), metric, {"td3": "k"}, None)
    assert len(ax.lines) == lines
    np.testing.assert_allclose(ax.lines[-1].get_ydata(), values[-1] if lines == 3
                               else values.mean(axis=0))
    assert len(ax.collections) == (lines == 1)  # the band, for the mean only
    assert [h.get_label() for h in ax.get_legend_handles_labels()[0]] == ["td3 (n=3)"]
    plt.close(fig)


def test_a_transfer_figure_puts_each_algorithms_three_ways_in_one_panel():
    """A row per transfer, a panel per algorithm, coloured by way; a transfer with only its
    from-scratch baseline (nothing transferred yet) gets no row."""
    curves = Curves(np.arange(1.0, 3.0), {"eval/success_rate": np.zeros((2, 2))}, (0, 1), 2)

    def transfer(title, ways):
        return Panel(title, [Series(f"{a} {kind}", curves, a, kind=kind, span=2)
                             for a, kind in ways])

    rows = per_algorithm_rows([
        transfer("to_dual", [("td3", "test"), ("td3", "retrain"), ("td3", "scratch"),
                             ("aac_k2", "retrain"), ("aac_k2", "scratch")]),
        transfer("to_triple", [("td3", "scratch"), ("aac_k2", "scratch")]),
    ])
    assert [[panel.title for panel in row] for row in rows] == [
        ["td3 — to_dual", "aac_k2 — to_dual"]]
    td3, aac = rows[0]
    assert [(s.label, s.color_key) for s in td3.series] == [
        ("tested", "test"), ("re-trained", "retrain"), ("from scratch", "scratch")]
    assert [s.label for s in aac.series] == ["re-trained", "from scratch"]
