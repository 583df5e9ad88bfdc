"""Every experiment preset in configs/experiment/ loads, expands to its documented run count
and — for the presets small enough to compose here — validates every run's training config.
The hole-search task presets (configs/env/search_*.yaml) keep the headroom they were calibrated
for: the fixture lies beyond the chamfers' reach and the PD controller alone inserts in at most
60% of each seed's evaluation episodes (docs/envs.md, Presets with headroom)."""

from __future__ import annotations

import pytest
from omegaconf import OmegaConf

from aac_rl.experiments.grid import expand
from aac_rl.experiments.plan import plan
from aac_rl.experiments.spec import SuiteSpec
from aac_rl.train.baseline import scripted_baseline
from aac_rl.train.config import Experiment, config_dir, load_config

RUNS = {  # as in docs/experiments.md, Presets
    "smoke": 16,
    "paper_curves": 405,
    "paper_transfer": 580,
    "paper_single": 36,
    "hole_search": 15,
    "search_pegs": 45,
    "study": 845,
    "study_reduced": 845,
    "study_paper_frames": 55,
}
COMPOSED_HERE = ("smoke", "paper_single", "hole_search", "search_pegs")  # others take ~1 min
SEARCH_TASKS = {"search_single": 1, "search_dual": 2, "search_triple": 3}  # preset -> pegs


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


@pytest.mark.parametrize("name", ["study", "study_reduced"])
def test_the_study_claims_name_only_what_the_study_runs(name):
    spec = preset(name)
    assert len(spec.claims) == 11
    assert {c.name: c.missing(spec) for c in spec.claims} == {c.name: [] for c in spec.claims}


def search_task(name: str, setting: str = "f05_c1") -> Experiment:
    return Experiment.from_config(load_config("train", [f"env={name}", f"setting={setting}"]))


def test_search_pegs_covers_the_three_search_tasks():
    assert preset("search_pegs").tasks == tuple(SEARCH_TASKS)


@pytest.mark.parametrize("name", sorted(SEARCH_TASKS))
def test_search_task_hides_the_hole_beyond_the_chamfers_reach(name):
    env = search_task(name).env
    assert env.n_pegs == SEARCH_TASKS[name]
    assert env.action_mode == "residual_additive"  # a residual that can move sideways
    # The chamfer guides a peg in from chamfer + clearance / 2 off the hole axis; the noise
    # must reach beyond it, or the controller alone inserts every time.
    assert env.hole_noise_mm > env.chamfer_mm + env.clearance_mm / 2


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(SEARCH_TASKS))
def test_search_task_leaves_headroom_on_every_seeds_evaluation_episodes(name):
    """The zero residual (= the untrained zero-initialised actor) on the episodes the trainer
    evaluates the search_pegs runs on (5 seeds x 20, the trainer's own batched evaluation):
    at most 60% success over them, and no seed hopeless (the controller still inserts in at
    least a fifth of its episodes). A seed's 20 episodes alone spread widely (30-90%)."""
    runs = [Experiment.from_config(load_config("train", job.overrides))
            for job in expand(preset("search_pegs"))
            if job.algorithm == "td3" and job.condition.task == name]
    rates = [result.success_rate for result in scripted_baseline(runs)]
    assert len(rates) == 5 and sum(rates) / len(rates) <= 0.6 and min(rates) >= 0.2, rates
