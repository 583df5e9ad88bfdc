"""The Hydra configuration: presets compose, bad input fails early and names the key."""

import pytest
from hydra.errors import ConfigCompositionException, MissingConfigException

from aac_rl.agents import ActorCriticConfig
from aac_rl.hrl import AdInfoHRLConfig
from aac_rl.train.config import Experiment, load_config


def test_defaults_follow_the_paper_protocol():
    experiment = Experiment.from_config(load_config("train"))
    assert experiment.run.total_frames == 100_000
    assert experiment.run.eval_every == 1_000
    assert isinstance(experiment.algo, ActorCriticConfig) and experiment.algo.algo == "aac"
    env = experiment.env
    assert (env.n_pegs, env.friction, env.clearance_mm) == (1, 0.5, 1.0)
    assert experiment.logger.backend == "csv"


@pytest.mark.parametrize(
    "overrides, expected",
    [
        (["algo=adinfohrl", "algo.num_options=6"], ("adinfohrl", 6)),
        (["algo=aac", "algo.num_snapshots=10"], ("aac", 10)),
    ],
)
def test_algorithm_presets(overrides, expected):
    algo = Experiment.from_config(load_config("train", overrides)).algo
    name, size = expected
    assert algo.algo == name
    assert (algo.num_options if isinstance(algo, AdInfoHRLConfig) else algo.num_snapshots) == size


def test_env_and_setting_presets():
    env = Experiment.from_config(load_config("train", ["env=triple", "setting=f10_c1"])).env
    assert (env.n_pegs, env.friction, env.clearance_mm) == (3, 1.0, 1.0)
    env = Experiment.from_config(load_config("train", ["env=dual", "env.clearance_mm=0.5"])).env
    assert (env.n_pegs, env.clearance_mm) == (2, 0.5)


def test_randomization_ranges_reach_the_experiment():
    experiment = Experiment.from_config(
        load_config("train", ["env.randomization.friction=[0.3,1.0]"])
    )
    assert tuple(experiment.randomization.friction) == (0.3, 1.0)


def test_unknown_key_is_rejected_by_name():
    with pytest.raises(ConfigCompositionException, match="no_such_key"):
        load_config("train", ["env.no_such_key=1"])


def test_unknown_preset_is_rejected_by_name():
    with pytest.raises(MissingConfigException, match="sac"):
        load_config("train", ["algo=sac"])


@pytest.mark.parametrize(
    "override, field",
    [
        ("env.n_pegs=4", "n_pegs"),
        ("env.clearance_mm=-1", "clearance_mm"),
        ("env.friction=-0.1", "friction"),
        ("total_frames=0", "total_frames"),
        ("checkpoint_every=15", "checkpoint_every"),
        ("logger.backend=stdout", "logger.backend"),
        ("seed=abc", "seed"),
        ("eval_every=1.5", "eval_every"),
        ("algo.num_snapshots=0", "num_snapshots"),
    ],
)
def test_invalid_values_name_the_field(override, field):
    with pytest.raises(ValueError, match=field):
        Experiment.from_config(load_config("train", [override]))


def test_the_default_run_folder_names_the_seed_or_the_population():
    from aac_rl.train.config import load_config

    assert load_config("train", ["seed=4"]).output_dir.endswith("_seed4")
    assert load_config("train", ["seeds=[0,1,2]"]).output_dir.endswith("_seeds0-1-2")
