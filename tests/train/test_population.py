"""Populations: several seeds in one process, each member a single run's folder; exact resume;
per-run replay; bad input rejected before any env is built."""

from __future__ import annotations

import json

import numpy as np
import pytest
import torch
from omegaconf import OmegaConf
from tensordict import TensorDict

import aac_rl.train.trainer as trainer
from aac_rl.envs import BatchedPegInHoleEnv
from aac_rl.train.checkpoint import load_checkpoint, load_networks
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.evaluate_checkpoint import evaluate_checkpoint
from aac_rl.train.replay import make_population_replay_buffer
from aac_rl.train.trainer import EVAL_SEED_OFFSET, train


def _run(overrides, **kwargs):
    return train(Experiment.from_config(load_config("train", overrides)), **kwargs)


def _evals(run_dir):
    lines = (run_dir / "metrics.jsonl").read_text().splitlines()
    return [{k: v for k, v in json.loads(line).items() if not k.startswith("time/")}
            for line in lines]


def _no_times(summary):
    return json.dumps({k: v for k, v in summary.items() if not k.startswith("time/")},
                      sort_keys=True)


def test_each_member_writes_a_single_runs_folder(tiny_overrides, tmp_path):
    summaries = _run(tiny_overrides("algo=td3", "seeds=[2,5]", "logger=csv", run="pop"))
    assert sorted(summaries) == ["seed2", "seed5"]
    assert (tmp_path / "pop" / "population.pt").is_file()
    for seed in (2, 5):
        member = tmp_path / "pop" / f"seed{seed}"
        for name in ("config.yaml", "metrics.jsonl", "summary.json", "checkpoint.pt"):
            assert (member / name).is_file(), name
        assert (member / "logs" / f"seed{seed}" / "scalars" / "train" / "loss_critic.csv").is_file()
        config = Experiment.from_config(OmegaConf.load(member / "config.yaml"))
        assert (config.run.seed, config.run.seeds) == (seed, None)
        evals = _evals(member)
        assert [e["frames"] for e in evals] == [100, 200]
        # `aac-rl evaluate` loads the member alone and replays its last evaluation
        cfg = load_config("evaluate", [f"checkpoint={member}", "episodes=2",
                                       f"seed={seed + EVAL_SEED_OFFSET}"])
        replayed = evaluate_checkpoint(cfg, use_run_env=True)
        for name in ("eval/success_rate", "eval/mean_return", "eval/mean_peak_force"):
            assert replayed[name] == pytest.approx(evals[-1][name], rel=1e-6), name
    # the members are different runs
    assert _evals(tmp_path / "pop" / "seed2") != _evals(tmp_path / "pop" / "seed5")


@pytest.mark.parametrize("algo", ["ddpg", "aac"])
def test_a_killed_and_resumed_population_equals_an_uninterrupted_one(
    algo, tiny_overrides, tmp_path, killed_at_evaluation
):
    settings = (f"algo={algo}", "seeds=[0,3]", "total_frames=300", "eval_every=150")
    whole = _run(tiny_overrides(*settings, run="whole"))

    with killed_at_evaluation(2):  # the second evaluation: in the last segment
        _run(tiny_overrides(*settings, run="cut"))
    resumed = _run(tiny_overrides(*settings, run="cut"), resume=True)
    for member in ("seed0", "seed3"):
        assert _evals(tmp_path / "cut" / member) == _evals(tmp_path / "whole" / member)
        assert _no_times(resumed[member]) == _no_times(whole[member])


def _retrain_population(tiny_overrides, tmp_path, option):
    """Two TD3 seeds trained 200 frames as a population, then re-trained from it for 100
    frames with the re-train ``option``; the re-trains' summaries."""
    _run(tiny_overrides("algo=td3", "seeds=[0,1]", run="source"))
    return _run(tiny_overrides("algo=td3", "seeds=[0,1]", "total_frames=100",
                               f"init_from={tmp_path / 'source'}", option, run="transfer"))


@pytest.mark.parametrize("learning_starts", [0, 60])
def test_a_population_transfers_member_by_member(learning_starts, tiny_overrides, tmp_path):
    summaries = _retrain_population(tiny_overrides, tmp_path,
                                    f"transfer_learning_starts={learning_starts}")
    assert all(summary["source_frames"] == 200 for summary in summaries.values())
    # Updates start with the first full batch (32), or after the source policy's 60 frames.
    assert all(summary["updates"] == 100 - max(learning_starts, 32)
               for summary in summaries.values())
    for seed in (0, 1):  # each member started from the source member of its seed
        config = (tmp_path / "transfer" / f"seed{seed}" / "config.yaml").read_text()
        assert str(tmp_path / "source" / f"seed{seed}") in config


