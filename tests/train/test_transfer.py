"""Transfer: a trained agent tested on another task, and re-trained from its networks."""

import json

import imageio.v2 as imageio
import pytest
import torch

from aac_rl.train.checkpoint import load_checkpoint, load_networks
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.evaluate_checkpoint import evaluate_checkpoint
from aac_rl.train.trainer import train


def _networks(run_dir):
    networks, frames, path = load_networks(run_dir, networks_of=None)  # networks.pt: no agent
    assert path.name == "networks.pt"
    return networks["loss"], frames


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
    # exactly the source's networks — proof that they were loaded, not re-initialised — and
    # with targets that copy them (a fresh start from the source's networks, not its targets).
    retrain = tiny_overrides(f"init_from={source}", "env=dual", "total_frames=20",
                             "checkpoint_every=20", "eval_every=20", run="retrain")
    summary = train(Experiment.from_config(load_config("train", retrain)))
    assert summary["updates"] == 0 and summary["source_frames"] == 200
    source_networks, frames = _networks(source)
    retrained_networks, _ = _networks(tmp_path / "retrain")
    assert frames == 200 and {k.split(".")[0] for k in source_networks} == {
        "actor_network_params", "qvalue_network_params"}
    torch.testing.assert_close(retrained_networks, source_networks, rtol=0, atol=0)
    retrained = load_checkpoint(tmp_path / "retrain")["agent"]["loss"]
    copies = 0
    for key, value in source_networks.items():
        for copy in (f"target_{key}", f"snapshot_{key}"):  # the target actor, AAC's ring
            if copy in retrained:
                torch.testing.assert_close(retrained[copy], value.expand_as(retrained[copy]))
                copies += 1
    assert copies
    agent = load_checkpoint(tmp_path / "retrain")["agent"]
    assert agent["num_updates"] == 0 and not agent["critic_optimizer"]["state"]
    # The networks are all a transfer needs: a third of the checkpoint.
    size = (source / "networks.pt").stat().st_size
    assert size < (source / "checkpoint.pt").stat().st_size / 3


@pytest.mark.parametrize("name", ["transfer_learning_starts", "transfer_critic_warmup"])
def test_a_retrain_option_without_a_source_is_refused(name, tiny_overrides):
    """What they do is tested on population re-trains (test_population.py) and, for
    transfer_learning_starts, in the smoke suite (test_suite.py)."""
    with pytest.raises(ValueError, match=rf"{name}=60 needs init_from"):
        Experiment.from_config(load_config("train", tiny_overrides(f"{name}=60")))
