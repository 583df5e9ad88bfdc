"""One row of the results table, on curves whose statistics are known by hand."""

import numpy as np
import pytest

from aac_rl.experiments.results import Curves
from aac_rl.experiments.tables import (
    TableOptions,
    columns,
    markdown_table,
    seed_matrix,
    table_row,
)


def curves():
    success = np.array([[0.0, 0.5, 0.8, 1.0, 1.0], [0.0, 0.0, 0.4, 0.6, 0.8]])
    returns = np.array([[-5.0, -3.0, -1.0, 1.0, 3.0], [-5.0, -4.0, -3.0, -2.0, -1.0]])
    return Curves(frames=np.arange(100.0, 600.0, 100.0), seeds=(0, 1), finished=1,
                  values={"eval/success_rate": success, "eval/mean_return": returns})


def test_row_statistics():
    options = TableOptions(final_window=2, bootstrap_resamples=200)
    row = dict(zip(columns(options), table_row("td3", curves(), options)))
    assert row["seeds"] == "2 (1 finished)"
    assert row["frames"] == "500"
    assert row["final success"] == "0.85 ± 0.15"      # seeds: mean(1, 1), mean(0.6, 0.8)
    assert row["final return"] == "0.25 ± 1.75"       # seeds: mean(1, 3) = 2, mean(-2, -1)
    assert row["frames to 80% success"] == "400 ± 100 (2/2)"  # first at 300 and at 500
    assert row["settled at 80% (frames)"] == "400 ± 100 (2/2)"  # neither drops again
    assert row["drops below 80% (seeds)"] == "0 (0/2)"
    assert row["return spread (last evals)"] == f"{np.std([1.0, 3.0, -2.0, -1.0]):.2f}"
    # IQM over seeds of their final scores: with 2 seeds nothing is trimmed, so the mean of
    # (2, -1.5); a bootstrap resample holds both seeds, one twice or the other twice, so the
    # 95% interval spans the two seeds' scores.
    assert row["IQM return [95% CI]"] == "0.25 [-1.50, 2.00]"
    assert row["IQM success [95% CI]"] == "0.85 [0.70, 1.00]"


def test_unreached_threshold_and_tests():
    options = TableOptions(success_threshold=1.0, final_window=2, bootstrap_resamples=50)
    c = curves()
    row = dict(zip(columns(options), table_row("x", c, options)))
    assert row["frames to 100% success"] == "400 ± 0 (1/2)"
    options = TableOptions(success_threshold=0.99, bootstrap_resamples=50)
    never = Curves(frames=c.frames, seeds=c.seeds, finished=2,
                   values={k: np.minimum(v, 0.5) for k, v in c.values.items()})
    assert "not reached (0/2)" in table_row("x", never, options)
    assert "n/a (test)" in table_row("x", never, options, efficiency=False)


def test_drops_count_the_evaluations_lost_after_reaching_the_threshold():
    success = np.array([[0.0, 1.0, 0.5, 1.0, 0.0], [0.0, 0.0, 0.0, 0.9, 0.9],
                        [0.1, 0.2, 0.1, 0.2, 0.1]])
    c = Curves(frames=np.arange(1.0, 6.0), seeds=(0, 1, 2), finished=3,
               values={"eval/success_rate": success, "eval/mean_return": success})
    options = TableOptions(bootstrap_resamples=10)
    row = dict(zip(columns(options), table_row("x", c, options)))
    assert row["drops below 80% (seeds)"] == "2 (1/3)"  # seed 0 twice; seed 2 never reached it
    # Seed 0 ends below 80%: not settled; seed 1 settles at its 4th evaluation (frame 4).
    assert row["settled at 80% (frames)"] == "4 ± 0 (1/3)"
    assert row["frames to 80% success"] == "3 ± 1 (2/3)"  # seed 0 first at 2, seed 1 at 4


def test_seed_matrix_lines_up_each_seed_across_settings():
    # setting 0 ran seeds 0-2, setting 1 seeds 3, 1, 2 (in that order): rows = seeds 1, 2
    matrix = seed_matrix([np.array([0.0, 0.1, 0.2]), np.array([1.3, 1.1, 1.2])],
                         [(0, 1, 2), (3, 1, 2)])
    np.testing.assert_allclose(matrix, [[0.1, 1.1], [0.2, 1.2]])
    with pytest.raises(ValueError, match="share no seed"):
        seed_matrix([np.zeros(1), np.zeros(1)], [(0,), (1,)])


def test_markdown_layout():
    text = markdown_table(["a", "b"], [["1", "2"], ["3", "4"]])
    assert text.splitlines() == ["| a | b |", "|---|---|", "| 1 | 2 |", "| 3 | 4 |"]


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [({"success_threshold": 0.0}, "success_threshold=0.0"), ({"final_window": 0}, "final_window"),
     ({"confidence": 1.0}, "confidence=1.0"), ({"bootstrap_resamples": 0}, "bootstrap_resamples"),
     ({"bootstrap_unit": "task"}, "bootstrap_unit='task' is invalid; allowed: run, seed")],
)
def test_bad_options(kwargs, message):
    with pytest.raises(ValueError, match=message):
        TableOptions(**kwargs)
