"""``weights_seed_offset``: a run's initial weights drawn under another seed, and nothing else
changed — its random start actions, environments and everything drawn after them stay its own
seed's. What lets a study tell a seed's weights from its data."""

from __future__ import annotations

import pytest
import torch

import aac_rl.train.trainer as trainer
from aac_rl.train.checkpoint import load_checkpoint
from aac_rl.train.config import Experiment, load_config
from aac_rl.train.replay import make_population_replay_buffer
from aac_rl.train.trainer import train

# 50 frames, all of them random start actions: no update runs, so the saved networks are the
# initial ones and the saved buffer holds the random phase.
UNTRAINED = ("total_frames=50", "checkpoint_every=50", "eval_every=50",
             "algo.init_random_frames=50", "eval_episodes=1")

CASES = pytest.mark.parametrize(
    ("algo", "seeds"),
    [("td3", "seeds=[3,4]"), ("adinfohrl", "seed=3")],
    ids=["td3-population", "adinfohrl"],
)


def _untrained(tiny_overrides, tmp_path, algo, seeds, run, *extra):
    train(Experiment.from_config(load_config(
        "train", tiny_overrides(f"algo={algo}", seeds, *UNTRAINED, *extra, run=run))))
    run_dir = tmp_path / run
    checkpoint = run_dir / ("checkpoint.pt" if seeds.startswith("seed=") else "population.pt")
    state = load_checkpoint(checkpoint)
    num_members = 1 if seeds.startswith("seed=") else 2
    buffer = make_population_replay_buffer(size=100, batch_size=1, num_members=num_members)
    buffer.loads(run_dir / state["buffer_dir"])
    return state["agent"], buffer.storage[:50]


def _flat(state):
    return dict(_leaves(state))


def _leaves(tree, prefix=""):
    for key, value in tree.items():
        if isinstance(value, dict):
            yield from _leaves(value, f"{prefix}{key}.")
        elif isinstance(value, torch.Tensor):
            yield f"{prefix}{key}", value


@CASES
def test_an_offset_takes_another_seeds_weights_and_keeps_its_own_data(
    algo, seeds, tiny_overrides, tmp_path
):
    other_seeds = "seeds=[1,2]" if seeds.startswith("seeds=") else "seed=1"
    shifted, shifted_data = _untrained(tiny_overrides, tmp_path, algo, seeds, "shifted",
                                       "weights_seed_offset=-2")
    own, own_data = _untrained(tiny_overrides, tmp_path, algo, seeds, "own")
    donor, donor_data = _untrained(tiny_overrides, tmp_path, algo, other_seeds, "donor")

    shifted, own, donor = _flat(shifted), _flat(own), _flat(donor)
    assert shifted.keys() == own.keys() == donor.keys()
    weights = [k for k in shifted if k.startswith("loss.")]  # the networks, targets included
    assert [k for k in weights if not torch.equal(shifted[k], donor[k])] == []
    assert not all(torch.equal(shifted[k], own[k]) for k in weights)
    # the rest of the agent (adInfoHRL's option-policy buffer: its 50 rows written), the
    # random start actions and what the envs answered: its own seed's, not the donor's
    written = {k: slice(50) if k.startswith("option_buffer.") else ... for k in shifted}
    assert [k for k in shifted.keys() - weights
            if not torch.equal(shifted[k][written[k]], own[k][written[k]])] == []
    for key in ("action", "observation", ("next", "observation")):
        assert torch.equal(shifted_data[key], own_data[key]), key
        assert not torch.equal(shifted_data[key], donor_data[key]), key


@pytest.mark.parametrize(
    ("override", "message"),
    [
        ("weights_seed_offset=-4", "weights_seed_offset=-4 is invalid; allowed: an int >= -3"),
        ("weights_seed_offset=0.5", "weights_seed_offset=0.5 is invalid"),
        ("init_from=somewhere", "weights_seed_offset=1 has no effect with init_from"),
    ],
)
def test_an_offset_is_checked_before_any_env_is_built(override, message, tiny_overrides,
                                                       monkeypatch):
    def no_env(*args, **kwargs):
        raise AssertionError("an env was built")

    monkeypatch.setattr(trainer, "make_agent_env", no_env)
    extra = ("weights_seed_offset=1",) if override.startswith("init_from") else ()
    with pytest.raises(ValueError, match=message):
        train(Experiment.from_config(load_config(
            "train", tiny_overrides("seeds=[3,5]", *extra, override))))
