"""`aac-rl suite` end to end: the smoke preset, skipping, resuming, failures, backends."""

import dataclasses
import importlib.util
import json
import shutil
from pathlib import Path

import pytest
from omegaconf import OmegaConf

from aac_rl.cli import main
from aac_rl.experiments.backends import run_local
from aac_rl.experiments.plan import plan
from aac_rl.experiments.populations import Population, group_populations, unit_ids
from aac_rl.experiments.spec import SuiteSpec
from aac_rl.experiments.worker import run_job
from aac_rl.train.checkpoint import CHECKPOINT_NAME, NETWORKS_NAME
from aac_rl.train.config import load_config


def smoke_spec() -> SuiteSpec:
    return SuiteSpec.from_dict(OmegaConf.to_container(load_config("suite").experiment))


def test_smoke_suite_then_plot_then_nothing_to_redo(tmp_path, capsys):
    """The acceptance check of the whole pipeline (about a minute on 2 cores), then the next
    session's view of it: the run folders gone, only the results folder left."""
    suite, results = tmp_path / "smoke", tmp_path / "results"
    assert main(["suite", "experiment=smoke", f"output_dir={suite}", f"results_dir={results}",
                 "jobs=2"]) == 0
    lines = capsys.readouterr()
    assert "16 runs: 0 finished, 0 to resume, 16 to start" in lines.out
    assert "16 done" in lines.out
    assert lines.out.count("] done ") == 16  # one line per finished run (the bar: stderr)
    retrain = suite / "transfer/single_to_dual/td3/retrain/seed1"
    summary = json.loads((retrain / "summary.json").read_text())
    assert (summary["frames"], summary["source_frames"]) == (200, 400)
    # The transfer's retrain_overrides reached its re-trains: updates from frame 100, 1 per 4.
    assert summary["updates"] == (200 - 100) // 4
    retrain_config = OmegaConf.load(retrain / "config.yaml")
    assert (retrain_config.env.n_pegs, retrain_config.transfer_learning_starts) == (2, 100)
    test = json.loads((suite / "transfer/single_to_dual/aac_k2/test/seed0/evaluation.json")
                      .read_text())
    assert (test["n_pegs"], test["eval/episodes"], test["source_frames"]) == (2, 2, 400)

    assert main(["plot", f"suite_dir={suite}"]) == 0
    report = (suite / "report/results.md").read_text()
    for row in ("| td3 | 2 |", "| aac_k2 | 2 |", "| td3 tested | 2 |", "| aac_k2 re-trained | 2 |",
                "| aac_k2 from scratch | 2 |"):
        assert row in report
    assert len(list((suite / "report").glob("*.png"))) == 5  # + the performance profiles

    capsys.readouterr()
    assert main(["suite", "experiment=smoke", f"output_dir={suite}", f"results_dir={results}"]) == 0
    assert "16 runs: 16 finished, 0 to resume, 0 to start" in capsys.readouterr().out

    # What the results folder keeps: the small artefacts, the networks of transfer sources only.
    kept = {str(p.relative_to(results)) for p in results.rglob("*") if p.is_file()}
    # suite.json; 12 training runs x (config, metrics, summary); 4 sources' agents; 4 tests
    assert "suite.json" in kept and len(kept) == 1 + 12 * 3 + 4 + 4
    assert {p for p in kept if p.endswith(".pt")} == {
        f"train/{a}/single_f05_c1/seed{s}/networks.pt" for a in ("td3", "aac_k2") for s in (0, 1)}
    assert not any("buffer" in p or "population" in p for p in kept)

    # The next session: only the results folder survived.
    shutil.rmtree(suite)
    assert main(["plot", f"suite_dir={results}", f"output_dir={tmp_path / 'figures'}"]) == 0
    assert (tmp_path / "figures/results.md").read_text() == report
    capsys.readouterr()
    assert main(["suite", "experiment=smoke", f"output_dir={suite}", f"results_dir={results}"]) == 0
    assert "16 runs: 16 finished, 0 to resume, 0 to start" in capsys.readouterr().out
    # A transfer still to do finds its source policy in the results folder.
    for lost in ("transfer/single_to_dual/td3/test/seed0", "transfer/single_to_dual/td3/retrain"):
        shutil.rmtree(results / lost)
    assert main(["suite", "experiment=smoke", f"output_dir={suite}", f"results_dir={results}",
                 "dry_run=true"]) == 0
    listing = capsys.readouterr().out
    assert "16 runs: 13 finished, 0 to resume, 3 to start" in listing
    assert "  done   train/td3/single_f05_c1/seed0  (400 steps)  (in the results folder only)" \
        in listing
    assert main(["suite", "experiment=smoke", f"output_dir={suite}", f"results_dir={results}"]) == 0
    assert "3 done, 13 skipped" in capsys.readouterr().out
    source = str(results / "train/td3/single_f05_c1/seed0/networks.pt")
    assert json.loads((suite / "transfer/single_to_dual/td3/test/seed0/evaluation.json")
                      .read_text())["checkpoint"] == source
    again = json.loads((results / "transfer/single_to_dual/td3/retrain/seed1/summary.json")
                       .read_text())
    assert again["source_frames"] == 400
    assert OmegaConf.load(suite / "transfer/single_to_dual/td3/retrain/seed1/config.yaml"
                          ).init_from == str(results / "train/td3/single_f05_c1/seed1")