@pytest.mark.parametrize("warmup", [68, 60])
def test_a_critic_warmup_keeps_each_loaded_actor_until_it_ends(warmup, tiny_overrides, tmp_path):
    summaries = _retrain_population(tiny_overrides, tmp_path, f"transfer_critic_warmup={warmup}")
    assert all(summary["updates"] == 68 for summary in summaries.values())  # 100 - batch 32
    for seed in (0, 1):
        source = _member_networks(tmp_path / "source" / f"seed{seed}")
        retrained = _member_networks(tmp_path / "transfer" / f"seed{seed}")
        actor = [k for k in source if k.startswith("actor_network_params.")]
        critic = [k for k in source if k.startswith("qvalue_network_params.")]
        # 68 updates: a warm-up of all of them leaves the actor as loaded; one of 60 gives it
        # 4 steps (policy_delay 2). The critics step from the first update either way.
        assert all(torch.equal(retrained[k], source[k]) for k in actor) == (warmup == 68)
        assert not any(torch.equal(retrained[k], source[k]) for k in critic)


def _member_networks(run_dir):
    return load_networks(run_dir, networks_of=None)[0]["loss"]


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("seeds=[]", "seeds=\\[\\] is invalid"),
        ("seeds=[1,1]", "seeds=\\[1, 1\\] repeats \\[1\\]"),
        ("seeds=[0,-2]", "seeds=-2 is invalid"),
        ("device=cuda:7", "device='cuda:7' is unavailable"),
        ("device=tpu", "device='tpu' is invalid"),
    ],
)
def test_bad_population_input_is_named_before_any_env_is_built(
    override, message, tiny_overrides, monkeypatch
):
    def no_env(*args, **kwargs):
        raise AssertionError("an env was built")

    monkeypatch.setattr(trainer, "make_agent_env", no_env)
    with pytest.raises(ValueError, match=message):
        _run(tiny_overrides(override))


def test_adinfohrl_populations_are_refused_by_name(tiny_overrides):
    with pytest.raises(ValueError, match="algo=adinfohrl trains one seed per process"):
        _run(tiny_overrides("algo=adinfohrl", "seeds=[0,1]"))


def test_a_population_too_large_for_memory_fails_before_networks_or_envs(
    tiny_overrides, monkeypatch
):
    def nothing_built(*args, **kwargs):
        raise AssertionError("built")

    monkeypatch.setattr(trainer, "make_agent", nothing_built)
    monkeypatch.setattr(trainer, "make_population_env", nothing_built)
    with pytest.raises(ValueError, match="seeds: a population of 3 member.*buffer_size"):
        _run(tiny_overrides("seeds=[0,1,2]", f"buffer_size={10**12}"))


def test_each_run_samples_only_its_own_transitions():
    buffer = make_population_replay_buffer(size=7, batch_size=64, num_members=3)
    for chunk in range(4):  # 12 frames per run into 7 slots: the ring wraps
        frames = torch.arange(3).unsqueeze(-1) * 1000 + chunk * 3 + torch.arange(3)
        buffer.extend(TensorDict(run=torch.arange(3).unsqueeze(-1).expand(3, 3).clone(),
                                 frame=frames, batch_size=[3, 3]))
    sample = buffer.sample()
    assert sample.batch_size == (3, 64)
    assert (sample["run"] == torch.arange(3).unsqueeze(-1)).all()
    # only the 7 newest frames of each run remain, and all of them are drawn
    for run in range(3):
        assert set(sample["frame"][run].tolist()) == {run * 1000 + f for f in range(5, 12)}


def _extend(buffer, chunks, runs=3, frames=5):
    for _ in range(chunks):
        buffer.extend(TensorDict(x=torch.randn(runs, frames, 4), batch_size=[runs, frames]))


