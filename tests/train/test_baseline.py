"""The scripted baseline plays exactly the episodes the trainer evaluates a run on."""

import json

import pytest

from aac_rl.train.baseline import scripted_baseline
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.trainer import train


def test_equals_an_untrained_zero_residual_population_at_its_first_evaluation(
    tiny_overrides, tmp_path
):
    # A zero-initialised actor on a residual task is the controller until its first update;
    # with the random phase (150 frames) past the first evaluation (100), none has happened.
    cfg = load_config("train", tiny_overrides(
        "env=search_single", "algo=td3", "algo.actor_last_layer_init=0",
        "algo.init_random_frames=150", "total_frames=100", "eval_episodes=3",
        "seeds=[0,1]", run="pop"))
    experiment = Experiment.from_config(cfg)
    train(experiment)
    members = experiment.members()
    expected = scripted_baseline(members)
    for member, result in zip(members, expected):
        row = json.loads((tmp_path / "pop" / f"seed{member.run.seed}" / "metrics.jsonl")
                         .read_text().splitlines()[0])
        assert row["frames"] == 100
        assert row["eval/mean_return"] == pytest.approx(result.mean_return, abs=1e-6)
        assert row["eval/success_rate"] == result.success_rate
    assert expected[0].mean_return != expected[1].mean_return  # each seed its own episodes


def test_refuses_runs_of_different_tasks(tiny_overrides):
    runs = [Experiment.from_config(load_config("train", tiny_overrides(f"env={task}")))
            for task in ("single", "dual")]
    with pytest.raises(ValueError, match="one task"):
        scripted_baseline(runs)