def test_a_suite_that_keeps_no_checkpoints_still_runs_its_transfers(tmp_path, capsys):
    """keep_checkpoints=false: every finished run's resume state goes (members' checkpoints,
    populations' checkpoints and buffers) as the run finishes; the results stay, the sources'
    networks feed their transfers, and an extension is refused with the reason. One algorithm
    of the smoke suite (its two seeds a population, its transfer): the other takes the same
    paths."""
    suite = tmp_path / "smoke"
    args = ["suite", "experiment=smoke", "algorithms=[td3]", f"output_dir={suite}",
            "results_dir=null"]
    assert main([*args, "jobs=2", "keep_checkpoints=false"]) == 0
    assert "8 done" in capsys.readouterr().out
    left = [p for p in suite.rglob("*")]
    assert not [p for p in left if p.name == CHECKPOINT_NAME
                or p.name.startswith(("population-", "buffer"))]
    summaries = [p for p in left if p.name == "summary.json"]
    assert len(summaries) == 6 and len([p for p in left if p.name == "evaluation.json"]) == 2
    assert len([p for p in left if p.name == NETWORKS_NAME]) == 6  # every finished run's
    retrain = suite / "transfer/single_to_dual/td3/retrain/seed1/summary.json"
    assert json.loads(retrain.read_text())["source_frames"] == 400

    assert main([*args, "experiment.frames=600"]) == 2
    assert "no checkpoint to extend it from (deleted by keep_checkpoints=false?)" \
        in capsys.readouterr().err


def test_interrupted_run_resumes_to_the_uninterrupted_result(tmp_path, killed_at_evaluation):

    spec = smoke_spec()
    whole = plan(spec, tmp_path / "whole")[0]
    assert run_job(whole).status == "done"

    cut = plan(spec, tmp_path / "cut")[0]
    with killed_at_evaluation(3):  # at 300 frames: its last checkpoint is at 200
        run_job(cut)
    resumed = plan(spec, tmp_path / "cut")[0]
    assert resumed.state == "resume"
    assert run_job(resumed).status == "done"

    assert evaluations(resumed) == evaluations(whole)
    assert [row["frames"] for row in evaluations(whole)] == [100, 200, 300, 400]


def test_an_extended_run_is_the_run_trained_that_long_at_once(tmp_path):
    spec = smoke_spec()
    longer = dataclasses.replace(spec, frames=spec.frames + 200)
    whole = plan(longer, tmp_path / "whole")[0]
    assert run_job(whole).status == "done"

    short = plan(spec, tmp_path / "extended")[0]
    assert run_job(short).status == "done"
    short_seconds = _summary(short)["time/update_s"]
    extended = plan(longer, tmp_path / "extended")[0]
    assert extended.state == "resume"
    assert run_job(extended).status == "done"

    assert evaluations(extended) == evaluations(whole)
    assert _summary(extended)["frames"] == longer.frames
    assert _summary(extended)["time/update_s"] > short_seconds  # the cost of both invocations
    assert plan(longer, tmp_path / "extended")[0].state == "done"


def evaluations(ticket):
    rows = [json.loads(line) for line in open(f"{ticket.path}/metrics.jsonl")]
    return [{k: v for k, v in row.items() if not k.startswith("time/")} for row in rows]


def _summary(ticket):
    return json.loads(open(f"{ticket.path}/summary.json").read())