@pytest.mark.parametrize("chunks", [2, 3])  # 10 of 12 steps written, then 15: the ring wraps
def test_a_saved_buffer_holds_the_steps_written_and_loads_back_exactly(chunks, tmp_path):
    """A checkpoint's buffer is the size of what was collected, not of the capacity, and a
    buffer loaded from it samples and grows exactly as the saved one does."""
    torch.manual_seed(0)
    saved = make_population_replay_buffer(size=12, batch_size=16, num_members=3)
    _extend(saved, chunks)
    saved.dumps(tmp_path / "buffer")
    steps_saved = min(5 * chunks, 12)
    memmap_bytes = (tmp_path / "buffer" / "storage" / "x.memmap").stat().st_size
    assert memmap_bytes == steps_saved * 3 * 4 * 4  # [steps, runs, 4] float32

    loaded = make_population_replay_buffer(size=12, batch_size=16, num_members=3)
    loaded.loads(tmp_path / "buffer")
    assert len(loaded) == len(saved) and loaded._storage.shape == saved._storage.shape
    for buffer in (saved, loaded):  # the same next batch, then the same samples
        torch.manual_seed(1)
        _extend(buffer, 1)
    assert torch.equal(loaded._storage._storage["x"], saved._storage._storage["x"])
    draws = []
    for buffer in (saved, loaded):
        buffer._storage._rng = torch.Generator().manual_seed(2)
        draws.append(buffer.sample()["x"])
    assert torch.equal(*draws)


def test_a_population_checkpoint_saves_a_buffer_the_size_of_its_frames(tiny_overrides, tmp_path):
    """The trainer's checkpoint at 1e6 transitions per run and a few hundred frames is a few
    hundred steps on disk (TorchRL alone would write the 1e6)."""
    _run(tiny_overrides("algo=td3", "seeds=[0,1]", "buffer_size=1000000", run="pop"))
    observation = next((tmp_path / "pop").glob("buffer-population-*/storage/observation.memmap"))
    frames = load_checkpoint(tmp_path / "pop" / "population.pt")["progress"]["frames"]
    observation_size = 12  # float32 entries, the task's observation
    assert observation.stat().st_size == frames * 2 * observation_size * 4


def test_a_member_whose_physics_goes_unstable_does_not_stop_the_others(
    tiny_overrides, tmp_path, monkeypatch
):
    """Member 1's simulation diverges once during collection: its episode ends flagged
    ``unstable``, and the population trains to the end, both members evaluated."""
    real_step, steps, flagged = BatchedPegInHoleEnv._step, [], []

    def step_diverging_once(self, tensordict):
        steps.append(1)
        if len(steps) == 60 and self.batch_size == (2,):
            self.members[1].physics.data.qvel[0] = np.nan
        out = real_step(self, tensordict)
        if self.batch_size == (2,):
            flagged.append(out["unstable"].squeeze(-1).tolist())
        return out

    monkeypatch.setattr(BatchedPegInHoleEnv, "_step", step_diverging_once)
    summaries = _run(tiny_overrides("algo=td3", "seeds=[0,1]", run="unstable"))
    assert [False, True] in flagged and [True, True] not in flagged
    for member in ("seed0", "seed1"):
        assert summaries[member]["frames"] == 200
        assert [e["frames"] for e in _evals(tmp_path / "unstable" / member)] == [100, 200]


def test_the_cli_resumes_a_population_from_its_folder(tiny_overrides, tmp_path):
    from aac_rl.cli import main

    folder = tmp_path / "cli"
    assert main(["train", *tiny_overrides("algo=td3", "seeds=[0,1]", run="cli")]) == 0
    rows = _evals(folder / "seed1")
    (folder / "seed1" / "summary.json").unlink()  # as if killed after its last checkpoint
    assert main(["train", f"resume={folder}"]) == 0
    assert _evals(folder / "seed1") == rows  # nothing redone, nothing duplicated
    assert (folder / "seed1" / "summary.json").is_file()


def test_populations_sharing_a_folder_keep_their_own_replay_buffers(tmp_path):
    from aac_rl.train.checkpoint import Progress, load_checkpoint, save_checkpoint

    def buffer_of(value: float):
        buffer = make_population_replay_buffer(size=4, batch_size=2, num_members=2)
        buffer.extend(TensorDict(x=torch.full((2, 3), value), batch_size=[2, 3]))
        return buffer

    for frames in (100, 200):  # each population replaces only its own older buffer
        for name, value in (("population-a.pt", 1.0), ("population-b.pt", 2.0)):
            save_checkpoint(tmp_path, agent_state={}, progress=Progress(frames=frames),
                            logger_states=[None, None], replay_buffer=buffer_of(value),
                            name=name)
    assert sorted(p.name for p in tmp_path.glob("buffer-*")) == [
        "buffer-population-a-200", "buffer-population-b-200"]
    for name, value in (("population-a.pt", 1.0), ("population-b.pt", 2.0)):
        state = load_checkpoint(tmp_path / name)
        restored = make_population_replay_buffer(size=4, batch_size=2, num_members=2)
        restored.loads(tmp_path / state["buffer_dir"])
        assert (restored.sample()["x"] == value).all()
