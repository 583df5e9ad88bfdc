"""Planning: every config composed and validated up front, each run's state read from disk."""

import json

import pytest
from omegaconf import OmegaConf

from aac_rl.experiments.plan import plan
from aac_rl.experiments.spec import SuiteSpec


def test_states_and_composed_configs(tmp_path, small_spec):
    tickets = {t.id: t for t in plan(small_spec, tmp_path)}
    assert {t.state for t in tickets.values()} == {"new"}
    curve = OmegaConf.create(tickets["train/aac_k2/single_f05_c1/seed2"].config_yaml)
    assert (curve.algo.algo, curve.algo.num_snapshots, curve.seed) == ("aac", 2, 2)
    assert (curve.env.n_pegs, curve.env.friction, curve.total_frames) == (1, 0.5, 1000)
    assert curve.output_dir == str(tmp_path / "train/aac_k2/single_f05_c1/seed2")
    assert curve.progress is False
    retrain = OmegaConf.create(tickets["transfer/to_dual/td3/retrain/seed1"].config_yaml)
    assert retrain.init_from == str(tmp_path / "train/td3/single_f05_c1/seed1")
    assert (retrain.env.n_pegs, retrain.total_frames) == (2, 500)
    test_ticket = tickets["transfer/to_dual/td3/test/seed1"]
    test = OmegaConf.create(test_ticket.config_yaml)
    assert test.checkpoint == retrain.init_from and test.env.n_pegs == 2
    assert test.episodes == curve.eval_episodes
    assert test_ticket.work == test.episodes * test.env.episode_steps

    done = tmp_path / "train/td3/single_f05_c1/seed0"
    resumed = tmp_path / "scratch/td3/dual_f05_c1/seed0"
    for folder, name in ((done, "summary.json"), (resumed, "checkpoint.pt")):
        folder.mkdir(parents=True)
        (folder / name).write_text("{}")
    (tmp_path / "transfer/to_dual/td3/test/seed0").mkdir(parents=True)
    (tmp_path / "transfer/to_dual/td3/test/seed0/evaluation.json").write_text("{}")
    states = {t.id: t.state for t in plan(small_spec, tmp_path)}
    assert states[str(done.relative_to(tmp_path))] == "done"
    assert states[str(resumed.relative_to(tmp_path))] == "resume"
    assert states["transfer/to_dual/td3/test/seed0"] == "done"
    assert list(states.values()).count("new") == len(states) - 3


def test_a_folder_of_another_experiment_is_an_error(tmp_path, small_spec):
    ticket = plan(small_spec, tmp_path)[0]
    saved = OmegaConf.create(ticket.config_yaml)
    saved.algo.batch_size = 7
    run = tmp_path / ticket.id
    run.mkdir(parents=True)
    OmegaConf.save(saved, run / "config.yaml")
    with pytest.raises(ValueError, match=rf"run {ticket.id}: .*algo.batch_size: 7 -> 200"):
        plan(small_spec, tmp_path)


def test_the_same_experiment_elsewhere_is_not(tmp_path, small_spec):
    """Folders may move: the saved output_dir / init_from are not part of the comparison."""
    ticket = plan(small_spec, tmp_path / "old")[0]
    run = tmp_path / "new" / ticket.id
    run.mkdir(parents=True)
    (run / "config.yaml").write_text(ticket.config_yaml)
    (run / "summary.json").write_text("{}")
    assert plan(small_spec, tmp_path / "new")[0].state == "done"


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"tasks": ["quadruple"]}, r"run train/td3/quadruple_f05_c1/seed0: .*env/quadruple"),
        ({"overrides": ["algo.batch_size=0"]}, r"run train/td3/single_f05_c1/seed0: .*batch_size"),
        ({"overrides": ["algo.colour=red"]}, r"run train/td3/single_f05_c1/seed0: .*colour"),
    ],
)
def test_bad_run_config_fails_before_any_run_naming_it(tmp_path, small_spec, change, message):
    data = {**small_spec.__dict__, "transfers": [], **change}
    spec = SuiteSpec(**data)
    with pytest.raises(ValueError, match=message):
        plan(spec, tmp_path)
    assert not any(tmp_path.iterdir())  # nothing was written


def _finished(tmp_path, ticket, frames, **summary):
    """Make the folder of ``ticket`` look like a run that finished after ``frames`` frames."""
    run = tmp_path / ticket.id
    run.mkdir(parents=True, exist_ok=True)
    saved = OmegaConf.create(ticket.config_yaml)
    saved.total_frames = frames
    OmegaConf.save(saved, run / "config.yaml")
    (run / "summary.json").write_text(json.dumps({"frames": frames, **summary}))
    return run