def test_a_failed_run_blocks_its_dependents_not_the_others(tmp_path):
    spec = smoke_spec()
    tickets = {t.id: t for t in plan(spec, tmp_path)}
    source = tickets["train/td3/single_f05_c1/seed0"]
    broken = dataclasses.replace(source, config_yaml=source.config_yaml.replace(
        "batch_size: 32", "batch_size: 0"))
    dependent = tickets["transfer/single_to_dual/td3/test/seed0"]
    independent = tickets["transfer/single_to_dual/td3/test/seed1"]  # its source: not in the list
    outcomes = []
    run_local([broken, dependent, independent], jobs=1, on_outcome=outcomes.append)
    status = {o.id: o for o in outcomes}
    assert status[broken.id].status == "failed"
    assert "batch_size=0 is invalid" in status[broken.id].error
    assert status[dependent.id].status == "blocked"
    # Not blocked: it ran, and failed only because its source has no networks on disk.
    assert status[independent.id].status == "failed"
    assert "no networks.pt or checkpoint.pt in" in status[independent.id].error


@pytest.mark.skipif(importlib.util.find_spec("ray") is not None, reason="Ray is installed")
def test_ray_backend_without_ray_says_how_to_get_it(tmp_path, capsys):
    assert main(["suite", f"output_dir={tmp_path}", "results_dir=null", "backend=ray"]) == 2
    assert "pip install 'ray[default]'" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # failed before any work


def test_ray_backend_runs_populations_and_sources_before_their_transfers(
    tmp_path, capsys, monkeypatch
):
    """On a real local Ray runtime (2 CPUs, started and shut down by the suite); runs only
    where Ray is installed (an optional dependency; CI installs it)."""
    ray = pytest.importorskip("ray")
    # Ray's dashboard names the cloud provider at start-up from ~/ray_bootstrap_config.yaml
    # and, when that file is missing, by probing cloud metadata services (169.254.169.254).
    # A home with an empty bootstrap config keeps the runtime off the network.
    home = tmp_path / "home"
    home.mkdir()
    (home / "ray_bootstrap_config.yaml").write_text("{}\n")
    monkeypatch.setenv("HOME", str(home))
    suite, results = tmp_path / "ray", tmp_path / "results"
    assert main(["suite", f"output_dir={suite}", f"results_dir={results}", "backend=ray",
                 "jobs=2"]) == 0
    assert "16 done" in capsys.readouterr().out
    assert not ray.is_initialized()  # the suite's own runtime is shut down
    # the seeds of each training group ran as one population (one Ray task)
    assert (suite / "train/td3/single_f05_c1/population-seed0-seed1.pt").is_file()
    assert (suite / "transfer/single_to_dual/aac_k2/retrain/population-seed0-seed1.pt").is_file()
    test = json.loads((suite / "transfer/single_to_dual/td3/test/seed0/evaluation.json")
                      .read_text())
    assert test["source_frames"] == 400
    assert (results / "transfer/single_to_dual/td3/test/seed0/evaluation.json").is_file()


def test_failures_are_logged_in_the_run_folder_and_fail_the_suite(tmp_path, monkeypatch, capsys):
    import aac_rl.experiments.runner as runner
    from aac_rl.experiments.spec import SuiteConfig
    from aac_rl.experiments.worker import Outcome

    def fake_backend(units, *, jobs, on_outcome):  # the first run fails, the rest finish
        ids = [run_id for unit in units for run_id in unit_ids(unit)]
        on_outcome(Outcome(ids[0], "failed", error="Traceback...\nRuntimeError: boom"))
        for run_id in ids[1:]:
            on_outcome(Outcome(run_id, "done", 1.0, {"eval/success_rate": 0.5}))

    monkeypatch.setattr(runner, "run_local", fake_backend)
    spec = smoke_spec()
    result = runner.run_suite(spec, SuiteConfig(output_dir=str(tmp_path)), progress=False)
    first = tmp_path / "train/td3/single_f05_c1/seed0"
    assert [o.id for o in result.failed] == [str(first.relative_to(tmp_path))]
    assert (first / "error.log").read_text().endswith("RuntimeError: boom")
    out = capsys.readouterr().out
    assert "(RuntimeError: boom)" in out and "15 done, 1 failed" in out
    assert (tmp_path / "suite.json").is_file()
    assert main(["suite", f"output_dir={tmp_path}", "results_dir=null", "dry_run=true"]) == 0
    listing = capsys.readouterr().out  # the fake backend wrote no results: all still to run
    assert "16 to start" in listing
    assert "  new    train/td3/single_f05_c1/seed0  (400 steps)" in listing

    monkeypatch.setattr(runner, "run_local", lambda units, *, jobs, on_outcome: [
        on_outcome(Outcome(run_id, "done")) for unit in units for run_id in unit_ids(unit)])
    assert not runner.run_suite(spec, SuiteConfig(output_dir=str(tmp_path)), progress=False).failed
    assert not (first / "error.log").exists()  # the retry's success clears it


