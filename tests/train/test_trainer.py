"""The training loop at a tiny scale: it runs, evaluates, checkpoints, resumes exactly."""

import json
import math

import pytest
import torch

from aac_rl.train.config import Experiment, load_config
from aac_rl.train.evaluate_checkpoint import evaluate_checkpoint
from aac_rl.train.trainer import EVAL_SEED_OFFSET, train


def _run(overrides, **kwargs):
    cfg = load_config("train", overrides)
    return train(Experiment.from_config(cfg), **kwargs)


def _evals(run_dir):
    lines = (run_dir / "metrics.jsonl").read_text().splitlines()
    return [
        {k: v for k, v in json.loads(line).items() if not k.startswith("time/")} for line in lines
    ]


@pytest.mark.parametrize("algo", ["ddpg", "td3", "aac", "adinfohrl"])
def test_every_algorithm_trains_and_evaluates(algo, tiny_overrides, tmp_path):
    summary = _run(tiny_overrides(f"algo={algo}", run=algo))
    assert summary["frames"] == 200
    assert summary["updates"] == 200 - 50  # one per frame after the random frames
    machine = summary["machine"]  # which machine trained it: curves differ between machines
    assert machine["torch"] == torch.__version__ and machine["device"] == "cpu"
    assert machine["cpu_capability"] == torch.backends.cpu.get_cpu_capability()
    evals = _evals(tmp_path / algo)
    assert [e["frames"] for e in evals] == [100, 200]
    assert 0.0 <= evals[-1]["eval/success_rate"] <= 1.0
    assert (tmp_path / algo / "checkpoint.pt").is_file()


def test_same_seed_same_metrics(tiny_overrides, tmp_path):
    _run(tiny_overrides(run="a"))
    _run(tiny_overrides(run="b"))
    assert _evals(tmp_path / "a") == _evals(tmp_path / "b")


def _eval_summary(summary):
    """The summary without wall-clock times, as JSON (so that NaN equals NaN)."""
    kept = {k: v for k, v in summary.items() if not k.startswith("time/")}
    return json.dumps(kept, sort_keys=True)


@pytest.mark.parametrize(
    ("eval_every", "dying_eval"),
    [
        (100, 3),  # evaluations on the checkpoints (100, 200, 300): killed in the last segment
        (150, 2),  # evaluations between them: the learning means since 150 are checkpointed
    ],
)
def test_killed_and_resumed_run_equals_uninterrupted_run(
    tiny_overrides, tmp_path, monkeypatch, eval_every, dying_eval
):
    settings = ("total_frames=300", f"eval_every={eval_every}")
    whole = _run(tiny_overrides(*settings, run="whole"))

    # Kill the second run in the middle of its last segment, after it logged an evaluation
    # that the resumed run must redo rather than duplicate.
    import aac_rl.train.trainer as trainer

    real_evaluate, calls = trainer.evaluate_batched, []

    def evaluate_then_die(*args, **kwargs):
        calls.append(1)
        (result,) = real_evaluate(*args, **kwargs)
        if len(calls) == dying_eval:
            trainer._record(tmp_path / "cut", None, 250, result.as_metrics())
            raise KeyboardInterrupt
        return [result]

    monkeypatch.setattr(trainer, "evaluate_batched", evaluate_then_die)
    with pytest.raises(KeyboardInterrupt):
        _run(tiny_overrides(*settings, run="cut"))
    monkeypatch.setattr(trainer, "evaluate_batched", real_evaluate)
    resumed = _run(tiny_overrides(*settings, run="cut"), resume=True)

    assert _evals(tmp_path / "cut") == _evals(tmp_path / "whole")
    assert _eval_summary(resumed) == _eval_summary(whole)


@pytest.mark.parametrize(
    ("settings", "members", "short"),
    [
        (("algo=td3", "seeds=[0,1]"), ("seed0", "seed1"), 150),  # a population, cut mid-segment
        (("algo=adinfohrl",), ("",), 100),  # a single run, cut on a checkpoint
    ],
)
def test_a_longer_run_passes_through_the_shorter_one(
    settings, members, short, tiny_overrides, tmp_path
):
    """Nothing before a frame depends on total_frames: a suite reads a from-scratch baseline
    off the first frames of a longer learning curve with the same config."""
    _run(tiny_overrides(*settings, "eval_every=50", "total_frames=300", run="long"))
    _run(tiny_overrides(*settings, "eval_every=50", f"total_frames={short}", run="short"))
    for member in members:
        shorter = _evals(tmp_path / "short" / member)
        assert [e["frames"] for e in shorter] == list(range(50, short + 1, 50))
        longer = [e for e in _evals(tmp_path / "long" / member) if e["frames"] <= short]
        assert shorter == longer