def test_a_larger_budget_extends_a_finished_run(tmp_path, small_spec):
    ticket = plan(small_spec, tmp_path)[0]
    run = _finished(tmp_path, ticket, small_spec.frames // 2)
    with pytest.raises(ValueError, match=rf"run {ticket.id}: finished at 500 frames .* no "
                                         "checkpoint to extend it from"):
        plan(small_spec, tmp_path)
    (run / "checkpoint.pt").write_text("")
    assert plan(small_spec, tmp_path)[0].state == "resume"


def test_a_smaller_budget_is_an_error(tmp_path, small_spec):
    ticket = plan(small_spec, tmp_path)[0]
    _finished(tmp_path, ticket, 2 * small_spec.frames)
    with pytest.raises(ValueError, match=rf"run {ticket.id}: .*total_frames=2000, more than the "
                                         "1000 asked now"):
        plan(small_spec, tmp_path)


@pytest.mark.parametrize("kind", ["retrain", "test"])
def test_a_transfer_from_a_since_extended_source_is_an_error(tmp_path, small_spec, kind):
    tickets = {t.id: t for t in plan(small_spec, tmp_path)}
    transfer = tickets[f"transfer/to_dual/td3/{kind}/seed0"]
    record = {"source_frames": small_spec.frames // 2}
    if kind == "retrain":
        _finished(tmp_path, transfer, small_spec.transfer_frames, **record)
    else:
        (tmp_path / transfer.id).mkdir(parents=True)
        (tmp_path / transfer.id / "evaluation.json").write_text(json.dumps(record))
    with pytest.raises(ValueError, match=rf"run {transfer.id}: was built on "
                                         r"train/td3/single_f05_c1/seed0 after 500 frames, but "
                                         "that run now trains for 1000"):
        plan(small_spec, tmp_path)
    record["source_frames"] = small_spec.frames
    name = "summary.json" if kind == "retrain" else "evaluation.json"
    (tmp_path / transfer.id / name).write_text(json.dumps(
        {"frames": small_spec.transfer_frames, **record}))
    assert {t.id: t for t in plan(small_spec, tmp_path)}[transfer.id].state == "done"


def test_a_run_kept_only_in_the_results_folder_is_finished(tmp_path, small_spec):
    """Its transfers read the policy kept there; its run folder is not needed."""
    results, runs = tmp_path / "results", tmp_path / "runs"
    source = plan(small_spec, runs, results_dir=results)[0]
    assert source.kept == str(results / source.id) and source.weights == source.path
    kept = _finished(results, source, small_spec.frames)
    (kept / "networks.pt").write_text("")
    tickets = {t.id: t for t in plan(small_spec, runs, results_dir=results)}
    assert tickets[source.id].state == "done"
    assert tickets[source.id].weights == str(kept)
    retrain = OmegaConf.create(tickets["transfer/to_dual/td3/retrain/seed0"].config_yaml)
    test = OmegaConf.create(tickets["transfer/to_dual/td3/test/seed0"].config_yaml)
    assert retrain.init_from == test.checkpoint == str(kept)
    # Without the results folder the same run is still to do.
    assert plan(small_spec, runs)[0].state == "new"
    # A run folder with a checkpoint wins: the run is under way there.
    (runs / source.id).mkdir(parents=True)
    (runs / source.id / "checkpoint.pt").write_text("")
    assert plan(small_spec, runs, results_dir=results)[0].state == "resume"


def test_a_kept_run_is_not_extended_and_not_reused_for_another_experiment(tmp_path, small_spec):
    results, runs = tmp_path / "results", tmp_path / "runs"
    ticket = plan(small_spec, runs, results_dir=results)[0]
    kept = _finished(results, ticket, small_spec.frames // 2)
    (kept / "networks.pt").write_text("")  # a source's kept networks: no replay buffer
    with pytest.raises(ValueError, match=rf"run {ticket.id}: finished at 500 frames and is now "
                                         "asked for 1000, but only its results folder .* without "
                                         "the replay buffer"):
        plan(small_spec, runs, results_dir=results)
    saved = OmegaConf.load(kept / "config.yaml")
    saved.total_frames, saved.algo.batch_size = small_spec.frames, 7
    OmegaConf.save(saved, kept / "config.yaml")
    with pytest.raises(ValueError, match=rf"run {ticket.id}: .*algo.batch_size: 7 -> 200"):
        plan(small_spec, runs, results_dir=results)


def test_a_transfer_whose_kept_source_has_no_policy_is_an_error(tmp_path, small_spec):
    results, runs = tmp_path / "results", tmp_path / "runs"
    source = plan(small_spec, runs, results_dir=results)[0]
    _finished(results, source, small_spec.frames)  # kept without its networks.pt
    with pytest.raises(ValueError, match=rf"run transfer/to_dual/td3/test/seed0: its source "
                                         rf"{source.id} finished, but .* has no networks.pt"):
        plan(small_spec, runs, results_dir=results)
