"""The grid: every run once, deterministic folders, sources before what is built on them."""

from aac_rl.experiments.grid import expand, runs_of
from aac_rl.experiments.spec import Condition, SuiteSpec


def spec(**changes):
    data = {
        "name": "demo",
        "algorithms": {"td3": ["algo=td3"], "aac_k2": ["algo=aac", "algo.num_snapshots=2"]},
        "tasks": ["single"],
        "settings": ["f05_c1"],
        "seeds": [0, 1],
        "frames": 1000,
        "transfer_frames": 500,
        "overrides": ["env.episode_steps=25", "eval_episodes=2"],
        "transfers": [
            {"name": "s2t", "source": {"task": "single", "setting": "f05_c1"},
             "target": {"task": "triple", "setting": "f05_c1"}},
            {"name": "d2t", "source": {"task": "dual", "setting": "f05_c1"},
             "target": {"task": "triple", "setting": "f05_c1"}},
        ],
    }
    data.update(changes)
    return SuiteSpec.from_dict(data)


def test_counts_and_sharing():
    jobs = expand(spec())
    ids = [j.id for j in jobs]
    assert len(ids) == len(set(ids))
    kinds = [j.kind for j in jobs]
    # 2 algorithms x 2 seeds: curves on single (shared with s2t's source) + d2t's dual sources;
    # a test and a re-train per transfer; one scratch baseline shared by both (same target).
    assert kinds.count("train") == 2 * 2 * 2
    assert kinds.count("test") == kinds.count("retrain") == 2 * 2 * 2
    assert kinds.count("scratch") == 2 * 2
    assert "train/td3/single_f05_c1/seed1" in ids
    assert "scratch/aac_k2/triple_f05_c1/seed0" in ids
    assert "transfer/d2t/td3/retrain/seed1" in ids


def test_every_source_precedes_its_dependents():
    jobs = expand(spec())
    position = {j.id: i for i, j in enumerate(jobs)}
    dependents = [j for j in jobs if j.source is not None]
    assert {j.kind for j in dependents} == {"test", "retrain"}
    for job in dependents:
        source = jobs[position[job.source]]
        assert position[job.source] < position[job.id]
        assert (source.kind, source.algorithm, source.seed) == ("train", job.algorithm, job.seed)
        assert source.frames == 1000


def test_overrides_of_a_run():
    jobs = {j.id: j for j in expand(spec())}
    curve = jobs["train/aac_k2/single_f05_c1/seed1"]
    assert curve.overrides == ("algo=aac", "algo.num_snapshots=2", "env=single", "setting=f05_c1",
                               "seed=1", "total_frames=1000", "env.episode_steps=25",
                               "eval_episodes=2")
    retrain = jobs["transfer/s2t/aac_k2/retrain/seed1"]
    assert "env=triple" in retrain.overrides and "total_frames=500" in retrain.overrides
    assert retrain.source == "train/aac_k2/single_f05_c1/seed1"
    test = jobs["transfer/s2t/aac_k2/test/seed1"]
    assert test.frames == 0 and test.overrides == ("env.episode_steps=25",)  # env keys only


def test_a_transfers_retrain_overrides_reach_its_retrains_only():
    s2t = {"name": "s2t", "source": {"task": "single", "setting": "f05_c1"},
           "target": {"task": "triple", "setting": "f05_c1"},
           "retrain_overrides": ["transfer_learning_starts=100"]}
    jobs = expand(spec(transfers=[s2t]))
    changed = {j.id for j in jobs if "transfer_learning_starts=100" in j.overrides}
    assert changed == {j.id for j in jobs if j.kind == "retrain"} and len(changed) == 2 * 2
    retrain = {j.id: j for j in jobs}["transfer/s2t/td3/retrain/seed0"]
    assert retrain.overrides[-1] == "transfer_learning_starts=100"  # after the suite's own
    # Its from-scratch baselines and tests are those of the plain transfer.
    plain = {j.id: j for j in expand(spec(transfers=[{**s2t, "retrain_overrides": []}]))}
    assert all(plain[j.id] == j for j in jobs if j.kind != "retrain")


def test_expansion_is_deterministic():
    assert expand(spec()) == expand(spec())


def test_a_transfer_can_name_the_algorithms_it_transfers():
    base = spec()
    s2t = {"name": "s2t", "source": {"task": "single", "setting": "f05_c1"},
           "target": {"task": "triple", "setting": "f05_c1"}, "algorithms": ["aac_k2"]}
    jobs = expand(spec(transfers=[s2t]))
    transferred = {j.algorithm for j in jobs if j.kind != "train"}
    assert transferred == {"aac_k2"}
    assert sum(j.kind == "retrain" for j in jobs) == len(base.seeds)
    # The learning curves are still those of every algorithm.
    assert {j.algorithm for j in jobs if j.kind == "train"} == {"td3", "aac_k2"}


def test_a_suite_can_run_the_transfer_tests_alone():
    jobs = expand(spec(transfer_modes=["test"]))
    assert {j.kind for j in jobs} == {"train", "test"}
    assert sum(j.kind == "test" for j in jobs) == 2 * 2 * 2  # transfers x algorithms x seeds
    retrain_only = expand(spec(transfer_modes=["retrain"]))
    assert {j.kind for j in retrain_only} == {"train", "retrain", "scratch"}
    # The runs they share are the same runs, so a suite can do the tests first.
    shared = {j.id: j for j in expand(spec())}
    assert all(shared[j.id] == j for j in jobs + retrain_only)


def test_a_baseline_on_a_learning_curves_condition_is_read_off_those_curves():
    """A transfer to a condition with learning curves runs no from-scratch baseline: the
    curves' first transfer_frames frames are that run."""
    single_to_dual = {"name": "s2d", "source": {"task": "single", "setting": "f05_c1"},
                      "target": {"task": "dual", "setting": "f05_c1"}}
    shared = spec(tasks=["single", "dual"], transfers=[single_to_dual])
    jobs = expand(shared)
    assert "scratch" not in {j.kind for j in jobs}
    dual = Condition("dual", "f05_c1")
    baseline = runs_of(jobs, shared, "scratch", "td3", dual)
    assert [(j.id, j.kind, j.frames) for j in baseline] == [
        (f"train/td3/dual_f05_c1/seed{seed}", "scratch", 500) for seed in (0, 1)]
    # Without curves there, or with curves shorter than the re-train, the baseline is run.
    for separate in (spec(transfers=[single_to_dual]),
                     spec(tasks=["single", "dual"], transfers=[single_to_dual], frames=400)):
        jobs = expand(separate)
        assert [j.id for j in runs_of(jobs, separate, "scratch", "td3", dual)] == [
            f"scratch/td3/dual_f05_c1/seed{seed}" for seed in (0, 1)]
        assert all(j.frames == 500 for j in runs_of(jobs, separate, "scratch", "td3", dual))