def test_each_evaluation_row_carries_the_learning_means_since_the_last(tiny_overrides, tmp_path):
    _run(tiny_overrides("algo=td3", "logger=csv", run="means"))
    rows = _evals(tmp_path / "means")
    # updates start at 50 frames: each row averages the batches since the previous row
    assert {"train/loss_critic", "train/pred_value", "train/loss_actor"} <= rows[0].keys()
    logged = tmp_path / "means/logs/means/scalars/train/pred_value.csv"
    steps_values = [tuple(map(float, line.split(","))) for line in logged.read_text().split()]
    for row, (low, high) in zip(rows, [(0, 100), (100, 200)]):
        window = [value for step, value in steps_values if low < step <= high]
        assert row["train/pred_value"] == pytest.approx(sum(window) / len(window))


def test_resuming_a_finished_segment_keeps_the_last_evaluation(tiny_overrides, tmp_path):
    """A run killed after its last checkpoint but before its summary still reports metrics."""
    whole = _run(tiny_overrides(run="done"))
    (tmp_path / "done" / "summary.json").unlink()
    again = _run(tiny_overrides(run="done"), resume=True)
    assert "eval/success_rate" in again
    assert _eval_summary(again) == _eval_summary(whole)


def test_option_network_metrics_reach_the_logger(tiny_overrides, tmp_path):
    _run(tiny_overrides("algo=adinfohrl", "algo.option_update_every=100",
                        "algo.option_update_iters=2", "logger=csv", run="hrl"))
    scalars = tmp_path / "hrl/logs/hrl/scalars"
    logged = {str(path.relative_to(scalars)) for path in scalars.rglob("*.csv")}
    assert {"train/loss_qvalue.csv", "train/loss_option.csv", "train/option_marginal/0.csv",
            "train/option_marginal/1.csv"} <= logged, sorted(logged)


@pytest.mark.parametrize("algo", ["td3", "adinfohrl"])
def test_evaluate_replays_the_runs_last_evaluation(algo, tiny_overrides, tmp_path):
    """`aac-rl evaluate` on the run's env and seed replays the run's last evaluation: the
    evaluator's env scales the observation as the trainer's did (unscaled, the same weights
    act differently), and adInfoHRL's gating scores the options with the run's own target
    networks (with copies of the online ones, it picks other options)."""
    scale = "algo.observation_scale=[2,2,20,5,5,5,5,5,10,0.2,0.2,0.2]"
    _run(tiny_overrides(f"algo={algo}", scale, "algo.actor_last_layer_init=0", run="scaled"))
    last = _evals(tmp_path / "scaled")[-1]
    seed = f"seed={0 + EVAL_SEED_OFFSET}"  # the run's seed is 0
    cfg = load_config("evaluate", [f"checkpoint={tmp_path / 'scaled'}", "episodes=2", seed])
    replayed = evaluate_checkpoint(cfg, use_run_env=True)
    for name in ("eval/success_rate", "eval/mean_return", "eval/mean_peak_force"):
        assert replayed[name] == pytest.approx(last[name], rel=1e-6), name


def test_per_episode_records_detail_the_evaluation(tiny_overrides, tmp_path):
    """`aac-rl evaluate per_episode=true`: one record per episode, agreeing with the summary;
    the end pose in the task's millimetres (the agent's observation scaling undone: a
    success ends at the goal depth, 40 mm below the hole top, not at 40 / 20); adInfoHRL's
    option use over the episode's steps."""
    scale = "algo.observation_scale=[2,2,20,5,5,5,5,5,10,0.2,0.2,0.2]"
    _run(tiny_overrides("algo=adinfohrl", "algo.num_options=3", scale,
                        "algo.actor_last_layer_init=0", run="hrl"))
    cfg = load_config("evaluate", [f"checkpoint={tmp_path / 'hrl'}", "episodes=3",
                                   "per_episode=true"])
    metrics = evaluate_checkpoint(cfg, use_run_env=True)
    records = metrics["episodes"]
    assert len(records) == 3
    outcomes = [record["outcome"] for record in records]
    assert outcomes.count("success") / 3 == metrics["eval/success_rate"]
    assert outcomes.count("time_out") == metrics["eval/timeout_episodes"]
    mean_return = sum(record["episode_return"] for record in records) / 3
    assert mean_return == pytest.approx(metrics["eval/mean_return"], abs=1e-6)
    assert "success" in outcomes, outcomes  # the residual policy starts as the controller
    goal = -Experiment.from_config(load_config("train", tiny_overrides())).env.goal_depth_mm
    for record in records:
        depth = record["final_observation"]["z_mm"]
        assert (depth <= goal) == (record["outcome"] == "success"), (depth, record["outcome"])
        assert len(record["option_steps"]) == 3 and sum(record["option_steps"]) == record["steps"]
    # The critic's estimate of each episode's own first step (the start offsets differ).
    estimates = [record["critic_estimate"] for record in records]
    assert all(math.isfinite(value) for value in estimates) and len(set(estimates)) == 3
