"""Every experiment preset in configs/experiment/ loads, expands to its documented run count
and — for the presets small enough to compose here — validates every run's training config."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from aac_rl.experiments.grid import expand
from aac_rl.experiments.plan import plan
from aac_rl.experiments.spec import SuiteSpec
from aac_rl.train.config import config_dir, load_config

RUNS = {  # as in docs/experiments.md, Presets
    "smoke": 16,
    "paper_curves": 405,
    "paper_transfer": 580,
    "paper_single": 36,
    "hole_search": 15,
}
COMPOSED_HERE = ("smoke", "paper_single", "hole_search")  # the others take ~1 min each


def preset(name: str) -> SuiteSpec:
    cfg = load_config("suite", [f"experiment={name}"])
    return SuiteSpec.from_dict(OmegaConf.to_container(cfg.experiment, resolve=True))


def test_every_preset_is_listed():
    assert sorted(p.stem for p in (config_dir() / "experiment").glob("*.yaml")) == sorted(RUNS)


@pytest.mark.parametrize("name", sorted(RUNS))
def test_preset_expands_to_its_documented_run_count(name):
    assert len(expand(preset(name))) == RUNS[name]


@pytest.mark.parametrize("name", COMPOSED_HERE)
def test_every_run_of_the_preset_composes_and_validates(name, tmp_path):
    tickets = plan(preset(name), tmp_path)
    assert len(tickets) == RUNS[name] and all(t.state == "new" for t in tickets)
