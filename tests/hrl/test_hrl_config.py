"""AdInfoHRLConfig: paper defaults, range validation, strict from_dict."""

import pytest

from aac_rl.hrl import AdInfoHRLConfig


def test_defaults_are_the_papers():
    config = AdInfoHRLConfig()
    assert config.algo == "adinfohrl"
    assert (config.num_options, config.option_hold_steps, config.policy_delay) == (4, 3, 2)
    assert config.hidden_sizes == config.option_hidden_sizes == (400, 300)
    assert (config.batch_size, config.init_random_frames) == (100, 10_000)
    assert (config.option_update_every, config.option_update_iters, config.option_batch_size) == (
        5000,
        4000,
        50,
    )
    assert (config.info_coef, config.c_ent, config.c_reg, config.perturbation) == (
        0.1,
        4.0,
        1.0,
        0.04,
    )
    assert config.objective == "paper"


@pytest.mark.parametrize(
    ("field", "value"),
    [
        ("num_options", 1),
        ("num_options", 2.0),
        ("gamma", 1.5),
        ("tau", 0.0),
        ("actor_lr", -1e-3),
        ("exploration_noise", -0.1),
        ("option_hold_steps", 0),
        ("init_random_frames", -1),
        ("batch_size", True),
        ("objective", "mutual_information"),
        ("algo", "td3"),
        ("option_hidden_sizes", ()),
        ("hidden_sizes", (64, 0)),
        ("hidden_sizes", 64),
    ],
)
def test_out_of_range_values_name_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        AdInfoHRLConfig(**{field: value})


def test_from_dict_rejects_unknown_keys_and_round_trips():
    with pytest.raises(ValueError, match="n_options"):
        AdInfoHRLConfig.from_dict({"n_options": 4})
    config = AdInfoHRLConfig.from_dict({"num_options": 6, "hidden_sizes": [64, 64]})
    assert config.hidden_sizes == (64, 64)
    assert AdInfoHRLConfig.from_dict(config.to_dict()) == config