def test_a_suite_run_for_some_of_its_algorithms_plans_their_runs_only(tmp_path, capsys):
    assert main(["suite", "experiment=smoke", "algorithms=[aac_k2]", f"output_dir={tmp_path}",
                 "results_dir=null", "dry_run=true"]) == 0
    listing = capsys.readouterr().out
    # aac_k2's half of smoke: 2 curves, and on the transfer 2 tests, 2 re-trains, 2 from scratch
    assert "8 runs: 0 finished, 0 to resume, 8 to start" in listing
    assert "  new    transfer/single_to_dual/aac_k2/retrain/seed1" in listing
    assert "td3" not in listing
    assert main(["suite", "experiment=smoke", "algorithms=[sac]", f"output_dir={tmp_path}",
                 "results_dir=null"]) == 2
    assert "algorithms=['sac'] is invalid: ['sac']; allowed: a non-empty list of " \
        "experiment.algorithms ['td3', 'aac_k2']" in capsys.readouterr().err
    assert not any(tmp_path.iterdir())  # refused before any work


def test_runs_differing_only_in_seed_train_as_populations(tmp_path):
    spec = smoke_spec()
    tickets = plan(spec, tmp_path)
    units = group_populations(tickets, population_size=10)
    populations = [u for u in units if isinstance(u, Population)]
    # every training run is in a population of its two seeds; tests stay alone
    assert all(len(p.tickets) == 2 for p in populations)
    assert sum(len(p.tickets) for p in populations) == sum(t.job.kind != "test" for t in tickets)
    assert {t.job.seed for t in populations[0].tickets} == {0, 1}
    seen: set[str] = set()
    for unit in units:  # every unit after the units that hold its sources
        tickets_of = unit.tickets if isinstance(unit, Population) else (unit,)
        assert all(t.job.source is None or t.job.source in seen for t in tickets_of)
        seen.update(unit_ids(unit))
    assert all(isinstance(u, type(tickets[0])) for u in group_populations(tickets, 1))
    split = group_populations(tickets, population_size=1)
    assert len(split) == len(tickets)


def test_adinfohrl_seeds_of_a_suite_train_one_per_process(tmp_path):
    """adInfoHRL is not stacked over runs: a suite keeps each of its seeds alone (grouping
    them made every adInfoHRL run of a suite fail) and the run trains."""
    from aac_rl.experiments.worker import run_unit

    data = OmegaConf.to_container(load_config("suite").experiment)
    data.update(algorithms={"td3": ["algo=td3"], "hrl": ["algo=adinfohrl"]}, transfers=[],
                frames=100)
    units = group_populations(plan(SuiteSpec.from_dict(data), tmp_path), population_size=10)
    assert sorted((u.tickets[0].job.algorithm, len(u.tickets)) for u in units) == [
        ("hrl", 1), ("hrl", 1), ("td3", 2)]
    hrl = next(u for u in units if u.tickets[0].job.algorithm == "hrl")
    assert [o.status for o in run_unit(hrl)] == ["done"]
    assert (Path(hrl.tickets[0].path) / "summary.json").is_file()


def test_a_killed_population_of_a_suite_resumes_exactly(tmp_path, killed_at_evaluation):
    from aac_rl.experiments.worker import run_unit

    spec = smoke_spec()

    def first_population(suite_dir):
        units = group_populations(plan(spec, suite_dir), population_size=10)
        return next(u for u in units if isinstance(u, Population))

    whole = first_population(tmp_path / "whole")
    assert [o.status for o in run_unit(whole)] == ["done", "done"]
    cut = first_population(tmp_path / "cut")
    with killed_at_evaluation(3):  # at 300 frames: its last checkpoint is at 200
        run_unit(cut)
    resumed = first_population(tmp_path / "cut")
    assert resumed.state == "resume" and resumed.ids == whole.ids
    assert [o.status for o in run_unit(resumed)] == ["done", "done"]
    for done, again in zip(whole.tickets, resumed.tickets):
        assert evaluations(again) == evaluations(done)
