"""The results folder keeps a finished run's small artefacts, the finishing record last."""

import dataclasses
from pathlib import Path

from aac_rl.experiments.archive import keep_run
from aac_rl.experiments.plan import plan


def _run_folder(ticket, *names):
    path = Path(ticket.path)
    path.mkdir(parents=True, exist_ok=True)
    for name in names:
        (path / name).write_text(f"{name} of {ticket.id}")
    return path


def test_a_finished_run_is_kept_without_its_buffer_and_once(tmp_path, small_spec):
    results = tmp_path / "results"
    tickets = {t.id: t for t in plan(small_spec, tmp_path / "runs", results_dir=results)}
    source = tickets["train/td3/single_f05_c1/seed0"]
    run = _run_folder(source, "config.yaml", "metrics.jsonl", "summary.json", "checkpoint.pt",
                      "networks.pt")
    (run / "buffer-1000").mkdir()
    assert keep_run(source, with_weights=True)
    kept = results / source.id
    assert sorted(p.name for p in kept.iterdir()) == [
        "config.yaml", "metrics.jsonl", "networks.pt", "summary.json"]
    assert (kept / "summary.json").read_text() == f"summary.json of {source.id}"
    assert not keep_run(source, with_weights=True)  # nothing new

    curve = tickets["train/td3/single_f10_c1/seed0"]  # no transfer starts from it
    _run_folder(curve, "config.yaml", "metrics.jsonl", "summary.json", "checkpoint.pt")
    assert keep_run(curve, with_weights=False)
    assert not (results / curve.id / "checkpoint.pt").exists()

    # A source finished before runs wrote networks.pt keeps its checkpoint in their place.
    legacy = tickets["train/td3/single_f05_c1/seed1"]
    _run_folder(legacy, "config.yaml", "metrics.jsonl", "summary.json", "checkpoint.pt")
    assert keep_run(legacy, with_weights=True)
    assert (results / legacy.id / "checkpoint.pt").is_file()

    test = tickets["transfer/to_dual/td3/test/seed0"]
    _run_folder(test, "evaluation.json")
    assert keep_run(test, with_weights=False)
    assert [p.name for p in (results / test.id).iterdir()] == ["evaluation.json"]


def test_an_unfinished_run_or_no_results_folder_keeps_nothing(tmp_path, small_spec):
    ticket = plan(small_spec, tmp_path / "runs", results_dir=tmp_path / "results")[0]
    _run_folder(ticket, "config.yaml", "metrics.jsonl", "checkpoint.pt")  # no summary yet
    assert not keep_run(ticket, with_weights=True)
    assert not (tmp_path / "results").exists()
    _run_folder(ticket, "summary.json")
    assert not keep_run(dataclasses.replace(ticket, kept=None), with_weights=True)
    assert keep_run(ticket, with_weights=False)
