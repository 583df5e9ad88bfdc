"""Transfer: a trained agent tested on another task, and re-trained from its checkpoint."""

import json

import imageio.v2 as imageio
import torch

from aac_rl.train.checkpoint import load_checkpoint
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.evaluate_checkpoint import evaluate_checkpoint
from aac_rl.train.trainer import train


def _policy_weights(run_dir):
    agent_state = load_checkpoint(run_dir)["agent"]
    return {k: v for k, v in _flatten(agent_state) if "actor" in k}


def _flatten(state, prefix=""):
    for key, value in state.items():
        if isinstance(value, dict):
            yield from _flatten(value, f"{prefix}{key}.")
        elif isinstance(value, torch.Tensor):
            yield f"{prefix}{key}", value


def test_single_peg_policy_is_tested_and_retrained_on_the_dual_task(tiny_overrides, tmp_path):
    train(Experiment.from_config(load_config("train", tiny_overrides(run="source"))))
    source = tmp_path / "source"

    cfg = load_config(
        "evaluate",
        [f"checkpoint={source}", "env=dual", "env.episode_steps=40", "episodes=2", "video=true"],
    )
    metrics = evaluate_checkpoint(cfg, use_run_env=False)
    assert metrics["n_pegs"] == 2 and metrics["eval/episodes"] == 2
    written = json.loads((source / "evaluate_2peg_f0.5_c1.0.json").read_text())
    assert written["eval/success_rate"] == metrics["eval/success_rate"]
    frames = imageio.mimread(metrics["video"])
    assert len(frames) >= 1 and frames[0].shape == (240, 320, 3)

    # Fewer frames than a batch: no update happens, so the re-trained run must end with
    # exactly the source's policy — proof that it was loaded, not re-initialised.
    retrain = tiny_overrides(f"init_from={source}", "env=dual", "total_frames=20",
                             "checkpoint_every=20", "eval_every=20", run="retrain")
    summary = train(Experiment.from_config(load_config("train", retrain)))
    assert summary["updates"] == 0
    source_weights = _policy_weights(source)
    retrained_weights = _policy_weights(tmp_path / "retrain")
    assert source_weights and source_weights.keys() == retrained_weights.keys()
    for name, value in source_weights.items():
        torch.testing.assert_close(retrained_weights[name], value, rtol=0, atol=0, msg=name)
